#!/bin/bash
# geo simplify --backend geo|openmesh|cgal on a generated sphere: the same
# JSON keys from every backend, the count reached, the result checked by
# geo compare; peers refuse non-manifold input (exit 1) and a backend that
# is not built in exits 4. Skips when neither peer is built in.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_simplify_backends
rm -rf "$dir" && mkdir -p "$dir"
"$GEO" shape sphere --segments 64 --rings 32 -o "$dir/sphere.obj" -q
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n' > "$dir/fin.obj"
printf 'v 0 0 0\nv 1 0 nan\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n' > "$dir/nan.obj"

peers=0
for backend in geo openmesh cgal; do
    set +e
    "$GEO" simplify "$dir/sphere.obj" --backend $backend --ratio 0.1 -o "$dir/$backend.obj" --json \
        > "$dir/$backend.json" 2> "$dir/$backend.err"
    rc=$?
    set -e
    if [ $rc -eq 4 ] && [ $backend != geo ]; then
        grep -q "not built in" "$dir/$backend.err"
        [ ! -e "$dir/$backend.obj" ]
        echo "geo simplify --backend $backend: not built in"
        continue
    fi
    [ $rc -eq 0 ] || { cat "$dir/$backend.err"; echo "--backend $backend: exit $rc"; exit 1; }
    [ $backend = geo ] || peers=$((peers + 1))
    "$GEO" compare "$dir/sphere.obj" "$dir/$backend.obj" --samples 20000 --json > "$dir/$backend.cmp.json"
    python3 - "$backend" "$dir/$backend.json" "$dir/$backend.cmp.json" <<'PY'
import json, sys
backend, s, c = sys.argv[1], json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
for k in ("triangles_in", "triangles_out", "error", "seconds", "backend"):
    assert k in s, (backend, k)
assert s["backend"] == backend, s
target = round(0.1 * s["triangles_in"])
assert target - 2 <= s["triangles_out"] <= target + 1, s
assert s["error"] is not None and 0 < s["error"] < 0.05, s
assert c["manifold_b"] and c["hausdorff_rel"] < 0.02, c
print("geo simplify --backend %s: %d -> %d triangles, hausdorff/diag %.4f, %d flips"
      % (backend, s["triangles_in"], s["triangles_out"], c["hausdorff_rel"], c["flips"]))
PY
    if [ $backend != geo ]; then
        set +e
        "$GEO" simplify "$dir/fin.obj" --backend $backend --triangles 1 -o "$dir/bad.obj" 2> "$dir/fin.err"; rc=$?
        [ $rc -eq 1 ] && grep -q "manifold" "$dir/fin.err" || { cat "$dir/fin.err"; echo "fin: exit $rc"; exit 1; }
        "$GEO" simplify "$dir/nan.obj" --backend $backend -o "$dir/bad.obj" 2>/dev/null; rc=$?
        [ $rc -eq 1 ] || { echo "nan: exit $rc"; exit 1; }
        "$GEO" simplify "$dir/sphere.obj" --backend $backend --levels 0.5,0.1 -o "$dir/bad_%d.obj" 2>/dev/null; rc=$?
        [ $rc -eq 2 ] || { echo "--levels with a peer: exit $rc"; exit 1; }
        set -e
        [ ! -e "$dir/bad.obj" ] && [ ! -e "$dir/bad_0.obj" ]
    fi
done

set +e
"$GEO" simplify "$dir/sphere.obj" --backend meshlab -o "$dir/bad.obj" 2>/dev/null; rc=$?
set -e
[ $rc -eq 2 ] || { echo "unknown backend: exit $rc"; exit 1; }
[ $peers -gt 0 ] || { echo "geo simplify --backend: no peer built in, skipped"; exit 77; }
echo "geo simplify --backend: ok"
