#!/bin/bash
# glTF in, glTF out keeps the scene: `geo convert` of assimp's multi-node
# samples gives the same nodes (names, world matrices), meshes, primitives
# (modes, materials, triangle counts), materials and image bytes (SHA-256),
# read by an independent reader here (python3's json and struct, not
# libgeo's), animations, skins and morph targets with the bytes of their
# accessors; `geo simplify` per primitive keeps the nodes, their transforms
# and the materials with fewer triangles; `geo normals` and `geo uv` keep
# them too, and name in a warning the animations, skins and morph targets
# they drop; the Khronos validator (when scripts/setup installed it) reports
# 0 errors on all of these; a non-glTF output still takes the scene flattened; an output that
# cannot be written exits 3 and leaves nothing.
set -u
: "${GEO:?GEO must point at the geo binary}"
src="${GEO_SOURCE_DIR:-.}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_gltf_scene"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
models="${ASSIMP_MODELS:-/usr/share/assimp/models}/glTF2"

grep -q '^GLTF=ON' "${GEO_BUILD_DIR:-.}/backends.txt" 2>/dev/null || { echo "built without glTF: skipped"; exit 77; }
[ -d "$models" ] || { echo "$models missing (Debian package assimp-testmodels): skipped"; exit 77; }
command -v python3 > /dev/null || { echo "python3 missing: skipped"; exit 77; }

cat > "$tmp/gltf_scene.py" << 'EOF'
# A glTF's scene as plain data: world matrix and mesh of each node, each
# primitive's mode, material and triangle count, the materials with glTF's
# defaults filled in, and each image's SHA-256.
import base64, hashlib, json, os, struct, sys, urllib.parse

def load(path):
    data = open(path, 'rb').read()
    binchunk = None
    if data[:4] == b'glTF':
        length, = struct.unpack_from('<I', data, 12)
        doc = json.loads(data[20:20 + length])
        at = 20 + length
        if at + 8 <= len(data):
            blen, = struct.unpack_from('<I', data, at)
            binchunk = data[at + 8:at + 8 + blen]
    else:
        doc = json.loads(data)
    base = os.path.dirname(path)
    def uri_bytes(uri):
        if uri.startswith('data:'):
            return base64.b64decode(uri.split(',', 1)[1])
        return open(os.path.join(base, urllib.parse.unquote(uri)), 'rb').read()
    buffers = [uri_bytes(b['uri']) if 'uri' in b else binchunk for b in doc.get('buffers', [])]
    def view_bytes(i):
        v = doc['bufferViews'][i]
        o = v.get('byteOffset', 0)
        return buffers[v['buffer']][o:o + v['byteLength']]
    return doc, uri_bytes, view_bytes

def mul(a, b):
    return [sum(a[k * 4 + r] * b[c * 4 + k] for k in range(4)) for c in range(4) for r in range(4)]

def local(n):
    if 'matrix' in n:
        return [float(x) for x in n['matrix']]
    t = n.get('translation', [0, 0, 0]); x, y, z, w = n.get('rotation', [0, 0, 0, 1]); s = n.get('scale', [1, 1, 1])
    r = [1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
         2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
         2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)]
    m = [0.0] * 16
    for c in range(3):
        for row in range(3):
            m[c * 4 + row] = r[c * 3 + row] * s[c]
    m[12:15] = t; m[15] = 1.0
    return m

