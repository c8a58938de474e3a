#!/bin/bash
# Compressed glTF from the CLI: --draco, --meshopt and --quantize on the
# commands that write glTF, and geo compress to .glb. Each output reads back
# with the input's triangle count (Draco: no more, its merged corners drop
# degenerate triangles), passes the Khronos validator with 0 errors (when
# installed), and is accepted by the peers that read it: gltfpack for
# KHR_mesh_quantization (gltfpack 0.18 refuses any EXT_meshopt_compression
# input, its own included, and has no Draco), draco_transcoder for Draco.
# Bad combinations exit 2 at parse time and write nothing.
set -u
: "${GEO:?GEO must point at the geo binary}"
src="${GEO_SOURCE_DIR:-.}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_gltf_pack"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
models="${ASSIMP_MODELS:-/usr/share/assimp/models}"
backends="${GEO_BUILD_DIR:-.}/backends.txt"
grep -q '^GLTF=ON' "$backends" 2>/dev/null || { echo "built without glTF: skipped"; exit 77; }
draco=0; grep -q '^DRACO=ON' "$backends" && draco=1
meshopt=0; grep -q '^GEO_MESHOPT_LIBRARY:FILEPATH=/' "${GEO_BUILD_DIR:-.}/CMakeCache.txt" 2>/dev/null && meshopt=1

# bad combinations: exit 2, no output
expect2() {
    local out="$1"; shift
    "$GEO" "$@" -q 2> "$tmp/err"; rc=$?
    [ $rc -eq 2 ] || fail "$* exited $rc, not 2"
    [ -e "$out" ] && fail "$* left $out"
    grep -q . "$tmp/err" || fail "$*: no message"
}
"$GEO" shape torus --seams -o "$tmp/torus.obj" -q || fail "shape torus"
expect2 "$tmp/x.glb" convert "$tmp/torus.obj" "$tmp/x.glb" --draco --meshopt
expect2 "$tmp/x.glb" convert "$tmp/torus.obj" "$tmp/x.glb" --draco --quantize
expect2 "$tmp/x.obj" convert "$tmp/torus.obj" "$tmp/x.obj" --meshopt
expect2 "$tmp/x.ply" simplify "$tmp/torus.obj" -o "$tmp/x.ply" --ratio 0.5 --quantize
expect2 "$tmp/x.glb" convert "$tmp/torus.obj" "$tmp/x.glb" --quantize --position-bits 17
expect2 "$tmp/x.glb" convert "$tmp/torus.obj" "$tmp/x.glb" --position-bits 12
expect2 "$tmp/x.drc" compress "$tmp/torus.obj" -o "$tmp/x.drc" --meshopt
expect2 "$tmp/x.glb" compress "$tmp/torus.obj" -o "$tmp/x.glb" --cl 3

tris() { "$GEO" info "$1" --json 2>/dev/null | grep -o '"triangles":[0-9]*' | head -1 | cut -d: -f2; }

inputs=("$tmp/torus.obj")
[ -f "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" ] &&
    inputs+=("$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb")
[ -f "$models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb" ] &&
    inputs+=("$models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb")
shared="${GEO_SHARED_DATA:-$src/../shared/data}"
[ -f "$shared/models/spot/spot_triangulated.obj" ] && inputs+=("$shared/models/spot/spot_triangulated.obj")
[ -f "$shared/models/spider/spider.obj" ] && inputs+=("$shared/models/spider/spider.obj")

outputs=()
for in in "${inputs[@]}"; do
    stem=$(basename "${in%.*}")
    n=$(tris "$in")
    [ -n "$n" ] || fail "no triangle count for $in"
    flags=(quantize)
    [ $meshopt = 1 ] && flags+=(meshopt)
    [ $draco = 1 ] && flags+=(draco)
    for f in "${flags[@]}"; do
        out="$tmp/$stem-$f.glb"
        "$GEO" convert "$in" "$out" --$f -q || fail "convert $in --$f"
        m=$(tris "$out")
        if [ $f = draco ]; then
            [ "$m" -le "$n" ] && [ $((m * 10)) -ge $((n * 9)) ] || fail "$out: $m triangles of $n"
            if command -v draco_transcoder > /dev/null; then
                draco_transcoder -i "$out" -o "$tmp/tr.glb" > /dev/null 2>&1 || fail "draco_transcoder refuses $out"
            fi
        else
            [ "$m" = "$n" ] || fail "$out: $m triangles, not $n"
        fi
        if [ $f = quantize ] && command -v gltfpack > /dev/null; then
            gltfpack -i "$out" -o "$tmp/gp.glb" > /dev/null 2>&1 || fail "gltfpack refuses $out"
        fi
        outputs+=("$out")
        echo "$stem --$f: $m triangles (of $n), $(stat -c %s "$out") bytes"
    done
done
# the other commands and the .gltf side
"$GEO" simplify "$tmp/torus.obj" -o "$tmp/torus-s.glb" --ratio 0.5 --quantize -q || fail "simplify --quantize"
"$GEO" normals "$tmp/torus.obj" -o "$tmp/torus-n.gltf" --quantize -q || fail "normals --quantize"
"$GEO" uv "$tmp/torus.obj" -o "$tmp/torus-u.glb" --quantize -q || fail "uv --quantize"
outputs+=("$tmp/torus-s.glb" "$tmp/torus-n.gltf" "$tmp/torus-u.glb")
if [ $meshopt = 1 ]; then
    "$GEO" convert "$tmp/torus.obj" "$tmp/torus-m.gltf" --meshopt -q || fail "convert .gltf --meshopt"
    "$GEO" compress "$tmp/torus.obj" -o "$tmp/torus-cm.glb" --meshopt -q || fail "compress --meshopt"
    outputs+=("$tmp/torus-m.gltf" "$tmp/torus-cm.glb")
fi
if [ $draco = 1 ]; then
    "$GEO" compress "$tmp/torus.obj" -o "$tmp/torus-c.glb" --qp 12 -q || fail "compress .glb"
    grep -q KHR_draco_mesh_compression "$tmp/torus-c.glb" || fail "compress .glb: no Draco"
    "$GEO" convert "$tmp/torus-c.glb" "$tmp/torus-c.obj" -q || fail "read compress .glb back"
    outputs+=("$tmp/torus-c.glb")
fi

if command -v node > /dev/null && [ -f "$src/tools/node_modules/gltf-validator/package.json" ]; then
    node "$src/scripts/gltf-validate.js" "${outputs[@]}" > "$tmp/report" 2>&1
    rc=$?
    cat "$tmp/report"
    [ $rc -eq 0 ] || fail "the validator reports errors"
    echo "${#outputs[@]} files, 0 validator errors"
else
    echo "gltf-validator not installed (run scripts/setup): validation skipped"
fi
echo ok
