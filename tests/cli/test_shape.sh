#!/bin/bash
# geo shape end to end: every shape written as OBJ, read back by `geo info`
# (watertight, Euler characteristic, counts), JSON figures against closed
# forms, seams, stdout, usage and limit errors with their exit codes, no
# partial outputs, and the demo files.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_shape
rm -rf "$dir" && mkdir -p "$dir"

# name, arguments, closed?, Euler characteristic, vertices, faces (welded layout)
cases=$dir/cases.txt
cat > "$cases" <<'CASES'
sphere --segments_16_--rings_8_--radius_2 closed 2 114 224
icosphere --level_2 closed 2 162 320
icosphere --level_0 closed 2 12 20
ellipsoid --radii_2,1,0.5 closed 2 482 960
torus --segments_12_--rings_6_--major_2_--minor_0.5 closed 0 72 144
cone --segments_10_--rings_2_--height_3 closed 2 22 40
cone --segments_10_--no-caps open 1 11 10
cylinder --segments_10_--rings_3 closed 2 42 80
cylinder --segments_10_--no-caps open 0 20 20
box --segments_2_--size_1,2,3 closed 2 26 48
grid --segments_4_--rings_2_--size_2,3 open 1 15 16
CASES
n=0
while read -r name args _; do
    n=$((n + 1))
    # shellcheck disable=SC2086
    "$GEO" shape "$name" ${args//_/ } -o "$dir/$n.obj" --json -q > "$dir/$n.json"
    "$GEO" info "$dir/$n.obj" --json > "$dir/$n.info.json"
done < "$cases"

# --seams: more vertices, same surface; the copies show as boundary edges by index.
"$GEO" shape sphere --segments 16 --rings 8 --radius 2 --seams -o "$dir/seams.obj" --json -q > "$dir/seams.json"
"$GEO" info "$dir/seams.obj" --json > "$dir/seams.info.json"

# Counts and topology read back from the files; figures against closed forms:
# the box and grid exactly, the torus by the discrete Pappus theorem
# n sin(2π/n) (k/2) r² sin(2π/k) R, the sphere inscribed in its ball.
python3 - "$dir" "$cases" <<'PY'
import json, math, sys
d = sys.argv[1]
load = lambda name: json.load(open("%s/%s.json" % (d, name)))
for n, line in enumerate(open(sys.argv[2]), 1):
    _, _, closed, euler, vertices, faces = line.split()
    closed, euler, vertices, faces = closed == "closed", int(euler), int(vertices), int(faces)
    s, i = load(n), load("%d.info" % n)
    name = s["shape"]
    assert s["vertices"] == vertices and s["faces"] == faces, (name, s)
    assert i["vertices"] == vertices and i["faces"] == faces == i["triangles"], (name, i)
    assert i["normals"] and i["uvs"], (name, i)
    assert i["euler"] == euler and i["components"] == 1, (name, i)
    assert i["nonmanifold_edges"] == 0 and i["inconsistent_edges"] == 0 and i["degenerate_faces"] == 0, (name, i)
    assert abs(i["area"] - s["area"]) <= 1e-9 * s["area"], (name, s, i)
    if closed:
        assert s["closed"] and i["closed"] and i["boundary_edges"] == 0, (name, i)
        assert s["volume"] > 0 and abs(i["volume"] - s["volume"]) <= 1e-9 * s["volume"], (name, s, i)
    else:
        assert not s["closed"] and s["volume"] is None and i["boundary_edges"] > 0, (name, s, i)
sphere, torus, box, grid = load(1), load(5), load(10), load(11)
assert abs(box["volume"] - 6) < 1e-6 and abs(box["area"] - 22) < 1e-5, box
assert abs(grid["area"] - 6) < 1e-6, grid
n, k, R, r = 12, 6, 2.0, 0.5
exact = n * math.sin(2 * math.pi / n) * k / 2 * r * r * math.sin(2 * math.pi / k) * R
assert abs(torus["volume"] - exact) < 1e-5 * exact, (torus, exact)
assert 0.9 * 4 / 3 * math.pi * 8 < sphere["volume"] < 4 / 3 * math.pi * 8, sphere
s, i = load("seams"), load("seams.info")
assert s["seams"] and s["vertices"] == 16 * 2 + 7 * 17 and s["faces"] == sphere["faces"], s
assert i["boundary_edges"] > 0 and i["nonmanifold_edges"] == 0, i
assert abs(s["volume"] - sphere["volume"]) < 1e-9 * sphere["volume"], (s, sphere)
PY

"$GEO" shape box --seams -o "$dir/cube.obj" -q
[ "$(grep -c '^v ' "$dir/cube.obj")" -eq 24 ] || { echo "seamed cube: expected 24 vertices"; exit 1; }

# Standard output.
"$GEO" shape icosphere --level 1 -o - --format obj | grep -c '^f ' | grep -qx 80

# Usage errors exit 2, and so do sizes past a limit: a shape reads no data, so
# only its option values can ask for too much (README, exit codes); there is a
# message and nothing is written.
expect() {
    local want=$1 out=$2; shift 2
    set +e
    "$GEO" shape "$@" -o "$dir/$out" 2>"$dir/$out.err" >/dev/null
    local rc=$?
    set -e
    [ $rc -eq "$want" ] || { echo "geo shape $*: exit $rc, expected $want"; cat "$dir/$out.err"; exit 1; }
    [ -s "$dir/$out.err" ] || { echo "geo shape $*: no message"; exit 1; }
    [ ! -e "$dir/$out" ] || { echo "geo shape $*: wrote $out"; exit 1; }
}
expect 2 bad1.obj teapot
expect 2 bad2.obj box --major 2
expect 2 bad3.obj sphere --segments 2
expect 2 bad4.obj sphere --segments many
expect 2 bad5.obj sphere --radius -1
expect 2 bad6.obj torus --major 1 --minor 1
expect 2 bad7.obj box --size 1,2
expect 2 bad8.obj cylinder --radius nan
expect 2 bad9.obj sphere --frobnicate
expect 2 big1.obj sphere --segments 100000 --rings 100000
expect 2 big2.obj icosphere --level 12
expect 2 big3.obj torus --segments 4000000000
grep -q "exceed" "$dir/big1.obj.err"
set +e
"$GEO" shape sphere 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "missing -o: exit $rc"; exit 1; }
"$GEO" shape sphere -o - --json 2>/dev/null >/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "--json to stdout: exit $rc"; exit 1; }
set -e
"$GEO" shape --help | grep -q "icosphere"
if ls "$dir" | grep -q '\.tmp'; then echo "temp file left behind"; exit 1; fi

# The demo's shapes: every listed file exists and the closed ones are watertight.
"$GEO" demo -o "$dir/demo" > "$dir/demo.log" || true
for f in sphere icosphere ellipsoid torus cone cylinder; do
    grep -q "shape_$f.obj" "$dir/demo.log" || { echo "demo did not list shape_$f.obj"; exit 1; }
    "$GEO" info "$dir/demo/shape_$f.obj" --json > "$dir/demo_$f.json"
done
python3 - "$dir"/demo_*.json <<'PY'
import json, sys
for p in sys.argv[1:]:
    i = json.load(open(p))
    assert i["closed"] and i["boundary_edges"] == 0, (p, i)
PY
[ -s "$dir/demo/shape_box_seams.obj" ] && [ -s "$dir/demo/shape_grid.obj" ]
echo "geo shape: ok"
