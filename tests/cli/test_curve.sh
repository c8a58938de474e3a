#!/bin/bash
# geo curve / tessellate / pn / subdivide: outputs, JSON stats, exit codes on bad input.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp=${GEO_TEST_TMP:-/tmp}/cli_curve.$$
mkdir -p "$tmp"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_rc() { # expected command...
    local want=$1; shift
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    [ "$rc" -eq "$want" ] || { cat "$tmp/err" >&2; fail "exit $rc (want $want): $*"; }
}

printf '0 0\n1 2\n# comment\n\n2 2.2\n3,-1\n4 0.5 0\n' >"$tmp/pts.txt"

# SVG polyline, uniform: 4 segments x 8 steps + 1 points
expect_rc 0 "$GEO" curve --type catmull-rom --points "$tmp/pts.txt" --segments 8 -o "$tmp/c.svg" --json -q
grep -q '"points": *33' "$tmp/out" || fail "expected 33 points: $(cat "$tmp/out")"
grep -q '<polyline' "$tmp/c.svg" || fail "no polyline in SVG"
[ "$(grep -o '<circle' "$tmp/c.svg" | wc -l)" -eq 5 ] || fail "expected 5 control point dots"

# adaptive B-spline: a tighter tolerance needs more points
expect_rc 0 "$GEO" curve --type bspline --points "$tmp/pts.txt" --tolerance 0.01 -o "$tmp/b1.svg" --json -q
n1=$(sed -n 's/.*"points": *\([0-9]*\).*/\1/p' "$tmp/out")
expect_rc 0 "$GEO" curve --type bspline --points "$tmp/pts.txt" --tolerance 0.0001 -o "$tmp/b2.svg" --json -q
n2=$(sed -n 's/.*"points": *\([0-9]*\).*/\1/p' "$tmp/out")
[ "$n2" -gt "$n1" ] || fail "tolerance 1e-4 gave $n2 points, 1e-2 gave $n1"

# OBJ polyline when the OBJ writer is available
"$GEO" curve --type natural --points "$tmp/pts.txt" --segments 4 -o "$tmp/c.obj" -q 2>"$tmp/err"
rc=$?
if [ $rc -eq 0 ]; then
    [ "$(grep -c '^v ' "$tmp/c.obj")" -eq 17 ] || fail "OBJ: expected 17 vertices"
    grep -q '^l ' "$tmp/c.obj" || fail "OBJ: no l element"
elif [ $rc -ne 4 ]; then
    cat "$tmp/err" >&2; fail "OBJ output exit $rc"
fi

# bad input: a non-number names the line, wrong counts are data errors, no output left behind
printf '0 0\n1 nan\n' >"$tmp/bad.txt"
expect_rc 1 "$GEO" curve --type catmull-rom --points "$tmp/bad.txt" --segments 4 -o "$tmp/bad.svg"
grep -q 'bad.txt:2:' "$tmp/err" || fail "error does not name line 2: $(cat "$tmp/err")"
[ ! -e "$tmp/bad.svg" ] || fail "partial output written"
expect_rc 1 "$GEO" curve --type bezier --points "$tmp/pts.txt" --segments 4 -o "$tmp/x.svg"
expect_rc 0 "$GEO" curve --type bezier --degree 4 --points "$tmp/pts.txt" --segments 4 -o "$tmp/x.svg" -q
expect_rc 2 "$GEO" curve --type spiral --points "$tmp/pts.txt" -o "$tmp/x.svg"
expect_rc 2 "$GEO" curve --type bspline --points "$tmp/pts.txt" --segments 0 -o "$tmp/x.svg"
expect_rc 2 "$GEO" curve --type bspline --points "$tmp/pts.txt" --segments 4 --tolerance 0.1 -o "$tmp/x.svg"
expect_rc 3 "$GEO" curve --type bspline --points "$tmp/missing.txt" --segments 4 -o "$tmp/x.svg"
expect_rc 0 "$GEO" curve --help

