#!/bin/bash
# geo terrain end to end: every method and output format, JSON figures,
# LOD mesh read back and checked with geo info, size rounding, limits and
# usage errors with their exit codes, no partial outputs.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_terrain
rm -rf "$dir" && mkdir -p "$dir"

for m in fft diamond-square square-square perlin simplex fbm ridged turbulence; do
    "$GEO" terrain --method $m --size 128 --seed 3 -o "$dir/$m.pgm" --json > "$dir/$m.json"
    python3 - "$dir/$m.json" "$dir/$m.pgm" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for key in ("size", "min", "max", "mean", "beta_measured", "seconds"):
    assert key in s, key
assert s["min"] < s["mean"] < s["max"], s
data = open(sys.argv[2], "rb").read()
head = data.split(b"\n", 3)
assert head[0] == b"P5" and head[2] == b"65535", head[:3]
w, h = map(int, head[1].split())
assert w == h == s["size"], (w, h, s["size"])
assert len(head[3]) == 2 * w * h
PY
done

# FFT: the measured slope follows --beta.
"$GEO" terrain --method fft --size 256 --beta 3 -o "$dir/b3.png" --json \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert abs(s["beta_measured"] - 3) < 0.1, s'
# Diamond-square and square-square: the slope follows --beta (or --roughness H
# as beta = 2H + 2) over the whole fit range too.
for spec in "diamond-square 513 2.4 --tile" "diamond-square 513 3" "square-square 512 2" "square-square 512 4"; do
    set -- $spec
    "$GEO" terrain --method $1 --size $2 --beta $3 ${4:-} -o "$dir/slope.pfm" --json \
        | python3 -c 'import json,sys; s=json.load(sys.stdin); b=float(sys.argv[1]); assert abs(s["beta_measured"] - b) < 0.1, (b, s)' $3
done
"$GEO" terrain --method diamond-square --size 513 --roughness 0.5 --tile -o "$dir/slope.pfm" --json \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert abs(s["beta_measured"] - 3) < 0.1, s'
# The square-square pyramid: OUT_k.ext for every level, sizes doubling from 1,
# listed in the JSON; the finest level is the main output.
"$GEO" terrain --method square-square --size 64 --beta 3 --seed 2 --pyramid -o "$dir/pyr.pgm" --json > "$dir/pyr.json"
python3 - "$dir/pyr.json" "$dir" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
levels = s["pyramid"]
assert [l["level"] for l in levels] == list(range(7)), levels
for l in levels:
    assert l["size"] == 2 ** l["level"], l
    assert os.path.basename(l["file"]) == "pyr_%d.pgm" % l["level"], l
    head = open(l["file"], "rb").read().split(b"\n", 3)
    assert head[0] == b"P5" and list(map(int, head[1].split())) == [l["size"]] * 2, (l, head[:2])
assert open(levels[-1]["file"], "rb").read() == open(os.path.join(sys.argv[2], "pyr.pgm"), "rb").read()
assert levels[-1]["min"] == s["min"] and levels[-1]["max"] == s["max"]
PY
# Same seed, same bytes; another seed, other bytes.
"$GEO" terrain --method fbm --size 96 --seed 5 -o "$dir/a.r32" -q
"$GEO" terrain --method fbm --size 96 --seed 5 -o "$dir/b.r32" -q
"$GEO" terrain --method fbm --size 96 --seed 6 -o "$dir/c.r32" -q
cmp -s "$dir/a.r32" "$dir/b.r32"
! cmp -s "$dir/a.r32" "$dir/c.r32"
[ "$(stat -c %s "$dir/a.r32")" -eq $((96 * 96 * 4)) ]
"$GEO" terrain --method ridged --size 64 -o "$dir/r.r16" -q
[ "$(stat -c %s "$dir/r.r16")" -eq $((64 * 64 * 2)) ]
"$GEO" terrain --method perlin --size 64 -o "$dir/p.pfm" -q
head -c 2 "$dir/p.pfm" | grep -qx Pf
"$GEO" terrain --method midpoint --size 65 -o "$dir/profile.r32" --json \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert s["size"] == 65 and s["height_samples"] == 1, s'
# Erosion runs and keeps the map finite.
"$GEO" terrain --method diamond-square --size 129 --erode thermal --iterations 20 -o "$dir/th.pgm" -q
"$GEO" terrain --method diamond-square --size 129 --erode hydraulic --iterations 5000 -o "$dir/hy.pgm" -q

# Sizes that are not 2^n+1 are rounded with a warning, or rejected with --strict-size.
"$GEO" terrain --method diamond-square --size 100 -o "$dir/ds.png" --json 2>"$dir/warn.txt" \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert s["size"] == 129 and s["size_rounded"], s'
grep -q "rounded up to 129" "$dir/warn.txt"