def triangles(doc, p):
    mode = p.get('mode', 4)
    n = doc['accessors'][p['indices']]['count'] if 'indices' in p else doc['accessors'][p['attributes']['POSITION']]['count']
    return {4: n // 3, 5: max(n - 2, 0), 6: max(n - 2, 0)}.get(mode, 0), mode

def summary(path):
    doc, uri_bytes, view_bytes = load(path)
    nodes = doc.get('nodes', [])
    parent = {}
    for i, n in enumerate(nodes):
        for c in n.get('children', []):
            parent[c] = i
    world = {}
    def w(i):
        if i not in world:
            world[i] = mul(w(parent[i]), local(nodes[i])) if i in parent else local(nodes[i])
        return world[i]
    meshes = []
    for m in doc.get('meshes', []):
        meshes.append([(triangles(doc, p), p.get('material')) for p in m['primitives']])
    def f32(v):  # the scene holds floats: a file's doubles compare as the floats they round to
        if isinstance(v, float):
            return struct.unpack('<f', struct.pack('<f', v))[0]
        return tuple(f32(x) for x in v) if isinstance(v, (tuple, list)) else v
    mats = []
    for m in doc.get('materials', []):
        pbr = m.get('pbrMetallicRoughness', {})
        def ref(t, k=None):
            return None if t is None else (t['index'], t.get(k, 1.0) if k else None, 'extensions' in t)
        mats.append((m.get('name'), tuple(pbr.get('baseColorFactor', [1, 1, 1, 1])), pbr.get('metallicFactor', 1.0),
                     pbr.get('roughnessFactor', 1.0), ref(pbr.get('baseColorTexture')),
                     ref(pbr.get('metallicRoughnessTexture')), ref(m.get('normalTexture'), 'scale'),
                     ref(m.get('occlusionTexture'), 'strength'), ref(m.get('emissiveTexture')),
                     tuple(m.get('emissiveFactor', [0, 0, 0])), m.get('alphaMode', 'OPAQUE'),
                     m.get('alphaCutoff', 0.5) if m.get('alphaMode') == 'MASK' else None,
                     m.get('doubleSided', False), 'KHR_materials_unlit' in m.get('extensions', {})))
    mats = [f32(m) for m in mats]
    images = []
    for im in doc.get('images', []):
        b = view_bytes(im['bufferView']) if 'bufferView' in im else uri_bytes(im['uri'])
        images.append(hashlib.sha256(b).hexdigest())
    samplers = [tuple(sorted(dict({'wrapS': 10497, 'wrapT': 10497}, **s).items())) for s in doc.get('samplers', [])]
    textures = [(t.get('source'), t.get('sampler')) for t in doc.get('textures', [])]
    sizes = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
    comps = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4, 'MAT2': 4, 'MAT3': 9, 'MAT4': 16}
    def acc(i):  # an accessor's elements as bytes, with its type
        a = doc['accessors'][i]
        elem = sizes[a['componentType']] * comps[a['type']]
        if 'bufferView' not in a:
            return (a['type'], a['componentType'], hashlib.sha256(bytes(elem * a['count'])).hexdigest())
        v = doc['bufferViews'][a['bufferView']]
        b = view_bytes(a['bufferView'])[a.get('byteOffset', 0):]
        stride = v.get('byteStride', elem)
        data = b''.join(b[k * stride:k * stride + elem] for k in range(a['count']))
        return (a['type'], a['componentType'], a.get('normalized', False), hashlib.sha256(data).hexdigest())
    def resolved(obj, keys):  # accessor indices replaced by their contents
        return {k: (acc(v) if k in keys else v) for k, v in obj.items()}
    anims = [dict(a, samplers=[resolved(x, ('input', 'output')) for x in a['samplers']])
             for a in doc.get('animations', [])]
    skins = [resolved(x, ('inverseBindMatrices',)) for x in doc.get('skins', [])]
    kept = lambda k: k.startswith('JOINTS_') or k.startswith('WEIGHTS_')
    morph = [(m.get('weights'), [({k: acc(v) for k, v in p['attributes'].items() if kept(k)},
                                  [{k: acc(v) for k, v in t.items()} for t in p.get('targets', [])])
                                 for p in m['primitives']]) for m in doc.get('meshes', [])]
    extras = dict(animations=anims, skins=skins, morph=morph,
                  nodes=[(n.get('skin'), n.get('weights')) for n in nodes])
    return dict(extras=extras, nodes=[(n.get('name'), n.get('mesh'), tuple(n.get('children', []))) for n in nodes],
                world=[w(i) for i in range(len(nodes))], meshes=meshes, materials=mats, images=images,
                samplers=samplers, textures=textures, scenes=doc.get('scenes'), scene=doc.get('scene'))

def close(a, b):  # within float precision of the matrix's scale (the scene holds floats; a file may have doubles)
    scale = max(1.0, max(abs(x) for x in a))
    return all(abs(x - y) <= 1e-6 * scale for x, y in zip(a, b))

def check(what, a, b):
    if a != b:
        sys.exit('%s differ:\n  in:  %s\n  out: %s' % (what, str(a)[:600], str(b)[:600]))

kind, a_path, b_path = sys.argv[1:4]
a, b = summary(a_path), summary(b_path)
check('nodes', a['nodes'], b['nodes'])
check('scenes', (a['scenes'], a['scene']), (b['scenes'], b['scene']))
for i, (x, y) in enumerate(zip(a['world'], b['world'])):
    if not close(x, y):
        sys.exit('node %d world matrix: %s against %s' % (i, x, y))
check('materials', a['materials'], b['materials'])
check('textures', a['textures'], b['textures'])
check('samplers', a['samplers'], b['samplers'])
check('images (SHA-256)', a['images'], b['images'])
check('mesh and primitive counts', [len(m) for m in a['meshes']], [len(m) for m in b['meshes']])
check('primitive materials', [[p[1] for p in m] for m in a['meshes']], [[p[1] for p in m] for m in b['meshes']])
if kind in ('same', 'kept'):
    check('animations, skins and morph targets', a['extras'], b['extras'])
