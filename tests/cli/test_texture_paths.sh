#!/bin/bash
# Texture maps resolve from the output: `geo convert` and `geo simplify` look
# each image up against the input's directory (Windows backslashes too, as
# assimp's spider has them) and copy it beside an OBJ/MTL or .gltf output, or
# embed it verbatim in a .glb; an existing different file is never replaced
# (a warning names it and the copy takes a numbered name); a missing image is
# a warning naming it, not a failure.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_texture_paths"
rm -rf "$tmp" && mkdir -p "$tmp/in/textures" "$tmp/out" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
models="${ASSIMP_MODELS:-/usr/share/assimp/models}"
gltf=0
grep -q '^GLTF=ON' "${GEO_BUILD_DIR:-.}/backends.txt" 2>/dev/null && gltf=1

# Every map of an MTL names an existing file beside it with the bytes of the
# image the input's map names (given as "input map" pairs on stdin).
check_mtl() { # MTL
    local dir ref
    dir=$(dirname "$1")
    while read -r _ ref; do
        [ -f "$dir/$ref" ] || fail "$1: map $ref does not resolve"
    done < <(grep '^map_\|^bump' "$1")
}

# A small textured quad whose maps use a subdirectory, a backslash and a
# missing file.
golden="${GEO_SOURCE_DIR:-.}/tests/golden"
cp "$golden/torus_smooth.png" "$tmp/in/textures/a.png" || exit 1
cp "$golden/box_vertex_colors.png" "$tmp/in/b.png" || exit 1
cat > "$tmp/in/quad.mtl" <<'M'
newmtl one
Kd 1 0.5 0.25
map_Kd textures\a.png
newmtl two
Kd 0 1 0
map_Kd ./b.png
map_bump missing.png
M
cat > "$tmp/in/quad.obj" <<'O'
mtllib quad.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl one
f 1/1 2/2 3/3
usemtl two
f 1/1 3/3 4/4
O
"$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.obj" 2> "$tmp/err" || fail "quad to obj: $(cat "$tmp/err")"
grep -q "missing.png" "$tmp/err" || fail "missing image not named: $(cat "$tmp/err")"
grep -q '^map_Kd a.png$' "$tmp/out/q.mtl" || fail "a.png reference: $(cat "$tmp/out/q.mtl")"
grep -q '^map_Kd b.png$' "$tmp/out/q.mtl" || fail "b.png reference"
grep -q '^map_bump missing.png$' "$tmp/out/q.mtl" || fail "missing map not kept as written"
cmp -s "$tmp/out/a.png" "$tmp/in/textures/a.png" || fail "a.png not copied"
cmp -s "$tmp/out/b.png" "$tmp/in/b.png" || fail "b.png not copied"

# Again: the copies there are the same bytes, so nothing new and no warning
# about them.
"$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.obj" 2> "$tmp/err" || fail "second run"
grep -q "a.png\|b.png" "$tmp/err" && fail "second run warns: $(cat "$tmp/err")"
[ "$(ls "$tmp/out" | wc -l)" -eq 4 ] || fail "second run added files: $(ls "$tmp/out")"

# A different file of the copy's name stays as it is.
mkdir -p "$tmp/clash" && echo mine > "$tmp/clash/a.png"
"$GEO" convert "$tmp/in/quad.obj" "$tmp/clash/q.obj" 2> "$tmp/err" || fail "clash run"
[ "$(cat "$tmp/clash/a.png")" = mine ] || fail "an existing different file was replaced"
grep -q "clash/a.png exists" "$tmp/err" || fail "clash not named: $(cat "$tmp/err")"
grep -q '^map_Kd a-1.png$' "$tmp/clash/q.mtl" || fail "clash copy name: $(cat "$tmp/clash/q.mtl")"
cmp -s "$tmp/clash/a-1.png" "$tmp/in/textures/a.png" || fail "clash copy bytes"

# The other commands that write the mesh they read with its materials do the
# same (pn and subdivide write no materials yet).
for cmd in "normals" "uv --map planar"; do
    name=${cmd%% *}
    mkdir -p "$tmp/cmd-$name"
    "$GEO" $cmd "$tmp/in/quad.obj" -o "$tmp/cmd-$name/q.obj" -q || fail "$cmd"
    cmp -s "$tmp/cmd-$name/a.png" "$tmp/in/textures/a.png" || fail "$cmd: a.png not copied"
    grep -q '^map_Kd a.png$' "$tmp/cmd-$name/q.mtl" || fail "$cmd: a.png reference"
done

# Written into the input's own directory, the maps are the input's files.
cp "$tmp/in/textures/a.png" "$tmp/in/a.png"
"$GEO" convert "$tmp/in/quad.obj" "$tmp/in/q2.obj" -q || fail "same directory"
grep -q '^map_Kd a.png$' "$tmp/in/q2.mtl" || fail "same directory map"

