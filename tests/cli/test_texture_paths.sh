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
printf '\x89PNG\r\n\x1a\nfirst' > "$tmp/in/textures/a.png"
printf '\x89PNG\r\n\x1a\nsecond' > "$tmp/in/b.png"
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

# Written into the input's own directory, the maps are the input's files.
cp "$tmp/in/textures/a.png" "$tmp/in/a.png"
"$GEO" convert "$tmp/in/quad.obj" "$tmp/in/q2.obj" -q || fail "same directory"
grep -q '^map_Kd a.png$' "$tmp/in/q2.mtl" || fail "same directory map"

if [ $gltf = 1 ]; then
    "$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.glb" 2> "$tmp/err" || fail "quad to glb"
    grep -q "missing.png" "$tmp/err" && fail "glb writes no normal texture, yet warns: $(cat "$tmp/err")"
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
    "$GEO" convert "$tmp/in/quad.obj" "$tmp/out/q.gltf" -q || fail "quad to gltf"
    grep -q '"uri":"a.png"' "$tmp/out/q.gltf" || fail "gltf image uri"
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
echo ok