else:  # the geometry changed: only the animations that move nodes stay, as they were
    trs = [x for x in a['extras']['animations'] if all(c['target'].get('path') != 'weights' for c in x['channels'])]
    check('node animations', trs, b['extras']['animations'])
    if b['extras']['skins'] or any(w or any(j or t for j, t in p) for w, p in b['extras']['morph']) or \
            any(sk is not None or w is not None for sk, w in b['extras']['nodes']):
        sys.exit('skins or morph targets written after the geometry changed')
ta = [[p[0][0] for p in m] for m in a['meshes']]
tb = [[p[0][0] for p in m] for m in b['meshes']]
if kind == 'same':
    check('primitive triangle counts', ta, tb)
elif kind == 'fewer':
    if not all(y <= x for m, n in zip(ta, tb) for x, y in zip(m, n)) or sum(map(sum, tb)) >= sum(map(sum, ta)):
        sys.exit('simplified triangle counts: %s against %s' % (ta, tb))
print('%s: %d nodes, %d meshes, %d primitives, %d materials, %d images, %d -> %d triangles: %s' % (
    os.path.basename(b_path), len(b['nodes']), len(b['meshes']), sum(map(len, b['meshes'])), len(b['materials']),
    len(b['images']), sum(map(sum, ta)), sum(map(sum, tb)), kind))
EOF
compare() { python3 "$tmp/gltf_scene.py" "$@" || fail "compare $*"; }

outputs=()
engine="$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"
mkdir -p "$tmp/gltf"
for out in "$tmp/engine.glb" "$tmp/gltf/engine.gltf"; do
    "$GEO" convert "$engine" "$out" -q || fail "convert engine to $out"
    compare same "$engine" "$out"
    outputs+=("$out")
done
# glTF back to glTF through the other container: the same again
"$GEO" convert "$tmp/gltf/engine.gltf" "$tmp/engine2.glb" -q || fail "convert engine.gltf"
compare same "$engine" "$tmp/engine2.glb"

for box in BoxTextured-glTF/BoxTextured.gltf BoxTextured-glTF-Binary/BoxTextured.glb \
           BoxTextured-glTF-Embedded/BoxTextured.gltf textureTransform/TextureTransformTest.gltf; do
    in="$models/$box"
    d="$tmp/$(dirname "$box")"
    mkdir -p "$d"
    "$GEO" convert "$in" "$d/out.glb" -q || fail "convert $box to .glb"
    "$GEO" convert "$in" "$d/out.gltf" -q || fail "convert $box to .gltf"
    compare same "$in" "$d/out.glb"
    compare same "$in" "$d/out.gltf"
    outputs+=("$d/out.glb" "$d/out.gltf")
done
# a .gltf's images are files beside it, their bytes the input's
ls "$tmp/BoxTextured-glTF-Binary/"*.png > /dev/null 2>&1 || fail "no image file beside the .gltf"

# per-primitive processing keeps the scene
"$GEO" simplify "$engine" --ratio 0.2 -o "$tmp/engine-s.glb" 2> "$tmp/err" || fail "simplify: $(cat "$tmp/err")"
grep -q "primitive(s) of 29 mesh(es) simplified, 82 node(s) kept" "$tmp/err" || fail "simplify summary: $(cat "$tmp/err")"
compare fewer "$engine" "$tmp/engine-s.glb"
"$GEO" simplify "$engine" --triangles 20000 -o "$tmp/gltf/engine-s.gltf" -q --json > "$tmp/s.json" ||
    fail "simplify --triangles"
compare fewer "$engine" "$tmp/gltf/engine-s.gltf"
"$GEO" simplify "$models/BoxTextured-glTF/BoxTextured.gltf" --ratio 0.5 -o "$tmp/box-s.glb" -q || fail "simplify box"
# its six faces are separate squares: nothing to collapse, but the material and texture stay
compare any "$models/BoxTextured-glTF/BoxTextured.gltf" "$tmp/box-s.glb"
"$GEO" normals "$engine" --crease 40 -o "$tmp/engine-n.glb" -q || fail "normals"
compare any "$engine" "$tmp/engine-n.glb"
"$GEO" uv "$engine" --map box -o "$tmp/engine-uv.glb" -q || fail "uv"
compare any "$engine" "$tmp/engine-uv.glb"
outputs+=("$tmp/engine-s.glb" "$tmp/gltf/engine-s.gltf" "$tmp/box-s.glb" "$tmp/engine-n.glb" "$tmp/engine-uv.glb")

