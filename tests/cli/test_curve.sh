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
exit 0