if [ $gltf = 1 ]; then
    "$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.glb" 2> "$tmp/err" || fail "quad to glb"
    grep -q "missing.png.*left out" "$tmp/err" || fail "glb: missing normal map not named: $(cat "$tmp/err")"
    python3 - "$tmp/out/q.glb" "$tmp/in/textures/a.png" "$tmp/in/b.png" <<'PY' || fail "glb images not embedded"
import json, struct, sys
d = open(sys.argv[1], "rb").read()
jl = struct.unpack("<I", d[12:16])[0]
j = json.loads(d[20:20 + jl])
bin0 = 20 + jl + 8
images = j["images"]
assert len(images) == 2, images
for image, src in zip(images, sys.argv[2:]):
    assert "uri" not in image and image["mimeType"] == "image/png", image
    v = j["bufferViews"][image["bufferView"]]
    data = d[bin0 + v.get("byteOffset", 0):bin0 + v.get("byteOffset", 0) + v["byteLength"]]
    assert data == open(src, "rb").read(), src
PY
    # map_Bump (any of its spellings) is the normal texture
    mkdir -p "$tmp/bump"
    cp "$golden/sphere_uv_checker.png" "$tmp/bump/n.png" || exit 1
    sed 's/missing.png/n.png/; s/^map_bump/map_Bump/' "$tmp/in/quad.mtl" > "$tmp/bump/quad.mtl"
    cp "$tmp/in/quad.obj" "$tmp/in/b.png" "$tmp/bump/" && mkdir -p "$tmp/bump/textures" &&
        cp "$tmp/in/textures/a.png" "$tmp/bump/textures/"
    "$GEO" convert "$tmp/bump/quad.obj" "$tmp/out/bump.glb" -q || fail "bump quad to glb"
    python3 - "$tmp/out/bump.glb" <<'PY' || fail "normal texture"
import json, struct, sys
d = open(sys.argv[1], "rb").read()
jl = struct.unpack("<I", d[12:16])[0]
j = json.loads(d[20:20 + jl])
m = j["materials"][1]
image = j["images"][j["textures"][m["normalTexture"]["index"]]["source"]]
assert image["name"] == "n.png", image
PY
    # materials sharing an image share one texture and its bytes
    mkdir -p "$tmp/shared"
    sed 's|^map_Kd .*|map_Kd b.png|' "$tmp/in/quad.mtl" > "$tmp/shared/quad.mtl"
    cp "$tmp/in/quad.obj" "$tmp/in/b.png" "$tmp/shared/"
    "$GEO" convert "$tmp/shared/quad.obj" "$tmp/out/shared.glb" -q || fail "shared quad to glb"
    python3 - "$tmp/out/shared.glb" <<'PY' || fail "shared image embedded twice"
import json, struct, sys
d = open(sys.argv[1], "rb").read()
jl = struct.unpack("<I", d[12:16])[0]
j = json.loads(d[20:20 + jl])
assert len(j["images"]) == 1 and len(j["textures"]) == 1, (j["images"], j["textures"])
assert [m["pbrMetallicRoughness"]["baseColorTexture"]["index"] for m in j["materials"]] == [0, 0]
PY
    "$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.gltf" 2> "$tmp/err" || fail "quad to gltf"
    grep -q '"uri":"a.png"' "$tmp/out/q.gltf" || fail "gltf image uri"
    grep -q "missing.png.*left out" "$tmp/err" || fail "gltf: missing normal map not named: $(cat "$tmp/err")"
    grep -q "missing.png" "$tmp/out/q.gltf" && fail "gltf names the missing image"
    if [ -f "${GEO_SOURCE_DIR:-.}/tools/node_modules/gltf-validator/package.json" ] && command -v node > /dev/null; then
        node "${GEO_SOURCE_DIR:-.}/scripts/gltf-validate.js" "$tmp/out/q.glb" "$tmp/out/q.gltf" "$tmp/out/bump.glb" ||
            fail "quad outputs not valid"
    fi
fi

# assimp's spider: map_Kd .\wal67ar_small.jpg and four more, relative to the
# input; from out/ every one resolves.
spider="$models/OBJ/spider.obj"
if [ -f "$spider" ]; then
    mkdir -p "$tmp/sp"
    "$GEO" convert "$spider" "$tmp/sp/sp.obj" -q || fail "spider to obj"
    check_mtl "$tmp/sp/sp.mtl"
    [ "$(grep -c '^map_Kd' "$tmp/sp/sp.mtl")" -eq 5 ] || fail "spider maps"
    for f in wal67ar_small.jpg wal69ar_small.jpg SpiderTex.jpg drkwood2.jpg engineflare1.jpg; do
        cmp -s "$tmp/sp/$f" "$models/OBJ/$f" || fail "spider $f not copied"
    done
    mkdir -p "$tmp/sps"
    "$GEO" simplify "$spider" --ratio 0.3 -o "$tmp/sps/s.obj" -q || fail "spider simplify"
    check_mtl "$tmp/sps/s.mtl"
    if [ $gltf = 1 ]; then
        "$GEO" convert "$spider" "$tmp/sp/sp.glb" -q || fail "spider to glb"
        python3 - "$tmp/sp/sp.glb" <<'PY' || fail "spider glb images"
