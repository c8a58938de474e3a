#!/bin/bash
# glTF input through the CLI: every file of assimp's glTF2 samples gives exit 0
# or the exit code of its error (1 bad data, 3 a missing .bin, 4 an extension
# not supported), never a crash; `geo info` lists the scene (text and --json);
# the flattened scene converts to the other formats and back to glTF.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_gltf"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
models="${ASSIMP_MODELS:-/usr/share/assimp/models}/glTF2"

printf '{"asset":{"version":"2.0"}}' > "$tmp/empty.gltf"
"$GEO" info "$tmp/empty.gltf" > /dev/null 2> "$tmp/err"
rc=$?
if [ $rc -eq 4 ] && grep -q GEO_WITH_GLTF "$tmp/err"; then
    echo "glTF not built in: reading reports unsupported (exit 4)"
    exit 0
fi
[ $rc -eq 0 ] || fail "empty glTF: exit $rc: $(cat "$tmp/err")"

: > "$tmp/nothing.fbx"
"$GEO" info "$tmp/nothing.fbx" 2> "$tmp/err"; [ $? -eq 4 ] || fail "unknown format: exit"
grep -q "use .obj, .off, .ply, .stl, .drc, .gltf or .glb" "$tmp/err" || fail "unknown format message: $(cat "$tmp/err")"

printf '{"asset":{"version":"2.0"},\n"nodes":[{]}' > "$tmp/broken.gltf"
"$GEO" info "$tmp/broken.gltf" 2> "$tmp/err"; [ $? -eq 1 ] || fail "malformed JSON: exit"
grep -q "broken.gltf:2:.*malformed JSON" "$tmp/err" || fail "malformed JSON message: $(cat "$tmp/err")"

if [ ! -d "$models" ]; then
    echo "$models missing (Debian package assimp-testmodels): sample files skipped"
    echo ok
    exit 0
fi