# animations, skins and morph targets: kept verbatim by convert (their
# accessors' bytes compared); where the geometry changes, the animations
# that move nodes stay and the rest is named in a warning
skin="$models/simple_skin/simple_skin.gltf"
morph="$models/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf"
for f in "$skin" "$morph"; do
    [ -f "$f" ] || continue
    b=$(basename "$f" .gltf)
    "$GEO" convert "$f" "$tmp/$b.glb" 2> "$tmp/err" || fail "convert $b"
    [ -s "$tmp/err" ] && fail "convert $b warns: $(cat "$tmp/err")"
    "$GEO" convert "$f" "$tmp/gltf/$b.gltf" -q || fail "convert $b to .gltf"
    compare same "$f" "$tmp/$b.glb"
    compare same "$f" "$tmp/gltf/$b.gltf"
    "$GEO" normals "$f" -o "$tmp/$b-n.glb" 2> "$tmp/err" || fail "normals $b"
    grep -q "warning: dropped" "$tmp/err" || fail "no warning naming what normals dropped: $(cat "$tmp/err")"
    cp "$tmp/err" "$tmp/$b-n.err"
    compare any "$f" "$tmp/$b-n.glb"
    "$GEO" simplify "$f" --ratio 0.5 -o "$tmp/$b-s.gltf" -q || fail "simplify $b"
    compare any "$f" "$tmp/$b-s.gltf"
    "$GEO" convert "$f" "$tmp/$b-o.glb" --optimize-order 2> "$tmp/err" || fail "convert --optimize-order $b"
    grep -q "warning: dropped" "$tmp/err" || fail "--optimize-order kept what refers to vertex order"
    compare any "$f" "$tmp/$b-o.glb"
    outputs+=("$tmp/$b.glb" "$tmp/gltf/$b.gltf" "$tmp/$b-n.glb" "$tmp/$b-s.gltf" "$tmp/$b-o.glb")
done
if [ -f "$skin" ]; then # its animation turns joints: kept, the skin dropped
    grep -q "dropped 1 skin (#0): the geometry they refer to changes; kept 1 animation (#0)" "$tmp/simple_skin-n.err" ||
        fail "skin: $(cat "$tmp/simple_skin-n.err")"
fi
if [ -f "$morph" ]; then # its animation drives the morph weights: dropped with them
    grep -q "dropped 1 animation of morph weights (Square), morph targets of 1 mesh (Cube)" \
        "$tmp/AnimatedMorphCube-n.err" || fail "morph: $(cat "$tmp/AnimatedMorphCube-n.err")"
fi

# a non-glTF output takes the scene flattened, as before
"$GEO" simplify "$engine" --ratio 0.5 -o "$tmp/engine-s.obj" -q || fail "simplify to OBJ"
[ -s "$tmp/engine-s.obj" ] || fail "no OBJ"

# an output that cannot be written: exit 3, nothing left
: > "$tmp/file"
for cmd in "convert $engine $tmp/file/x.glb" "convert $engine $tmp/file/x.gltf" \
           "simplify $engine --ratio 0.5 -o $tmp/file/x.glb"; do
    # shellcheck disable=SC2086
    "$GEO" $cmd -q 2> "$tmp/err"
    rc=$?
    [ $rc -eq 3 ] || fail "$cmd: exit $rc, expected 3: $(cat "$tmp/err")"
done
left=$(find "$tmp" -name 'x.*' -o -name '*geo-tmp*')
[ -z "$left" ] || fail "a failed write left: $left"
# the .gltf's side file comes first: a .gltf that cannot be written after it leaves no .bin
mkdir -p "$tmp/taken.gltf"
"$GEO" convert "$engine" "$tmp/taken.gltf" -q 2> "$tmp/err"
rc=$?
[ $rc -eq 3 ] || fail "convert onto a directory: exit $rc: $(cat "$tmp/err")"
[ -e "$tmp/taken.bin" ] && fail "a .bin was left beside the .gltf that failed"

# a mesh written without its materials refers to none (it used to name materials it left out)
spider="${ASSIMP_MODELS:-/usr/share/assimp/models}/OBJ/spider.obj"
if [ -f "$spider" ]; then
    "$GEO" convert "$spider" "$tmp/spider-nm.glb" --no-materials -q 2> /dev/null || fail "convert --no-materials"
    outputs+=("$tmp/spider-nm.glb")
fi

# the Khronos validator on every output, when scripts/setup installed it
if command -v node > /dev/null && [ -f "$src/tools/node_modules/gltf-validator/package.json" ]; then
    node "$src/scripts/gltf-validate.js" "${outputs[@]}" > "$tmp/report" 2>&1
    rc=$?
    cat "$tmp/report"
    [ $rc -eq 0 ] || fail "the validator reports errors"
    echo "${#outputs[@]} files, 0 validator errors"
else
    echo "gltf-validator not installed (scripts/setup): validation skipped"
fi
echo ok