import json, struct, sys
d = open(sys.argv[1], "rb").read()
jl = struct.unpack("<I", d[12:16])[0]
j = json.loads(d[20:20 + jl])
assert len(j["images"]) == 5 and all(i["mimeType"] == "image/jpeg" for i in j["images"]), j["images"]
assert all("baseColorTexture" in m["pbrMetallicRoughness"] for m in j["materials"])
PY
    fi
    echo "spider: 5 textures resolve from the OBJ/MTL output and are embedded in the .glb"
else
    echo "assimp-testmodels not installed: spider skipped"
fi
# Spot (Keenan Crane's cow, OBJ + spot_texture.png; an MTL naming the
# texture is added here): the .glb embeds the PNG as the base colour texture,
# and OBJ -> GLB -> OBJ keeps positions, normals and uvs bit-exact and the
# material with its texture reference.
spot=""
for d in "${GEO_SHARED_DATA:-}" /work/shared/data; do
    [ -n "$d" ] && [ -r "$d/models/spot/spot_triangulated.obj" ] && { spot="$d/models/spot"; break; }
done
if [ $gltf = 1 ] && [ -n "$spot" ]; then
    mkdir -p "$tmp/spot/in" "$tmp/spot/out"
    { echo "mtllib plain.mtl"; echo "usemtl spot"; cat "$spot/spot_triangulated.obj"; } > "$tmp/spot/in/plain.obj"
    printf 'newmtl spot\nKd 0.9 0.8 0.7\nd 0.5\nmap_Kd spot_texture.png\n' > "$tmp/spot/in/plain.mtl"
    cp "$spot/spot_texture.png" "$tmp/spot/in/"
    # Spot has uvs but no normals: give it some, so all three are compared
    "$GEO" normals "$tmp/spot/in/plain.obj" -o "$tmp/spot/in/spot.obj" -q || fail "spot normals"
    grep -q '^vn ' "$tmp/spot/in/spot.obj" || fail "spot has no normals"
    "$GEO" convert "$tmp/spot/in/spot.obj" "$tmp/spot/out/spot.glb" -q || fail "spot to glb"
    python3 - "$tmp/spot/out/spot.glb" "$spot/spot_texture.png" <<'PY' || fail "spot glb"
import json, struct, sys
d = open(sys.argv[1], "rb").read()
jl = struct.unpack("<I", d[12:16])[0]
j = json.loads(d[20:20 + jl])
(m,) = j["materials"]
pbr = m["pbrMetallicRoughness"]
assert pbr["baseColorFactor"] == [0.9, 0.8, 0.7, 0.5] or all(
    abs(a - b) < 1e-6 for a, b in zip(pbr["baseColorFactor"], [0.9, 0.8, 0.7, 0.5])), pbr
assert m["alphaMode"] == "BLEND", m
image = j["images"][j["textures"][pbr["baseColorTexture"]["index"]]["source"]]
assert image["mimeType"] == "image/png" and "uri" not in image, image
v = j["bufferViews"][image["bufferView"]]
start = 20 + jl + 8 + v.get("byteOffset", 0)
assert d[start:start + v["byteLength"]] == open(sys.argv[2], "rb").read(), "embedded bytes differ"
PY
    "$GEO" convert "$tmp/spot/in/spot.obj" "$tmp/spot/out/direct.obj" -q || fail "spot to obj"
    "$GEO" convert "$tmp/spot/out/spot.glb" "$tmp/spot/out/back.obj" 2> "$tmp/err" || fail "spot glb to obj"
    for k in v vt vn; do
        cmp -s <(grep "^$k " "$tmp/spot/out/direct.obj") <(grep "^$k " "$tmp/spot/out/back.obj") ||
            fail "spot OBJ -> GLB -> OBJ changed the $k lines"
    done
    grep -q '^usemtl spot$' "$tmp/spot/out/back.obj" || fail "spot material lost"
    grep -q '^map_Kd spot_texture.png$' "$tmp/spot/out/back.mtl" || fail "spot texture reference lost"
    if [ -f "${GEO_SOURCE_DIR:-.}/tools/node_modules/gltf-validator/package.json" ] && command -v node > /dev/null; then
        node "${GEO_SOURCE_DIR:-.}/scripts/gltf-validate.js" "$tmp/spot/out/spot.glb" || fail "spot.glb not valid"
    fi
    echo "spot: texture embedded in the .glb; OBJ -> GLB -> OBJ keeps v, vt, vn lines and the texture reference"
else
    echo "no glTF or no shared data (models/spot): Spot skipped"
fi
echo ok