# Expected exit codes; every other sample loads (KHR_draco_mesh_compression
# where the build has Draco).
draco=4
grep -q '^DRACO=ON' "${GEO_BUILD_DIR:-.}/backends.txt" 2>/dev/null && draco=0
expected_exit() {
    case $1 in
    */MissingBin/*) echo 3 ;;
    */draco/*) echo $draco ;;
    *techniqueWebGL*) echo 4 ;;
    */IndexOutOfRange/* | */SchemaFailures/* | */wrongTypes/* | */RecursiveNodes/* | */BoxWithInfinites* | \
        */IncorrectVertexArrays/* | */NoScene.gltf | */issue_3269/*) echo 1 ;;
    *) echo 0 ;;
    esac
}
count=0
while IFS= read -r f; do
    count=$((count + 1))
    "$GEO" info "$f" > "$tmp/out" 2> "$tmp/err"
    rc=$?
    want=$(expected_exit "$f")
    [ $rc -eq "$want" ] || fail "$f: exit $rc, expected $want: $(cat "$tmp/err")"
    if [ "$want" -ne 0 ]; then
        grep -q "$f" "$tmp/err" || fail "$f: the message does not name the file: $(cat "$tmp/err")"
    else
        grep -q "^  scene " "$tmp/out" || fail "$f: info lists no scene"
        "$GEO" info "$f" --json > "$tmp/out.json" || fail "$f: info --json"
        python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); assert "meshes" in d["scene"]' \
            "$tmp/out.json" || fail "$f: info --json is not JSON with a scene"
    fi
done < <(find "$models" \( -name '*.gltf' -o -name '*.glb' \) | sort)
[ $count -gt 0 ] || fail "no sample found under $models"
grep -q "BoxTextured0.bin" < <("$GEO" info "$models/MissingBin/BoxTextured.gltf" 2>&1) || fail "missing .bin not named"

box="$models/BoxTextured-glTF-Binary/BoxTextured.glb"
"$GEO" info "$box" > "$tmp/box.txt" || fail "info box"
grep -q 'material 0   "Texture": base colour \[1 1 1 1\], base colour texture 0' "$tmp/box.txt" ||
    fail "box material: $(cat "$tmp/box.txt")"
grep -q 'texture 0    image 0, sampler 0: [0-9]* bytes embedded (image/png)' "$tmp/box.txt" ||
    fail "box texture: $(cat "$tmp/box.txt")"
"$GEO" info "$box" --json | grep -q '"format":"glb"' || fail "format glb"
"$GEO" convert "$box" "$tmp/box.ply" -q || fail "convert glb to ply"
"$GEO" info "$tmp/box.ply" --json | grep -q '"faces":12' || fail "converted box faces"
"$GEO" convert "$models/BoxTextured-glTF/BoxTextured.gltf" "$tmp/box.obj" -q || fail "convert gltf to obj"
grep -q "^usemtl Texture" "$tmp/box.obj" || fail "obj keeps no material"
grep -q "^map_Kd CesiumLogoFlat.png" "$tmp/box.mtl" || fail "mtl keeps no texture: $(cat "$tmp/box.mtl")"
# Written glTF: read back by libgeo, accepted by gltfpack; a .gltf has its .bin beside it.
"$GEO" convert "$tmp/box.obj" "$tmp/box.glb" -q || fail "obj to glb"
"$GEO" convert "$tmp/box.glb" "$tmp/box2.obj" -q || fail "glb to obj"
"$GEO" info "$tmp/box2.obj" --json | grep -q '"faces":12' || fail "obj -> glb -> obj faces"
grep -q "^map_Kd CesiumLogoFlat.png" "$tmp/box2.mtl" || fail "obj -> glb -> obj texture"
"$GEO" convert "$tmp/box.obj" "$tmp/out dir.gltf" -q || fail "obj to gltf"
[ -s "$tmp/out dir.bin" ] || fail "no .bin beside the .gltf"
grep -q '"uri":"out%20dir.bin"' "$tmp/out dir.gltf" || fail ".bin URI not percent-encoded"
"$GEO" info "$tmp/out dir.gltf" --json | grep -q '"faces":12' || fail "gltf read back"
"$GEO" convert "$tmp/box.obj" - --to gltf | "$GEO" info - --from gltf -q > /dev/null || fail "gltf through a pipe"
if command -v gltfpack > /dev/null; then
    gltfpack -i "$tmp/box.glb" -o "$tmp/gp.glb" > /dev/null 2>&1 || fail "gltfpack refuses our glb"
fi
"$GEO" convert "$tmp/broken.gltf" "$tmp/never.glb" 2> /dev/null; [ $? -eq 1 ] || fail "bad input: exit"
[ ! -e "$tmp/never.glb" ] || fail "bad input left an output"
"$GEO" info - --from glb < "$box" -q > /dev/null || fail "glb from stdin"

# Files made by gltfpack (meshoptimizer 0.18): with EXT_meshopt_compression
# (-c, and -cc with its filters) they read as the same geometry as gltfpack's
# uncompressed output of the same model (both KHR_mesh_quantization).
if ! command -v gltfpack > /dev/null; then
    echo "gltfpack not installed (Debian package gltfpack): compressed files skipped"
elif ! grep -q '^GEO_MESHOPT_LIBRARY:FILEPATH=/' "${GEO_BUILD_DIR:-.}/CMakeCache.txt" 2>/dev/null; then
    echo "built without meshoptimizer: EXT_meshopt_compression files skipped"
else
    for model in BoxTextured-glTF-Binary/BoxTextured.glb 2CylinderEngine-glTF-Binary/2CylinderEngine.glb; do
        name=$(basename "$model" .glb)
        gltfpack -i "$models/$model" -o "$tmp/$name-plain.glb" > /dev/null 2>&1 || fail "gltfpack $model"
        "$GEO" info "$tmp/$name-plain.glb" --json > "$tmp/$name-plain.json" || fail "$name-plain.glb"
        for flag in -c -cc; do
            gltfpack -i "$models/$model" -o "$tmp/$name$flag.glb" $flag > /dev/null 2>&1 || fail "gltfpack $flag $model"
            "$GEO" info "$tmp/$name$flag.glb" --json > "$tmp/$name$flag.json" 2> "$tmp/err" ||
                fail "$name$flag.glb: $(cat "$tmp/err")"
            grep -q EXT_meshopt_compression "$tmp/$name$flag.json" || fail "$name$flag.glb is not meshopt-compressed"
            python3 - "$tmp/$name-plain.json" "$tmp/$name$flag.json" <<'PY' || fail "$name$flag.glb differs from plain"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
for key in ("vertices", "faces", "edges", "components"):
    assert a[key] == b[key], (key, a[key], b[key])
tol = 1e-3 * max(a["diagonal"], 1e-9)
for side in ("min", "max"):
    for x, y in zip(a["bbox"][side], b["bbox"][side]):
        assert abs(x - y) <= tol, (side, x, y)
PY
        done
    done
    echo "gltfpack -c and -cc outputs read as their uncompressed counterparts"
fi
echo ok
