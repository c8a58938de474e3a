#!/bin/bash
# Every glTF the writer produces passes the Khronos glTF validator with 0
# errors: from OBJ, from .gltf and .glb, from KHR_draco_mesh_compression and
# EXT_meshopt_compression inputs (decoded, then written plain), as .glb and as
# .gltf + .bin. The validator is the npm package gltf-validator, installed by
# scripts/setup into tools/; without node or it, the test skips.
set -u
: "${GEO:?GEO must point at the geo binary}"
src="${GEO_SOURCE_DIR:-.}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_gltf_validator"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
models="${ASSIMP_MODELS:-/usr/share/assimp/models}"

grep -q '^GLTF=ON' "${GEO_BUILD_DIR:-.}/backends.txt" 2>/dev/null || { echo "built without glTF: skipped"; exit 77; }
command -v node > /dev/null || { echo "node not installed (Debian package nodejs): skipped"; exit 77; }
[ -f "$src/tools/node_modules/gltf-validator/package.json" ] ||
    { echo "gltf-validator not installed (run scripts/setup): skipped"; exit 77; }
[ -d "$models/glTF2" ] || { echo "assimp-testmodels not installed: skipped"; exit 77; }

outputs=()
# geo convert IN OUT, remembering OUT for the validator.
out() { "$GEO" convert "$1" "$2" -q || fail "convert $1 $2"; outputs+=("$2"); }

# Textured box: the outputs sit beside the input's image, so its URI resolves.
cp "$models/glTF2/BoxTextured-glTF/"* "$tmp/" || exit 1
out "$tmp/BoxTextured.gltf" "$tmp/box-from-gltf.glb"
"$GEO" convert "$tmp/BoxTextured.gltf" "$tmp/box.obj" -q || fail "gltf to obj"
out "$tmp/box.obj" "$tmp/box-from-obj.glb"
out "$tmp/box.obj" "$tmp/box-from-obj.gltf"
out "$models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb" "$tmp/box-from-glb.gltf"

# assimp's spider (OBJ + MTL, five JPEG maps named with backslashes) into
# another directory: images embedded in the .glb, copied beside the .gltf.
if [ -f "$models/OBJ/spider.obj" ]; then
    mkdir -p "$tmp/spider"
    out "$models/OBJ/spider.obj" "$tmp/spider/sp.glb"
    out "$models/OBJ/spider.obj" "$tmp/spider/sp.gltf"
fi

# Scenes with a node hierarchy, several meshes and materials.
out "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" "$tmp/engine.glb"
out "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" "$tmp/engine.gltf"

# Generated shapes with normals and UVs, through OFF (no attributes) and PLY.
"$GEO" shape torus --seams -o "$tmp/torus.obj" -q || fail "shape torus"
out "$tmp/torus.obj" "$tmp/torus.glb"
"$GEO" shape sphere -o "$tmp/sphere.off" -q || fail "shape sphere"
out "$tmp/sphere.off" "$tmp/sphere.gltf"
"$GEO" shape box -o "$tmp/box.ply" -q || fail "shape box"
out "$tmp/box.ply" "$tmp/box-from-ply.glb"

if grep -q '^DRACO=ON' "${GEO_BUILD_DIR:-.}/backends.txt"; then
    out "$models/glTF2/draco/2CylinderEngine.gltf" "$tmp/engine-draco.glb"
    out "$models/glTF2/draco/2CylinderEngine.gltf" "$tmp/engine-draco.gltf"
else
    echo "built without Draco: KHR_draco_mesh_compression input skipped"
fi

if command -v gltfpack > /dev/null &&
        grep -q '^GEO_MESHOPT_LIBRARY:FILEPATH=/' "${GEO_BUILD_DIR:-.}/CMakeCache.txt" 2>/dev/null; then
    for flag in -c -cc; do
        gltfpack -i "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" -o "$tmp/gp$flag.glb" $flag \
            > /dev/null 2>&1 || fail "gltfpack $flag"
        out "$tmp/gp$flag.glb" "$tmp/engine-meshopt$flag.glb"
        out "$tmp/gp$flag.glb" "$tmp/engine-meshopt$flag.gltf"
    done
else
    echo "gltfpack or meshoptimizer missing: EXT_meshopt_compression input skipped"
fi

node "$src/scripts/gltf-validate.js" "${outputs[@]}" > "$tmp/report" 2>&1
rc=$?
cat "$tmp/report"
[ $rc -eq 77 ] && exit 77
[ $rc -eq 0 ] || fail "the validator reports errors"
echo "${#outputs[@]} files, 0 validator errors"
echo ok