# ---- tessellate: two patches sharing an edge, written as .bpt here
{
    echo 2
    for p in 0 1; do
        echo "3 3"
        for i in 0 1 2 3; do for j in 0 1 2 3; do
            echo "$((p * 3 + i)) $j $(( (p * 3 + i + j) % 2 ))"
        done; done
    done
} >"$tmp/two.bpt"
expect_rc 0 "$GEO" tessellate "$tmp/two.bpt" --level 4 -o "$tmp/two.obj" --json -q
grep -q '"vertices": *45' "$tmp/out" || fail "two patches at level 4 should weld into 9x5 = 45 vertices: $(cat "$tmp/out")"
expect_rc 0 "$GEO" info "$tmp/two.obj" --json
grep -q '"nonmanifold_edges": *0' "$tmp/out" || fail "non-manifold edges: $(cat "$tmp/out")"
grep -q '"boundary_edges": *24' "$tmp/out" || fail "expected 24 boundary edges: $(cat "$tmp/out")"
expect_rc 0 "$GEO" tessellate "$tmp/two.bpt" --tolerance 0.01 -o "$tmp/two_adaptive.obj" --json -q
# bad input: level 0, absurd level (refused from the estimate), wrong counts, NaN
expect_rc 2 "$GEO" tessellate "$tmp/two.bpt" --level 0 -o "$tmp/x.obj"
expect_rc 1 "$GEO" tessellate "$tmp/two.bpt" --level 1000000 -o "$tmp/x.obj"
grep -q 'limit' "$tmp/err" || fail "huge level: $(cat "$tmp/err")"
head -n 30 "$tmp/two.bpt" >"$tmp/short.bpt"
expect_rc 1 "$GEO" tessellate "$tmp/short.bpt" --level 4 -o "$tmp/x.obj"
grep -q 'short.bpt:30: unexpected end of file' "$tmp/err" || grep -q 'short.bpt:31' "$tmp/err" || fail "short file: $(cat "$tmp/err")"
sed '5s/.*/0 1 nan/' "$tmp/two.bpt" >"$tmp/nan.bpt"
expect_rc 1 "$GEO" tessellate "$tmp/nan.bpt" --level 4 -o "$tmp/x.obj"
grep -q 'nan.bpt:5:' "$tmp/err" || fail "NaN line: $(cat "$tmp/err")"
[ ! -e "$tmp/x.obj" ] || fail "partial output after an error"

if [ -n "${GEO_SHARED_DATA:-}" ] && [ -r "$GEO_SHARED_DATA/patches/teapot" ]; then
    expect_rc 0 "$GEO" tessellate "$GEO_SHARED_DATA/patches/teapot" --level 10 --flip -o "$tmp/teapot.obj" -q
    expect_rc 0 "$GEO" info "$tmp/teapot.obj" --json
    grep -q '"nonmanifold_edges": *0' "$tmp/out" || fail "teapot non-manifold: $(cat "$tmp/out")"
    grep -q '"boundary_edges": *160' "$tmp/out" || fail "teapot boundary (16 curves x 10): $(cat "$tmp/out")"
    expect_rc 0 "$GEO" tessellate "$GEO_SHARED_DATA/models/newell_teaset/teapot.bpt" --level 10 -o "$tmp/teapot2.obj" -q
fi

# ---- pn: a tessellated patch pair smoothed; level 0 refused
expect_rc 0 "$GEO" pn "$tmp/two.obj" --level 3 -o "$tmp/two_pn.obj" --json -q
grep -q '"triangles_in": *64' "$tmp/out" || fail "pn input triangles: $(cat "$tmp/out")"
expect_rc 0 "$GEO" info "$tmp/two_pn.obj" --json
grep -q '"nonmanifold_edges": *0' "$tmp/out" || fail "pn non-manifold: $(cat "$tmp/out")"
grep -q '"boundary_edges": *72' "$tmp/out" || fail "pn boundary 24 x 3: $(cat "$tmp/out")"
expect_rc 2 "$GEO" pn "$tmp/two.obj" --level 0 -o "$tmp/x.obj"
expect_rc 1 "$GEO" pn "$tmp/two.obj" --level 100000 -o "$tmp/x.obj"

# ---- subdivide: the tessellated patch pair, both schemes, both backends when present
expect_rc 0 "$GEO" subdivide "$tmp/two.obj" --scheme loop --level 2 -o "$tmp/sub_loop.obj" --json -q
grep -q '"faces": *1024' "$tmp/out" || fail "loop 64 triangles x 16: $(cat "$tmp/out")"
expect_rc 0 "$GEO" subdivide "$tmp/two.obj" --scheme catmark --level 1 --limit --backend builtin -o "$tmp/sub_cc.obj" --json -q
grep -q '"faces": *192' "$tmp/out" || fail "catmark 64 triangles x 3: $(cat "$tmp/out")"
"$GEO" subdivide "$tmp/two.obj" --backend opensubdiv -o "$tmp/sub_osd.obj" -q 2>"$tmp/err"
rc=$?
[ $rc -eq 0 ] || [ $rc -eq 4 ] || { cat "$tmp/err" >&2; fail "opensubdiv backend exit $rc"; }
expect_rc 1 "$GEO" subdivide "$tmp/two.obj" --level 30 -o "$tmp/x.obj"
grep -q 'limit' "$tmp/err" || fail "huge level: $(cat "$tmp/err")"
expect_rc 2 "$GEO" subdivide "$tmp/two.obj" --level 0 -o "$tmp/x.obj"
expect_rc 2 "$GEO" subdivide "$tmp/two.obj" --scheme sqrt3 -o "$tmp/x.obj"
[ ! -e "$tmp/x.obj" ] || fail "partial output after an error"
exit 0