# Grid mesh and LOD mesh: read back, the LOD mesh has no cracks (its only
# boundary is the terrain's outline: 4 * 128 edges at most) and fewer triangles.
"$GEO" terrain --method diamond-square --size 129 --mesh "$dir/grid.obj" -q
"$GEO" terrain --method diamond-square --size 129 --mesh "$dir/lod.obj" --lod-eye 0,40,0 --lod-error 8 --patch 17 --json > "$dir/lod.json"
"$GEO" info "$dir/grid.obj" --json > "$dir/grid_info.json"
"$GEO" info "$dir/lod.obj" --json > "$dir/lod_info.json"
python3 - "$dir/lod.json" "$dir/grid_info.json" "$dir/lod_info.json" <<'PY'
import json, sys
lod, grid, info = (json.load(open(p)) for p in sys.argv[1:])
assert grid["triangles"] == 2 * 128 * 128, grid
assert grid["boundary_edges"] == 4 * 128, grid
assert info["triangles"] == lod["mesh"]["triangles"] < grid["triangles"], (info, lod)
assert 16 <= info["boundary_edges"] <= 4 * 128, info
assert info["nonmanifold_edges"] == 0 and info["components"] == 1, info
assert sum(1 for n in lod["mesh"]["patches_per_level"] if n) >= 2, lod
PY

# Errors: exit codes and no partial files.
set +e
"$GEO" terrain --method bogus -o "$dir/x1.png" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "unknown method: exit $rc"; exit 1; }
"$GEO" terrain --method fft -o "$dir/x2.txt" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "unknown format: exit $rc"; exit 1; }
"$GEO" terrain --method diamond-square --size 100 --strict-size -o "$dir/x3.png" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "strict size: exit $rc"; exit 1; }
"$GEO" terrain --method fft --size 40000 -o "$dir/x4.png" 2>"$dir/err.txt"; rc=$?
[ $rc -eq 2 ] || { echo "memory limit (a bad --size for it, found at parse time): exit $rc"; exit 1; }
grep -q "limit" "$dir/err.txt"
"$GEO" terrain --method fft --beta nan -o "$dir/x5.png" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "nan beta: exit $rc"; exit 1; }
"$GEO" terrain --method fft --size 64 -o "$dir/missing/dir/x6.png" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "unwritable: exit $rc"; exit 1; }
"$GEO" terrain --method fft --size 100 --mesh "$dir/x7.obj" --lod-eye 1,2 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "bad eye: exit $rc"; exit 1; }
"$GEO" terrain --method perlin --size 100 --mesh "$dir/x8.obj" --lod-eye 1,2,3 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "lod size: exit $rc"; exit 1; }
"$GEO" terrain --method diamond-square --beta 5 -o "$dir/x9.png" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "diamond-square beta: exit $rc"; exit 1; }
"$GEO" terrain --method fft --pyramid -o "$dir/x10.png" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "pyramid method: exit $rc"; exit 1; }
"$GEO" terrain --method square-square --size 64 --pyramid -o "$dir/missing/dir/x11.png" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "pyramid unwritable: exit $rc"; exit 1; }
set -e
for f in x1.png x2.txt x3.png x4.png x5.png x7.obj x8.obj x9.png x10.png x10_0.png; do
    [ ! -e "$dir/$f" ] || { echo "partial output $f"; exit 1; }
done
ls "$dir" | grep -q '\.tmp\.' && { echo "temp file left"; exit 1; }
# geo fractal: Koch curve dimension ln4/ln3 within 0.03 through SVG and OBJ,
# a tree mesh, escape-time images, and its errors.
"$GEO" fractal koch --depth 7 -o "$dir/koch.svg" -q
"$GEO" fractal koch --depth 6 -o "$dir/koch.obj" -q
for f in koch.svg koch.obj; do
    "$GEO" fractal dimension "$dir/$f" --json \
        | python3 -c 'import json,sys,math; s=json.load(sys.stdin); assert abs(s["dimension"] - math.log(4)/math.log(3)) < 0.03, s'
done
"$GEO" fractal tree --depth 5 --seed 4 -o "$dir/tree.obj" --json \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert s["leaves"] == 3**5 and s["branches"] == 121, s'
"$GEO" info "$dir/tree.obj" --json | python3 -c 'import json,sys; s=json.load(sys.stdin); assert s["triangles"] == 121*12 + 243*2, s'
"$GEO" fractal mandelbrot --size 200x150 -o "$dir/m.png" -q
"$GEO" fractal julia --size 200x150 --c -0.8,0.156 -o "$dir/j.png" -q
"$GEO" fractal dimension "$dir/m.png" --json | python3 -c 'import json,sys; s=json.load(sys.stdin); assert 1.5 < s["dimension"] <= 2.0, s'
set +e
"$GEO" fractal koch --depth 11 -o "$dir/y1.svg" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "koch depth: exit $rc"; exit 1; }
"$GEO" fractal mandelbrot -o "$dir/y2.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "set format: exit $rc"; exit 1; }
"$GEO" fractal dragon -o "$dir/y3.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "unknown fractal: exit $rc"; exit 1; }
printf '<svg><polyline points="0,0 nan,1"/></svg>' > "$dir/bad.svg"
"$GEO" fractal dimension "$dir/bad.svg" 2>/dev/null; rc=$?
[ $rc -eq 1 ] || { echo "bad svg: exit $rc"; exit 1; }
"$GEO" fractal dimension "$dir/none.png" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "missing file: exit $rc"; exit 1; }
set -e
[ ! -e "$dir/y1.svg" ] && [ ! -e "$dir/y2.obj" ]
echo ok
