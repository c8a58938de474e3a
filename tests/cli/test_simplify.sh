#!/bin/bash
# geo simplify / geo compare end to end on a generated sphere: JSON keys,
# levels from one pass, progressive output, and errors with their exit codes.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_simplify
rm -rf "$dir" && mkdir -p "$dir"
"$GEO" shape sphere --segments 64 --rings 32 -o "$dir/sphere.obj" -q

"$GEO" simplify "$dir/sphere.obj" --ratio 0.1 -o "$dir/s10.obj" --json > "$dir/s.json"
"$GEO" compare "$dir/sphere.obj" "$dir/s10.obj" --samples 20000 --json > "$dir/c.json"
python3 - "$dir/s.json" "$dir/c.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); c = json.load(open(sys.argv[2]))
for k in ("triangles_in", "triangles_out", "error", "seconds"):
    assert k in s, k
assert abs(s["triangles_out"] - round(0.1 * s["triangles_in"])) <= 1, s
for k in ("hausdorff", "mean", "rms", "diag", "hausdorff_rel", "rms_rel", "flips", "manifold_a", "manifold_b"):
    assert k in c, k
assert c["manifold_b"] and c["hausdorff_rel"] < 0.02, c
PY
"$GEO" info "$dir/s10.obj" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["boundary_edges"] == 0 and d["euler"] == 2, d'

# A target the surface cannot reach (a closed surface ends as a tetrahedron)
# is said to be missed; one that is reached is not.
"$GEO" simplify "$dir/sphere.obj" --triangles 1 -o "$dir/s1.obj" 2> "$dir/s1.err"
grep -q "warning: stopped at 4 triangles, above the target of 1" "$dir/s1.err" || { cat "$dir/s1.err"; exit 1; }
"$GEO" simplify "$dir/sphere.obj" --ratio 0.1 -o "$dir/s10b.obj" 2> "$dir/s10.err"
if grep -q warning "$dir/s10.err"; then cat "$dir/s10.err"; exit 1; fi

"$GEO" simplify "$dir/sphere.obj" --levels 0.5,0.1,0.01 -o "$dir/lv_%d.obj" -q --progressive "$dir/sphere.pm"
for i in 0 1 2; do test -s "$dir/lv_$i.obj"; done
head -1 "$dir/sphere.pm" | grep -qx "geopm 1"

"$GEO" simplify "$dir/sphere.obj" --ratio 0.1 --attribute-weights uv=1,normal=0.5 -o "$dir/w10.obj" --json > "$dir/w.json"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); assert abs(s["triangles_out"] - round(0.1 * s["triangles_in"])) <= 1, s' "$dir/w.json"

set +e
for spec in uv normal=1,uv= colour=1 uv=-1 uv=1,; do
    "$GEO" simplify "$dir/sphere.obj" --attribute-weights "$spec" -o "$dir/bad.obj" 2>/dev/null; rc=$?
    [ $rc -eq 2 ] || { echo "--attribute-weights $spec: exit $rc"; exit 1; }
done
"$GEO" simplify "$dir/sphere.obj" --ratio 2 -o "$dir/bad.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "ratio 2: exit $rc"; exit 1; }
"$GEO" simplify "$dir/sphere.obj" --levels 0.1,0.5 -o "$dir/bad_%d.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "increasing levels: exit $rc"; exit 1; }
printf 'v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n' > "$dir/nan.obj"
"$GEO" simplify "$dir/nan.obj" -o "$dir/bad.obj" 2>/dev/null; rc=$?
[ $rc -eq 1 ] || { echo "nan: exit $rc"; exit 1; }
set -e
[ ! -e "$dir/bad.obj" ] && [ ! -e "$dir/bad_0.obj" ]
echo "geo simplify: ok"
