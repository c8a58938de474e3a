#!/bin/bash
# geo render's shading inputs and bad materials: --view debug views (with a
# camera --view beside them; an unknown name is exit 2), an MTL dissolve
# that blends, a missing map_Bump as a warning (exit 0), a glTF with normal,
# metallic-roughness, emissive and BLEND materials (assimp-testmodels'
# ClearCoatTest, skipped when absent) in every debug view, and geo-view's D
# key cycling the debug views.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}" "${GEO_BUILD_DIR:?}"
dir=$GEO_TEST_TMP/cli_render_pbr
rm -rf "$dir" && mkdir -p "$dir"
cd "$dir"

"$GEO" shape sphere -o ball.obj -q
set +e
"$GEO" render ball.obj -o probe.png --size 8x8 -q 2>probe.err; rc=$?
set -e
[ $rc -eq 0 ] || { echo "skip: geo render cannot run here (exit $rc): $(cat probe.err)"; exit 77; }

for v in base normals roughness metallic uv shaded; do
    "$GEO" render --help | grep -q -- "$v" || { echo "render --help lacks $v"; exit 1; }
done
set +e
"$GEO" render ball.obj -o bad.png --view glossy -q 2>/dev/null; rc=$?
set -e
[ $rc -eq 2 ] || { echo "--view glossy: exit $rc, wanted 2"; exit 1; }
"$GEO" render ball.obj -o normals.png --size 64x64 --view front --view normals -q
"$GEO" render ball.obj -o shaded.png --size 64x64 --view front -q
! cmp -s normals.png shaded.png || { echo "--view normals drew the shaded image"; exit 1; }

# An MTL whose material blends (d 0.4) and names a bump map that is not there.
sed -i '/^mtllib/d;/^usemtl/d' ball.obj
{ echo "mtllib ball.mtl"; echo "usemtl glass"; cat ball.obj; } > glass.obj
printf 'newmtl glass\nKd 0.2 0.5 0.9\nKs 0.5 0.5 0.5\nNs 80\nd 0.4\nmap_Bump no_such_bump.png\n' > ball.mtl
"$GEO" render glass.obj -o glass.png --size 64x64 --background 1,0,0 2>glass.err
grep -q "map_Bump no_such_bump.png" glass.err || { echo "no warning for the missing bump map"; cat glass.err; exit 1; }
"$GEO" render glass.obj -o glass_q.png --size 64x64 --background 1,0,0 -q

cc=${ASSIMP_MODELS:-/usr/share/assimp/models}/glTF2/ClearCoat-glTF/ClearCoatTest.gltf
if [ -r "$cc" ]; then
    "$GEO" render "$cc" -o cc.png --size 160x120 --view front -q
    for v in base normals roughness metallic uv; do
        "$GEO" render "$cc" -o "cc_$v.png" --size 160x120 --view front --view "$v" -q
        ! cmp -s "cc_$v.png" cc.png || { echo "ClearCoatTest --view $v drew the shaded image"; exit 1; }
    done
else
    echo "note: ClearCoatTest part skipped (no assimp-testmodels)"
fi

VIEW=$GEO_BUILD_DIR/viewer/geo-view
if [ -x "$VIEW" ] && command -v xvfb-run >/dev/null; then
    "$VIEW" --help | grep -q "D debug view"
    printf 'view front\nscreenshot shaded_view.png\nkey d\nscreenshot base_view.png\nkey d\nscreenshot normals_view.png\n' \
        > script.txt
    set +e
    # The GL driver geo-view loads under Xvfb leaks from frames of an unloaded
    # library (as in test_view.sh): leak checks stay with the headless tests.
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
        timeout 120 xvfb-run -a -s "-screen 0 640x480x24" "$VIEW" ball.obj --size 96x96 --script script.txt \
        >view.out 2>view.err; rc=$?
    set -e
    [ $rc -eq 0 ] || { [ $rc -eq 5 ] && [ -s normals_view.png ]; } || { echo "geo-view: exit $rc"; cat view.err; exit 1; }
    grep -q "debug view base" view.out && grep -q "debug view normals" view.out ||
        { echo "geo-view: D did not cycle the debug views"; cat view.out; exit 1; }
    ! cmp -s shaded_view.png normals_view.png || { echo "geo-view: the normals view is the shaded one"; exit 1; }
else
    echo "note: geo-view part skipped (no geo-view or xvfb-run)"
fi
echo "render pbr: ok"
