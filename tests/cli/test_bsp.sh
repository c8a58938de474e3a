#!/bin/bash
# geo bsp and geo csg: statistics, drawing order output, booleans, errors.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp=$(mktemp -d "${GEO_TEST_TMP:-/tmp}/bsp.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
check() {
    local what=$1; shift
    if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
json_value() {
    sed -n "s/.*\"$2\": *\([^,}]*\).*/\1/p" "$1" | head -1 | tr -d '"'
}
near() {
    awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; exit !(d <= t * s + 1e-300) }'
}
cube() { # name x0 y0 z0 size: a closed, outward-facing cube of quads
    awk -v x="$2" -v y="$3" -v z="$4" -v s="$5" 'BEGIN {
        for (i = 0; i < 8; i++) printf "v %g %g %g\n", x + (i % 2) * s, y + int(i / 2) % 2 * s, z + int(i / 4) * s
        print "f 1 3 4 2"; print "f 5 6 8 7"; print "f 1 2 6 5"; print "f 3 7 8 4"; print "f 1 5 7 3"; print "f 2 4 8 6"
    }' > "$tmp/$1.obj"
}
cube a 0 0 0 2
cube b 1 1 1 2

"$GEO" bsp "$tmp/a.obj" --json -q > "$tmp/stats.txt"
check "bsp: exit 0" [ $? = 0 ]
for key in nodes fragments splits growth max_depth mean_leaf_depth seconds; do
    check "bsp: $key reported" [ -n "$(json_value "$tmp/stats.txt" $key)" ]
done
check "bsp: a cube needs no split" [ "$(json_value "$tmp/stats.txt" splits)" = 0 ]
check "bsp: 6 fragments" [ "$(json_value "$tmp/stats.txt" fragments)" = 6 ]

cat "$tmp/a.obj" > "$tmp/two.obj"
awk '/^v / { print } /^f / { printf "f"; for (i = 2; i <= NF; i++) printf " %d", $i + 8; print "" }' "$tmp/b.obj" >> "$tmp/two.obj"
for s in first random balanced; do
    "$GEO" bsp "$tmp/two.obj" --strategy $s --seed 3 --json -q > "$tmp/two-$s.txt"
    check "bsp $s: exit 0" [ $? = 0 ]
    check "bsp $s: strategy named" [ "$(json_value "$tmp/two-$s.txt" strategy)" = $s ]
done
"$GEO" bsp "$tmp/two.obj" --eye 5,4,3 -o "$tmp/order.obj" -q
check "bsp --eye -o: exit 0" [ $? = 0 ]
frags=$(json_value "$tmp/two-balanced.txt" fragments)
check "bsp --eye -o: every fragment written" [ "$(grep -c '^f ' "$tmp/order.obj")" = "$frags" ]
"$GEO" bsp "$tmp/two.obj" --seed 3 --json -q | sed 's/"seconds":[^,}]*//' > "$tmp/again.txt"
sed 's/"seconds":[^,}]*//' "$tmp/two-balanced.txt" > "$tmp/first.txt"
check "bsp: same seed, same tree" cmp -s "$tmp/first.txt" "$tmp/again.txt"

# csg: two overlapping cubes of volume 8, overlap 1
for op in union intersection difference; do
    "$GEO" csg $op "$tmp/a.obj" "$tmp/b.obj" -o "$tmp/$op.obj" --json -q > "$tmp/$op.txt"
    check "csg $op: exit 0" [ $? = 0 ]
done
check "csg union: volume 15" near "$(json_value "$tmp/union.txt" volume)" 15 1e-5
check "csg intersection: volume 1" near "$(json_value "$tmp/intersection.txt" volume)" 1 1e-5
check "csg difference: volume 7" near "$(json_value "$tmp/difference.txt" volume)" 7 1e-5
"$GEO" csg union "$tmp/a.obj" "$tmp/b.obj" -o "$tmp/cgal.obj" --backend cgal --json -q > "$tmp/cgal.txt"
rc=$?
if [ $rc = 4 ]; then
    echo "skip: cgal backend not in this build"
else
    check "csg cgal: exit 0" [ $rc = 0 ]
    check "csg cgal union: volume 15" near "$(json_value "$tmp/cgal.txt" volume)" 15 1e-5
fi

# csg output is a closed, consistently oriented solid: no boundary, no
# non-manifold edge, no inconsistent edge (geo info's counts)
closed() { # FILE: geo info agrees the mesh is a closed 2-manifold
    "$GEO" info "$1" --json -q > "$1.info" || return 1
    [ "$(json_value "$1.info" boundary_edges)" = 0 ] && [ "$(json_value "$1.info" nonmanifold_edges)" = 0 ] &&
        [ "$(json_value "$1.info" inconsistent_edges)" = 0 ]
}
# bsp_vs_cgal NAME OP A B [ANALYTIC [TOL]]: the bsp result is closed; its
# volume is within TOL (1e-6) of the cgal backend's (when built) and of
# ANALYTIC (when given, "-" for none)
have_cgal=1
bsp_vs_cgal() {
    local name=$1 op=$2 a=$3 b=$4 analytic=${5:--} tol=${6:-1e-6}
    "$GEO" csg $op "$a" "$b" -o "$tmp/$name.off" --json -q > "$tmp/$name.txt"
    check "csg $name: exit 0" [ $? = 0 ]
    check "csg $name: closed and oriented" closed "$tmp/$name.off"
    local v
    v=$(json_value "$tmp/$name.txt" volume)
    if [ "$analytic" != - ]; then
        check "csg $name: volume $v is $analytic" near "$v" "$analytic" "$tol"
    fi
    "$GEO" csg $op "$a" "$b" -o "$tmp/$name-cgal.off" --backend cgal --json -q > "$tmp/$name-cgal.txt" 2> /dev/null
    local rc=$?
    if [ $rc = 4 ]; then
        have_cgal=0
        return
    fi
    check "csg $name cgal: exit 0" [ $rc = 0 ]
    local c
    c=$(json_value "$tmp/$name-cgal.txt" volume)
    check "csg $name: volume $v matches cgal's $c" near "$v" "$c" "$tol"
}
for op in union intersection difference; do
    check "csg $op of cubes: closed and oriented" closed "$tmp/$op.obj"
done
"$GEO" shape box -o "$tmp/box.off" -q
"$GEO" shape sphere --radius 0.7 -o "$tmp/s07.off" -q
"$GEO" shape icosphere -o "$tmp/ico.off" -q
"$GEO" info "$tmp/ico.off" --json -q > "$tmp/ico.info"
ico_volume=$(json_value "$tmp/ico.info" volume)
# the sphere pokes through all six faces: T-junctions on every cut
bsp_vs_cgal box-sphere difference "$tmp/box.off" "$tmp/s07.off"
bsp_vs_cgal box-sphere-union union "$tmp/box.off" "$tmp/s07.off"
# scale: a cavity of 1e-5 and of 1e-6 (scale ratio 1e6) inside a unit sphere
for size in 1e-5 1e-6; do
    "$GEO" shape box --size $size,$size,$size -o "$tmp/box$size.off" -q
    cavity=$(awk -v v="$ico_volume" -v s=$size 'BEGIN { printf "%.17g", v - s * s * s }')
    bsp_vs_cgal ico-box$size difference "$tmp/ico.off" "$tmp/box$size.off" "$cavity"
done
# a box of 1e-4 straddling a cube's corner: overlap (5e-5)^3 of volume 8
cube c 1.99995 1.99995 1.99995 1e-4
bsp_vs_cgal cube-corner difference "$tmp/a.obj" "$tmp/c.obj" 7.999999999999875
# ... and a box of 1e-3 straddling the sphere's surface, at a face's centre
awk 'NR == 2 { nv = $1 } NR > 2 && NR <= nv + 2 { x[NR - 3] = $1; y[NR - 3] = $2; z[NR - 3] = $3 }
     NR == nv + 3 { printf "%.9g %.9g %.9g\n", (x[$2] + x[$3] + x[$4]) / 3, (y[$2] + y[$3] + y[$4]) / 3,
                    (z[$2] + z[$3] + z[$4]) / 3; exit }' "$tmp/ico.off" > "$tmp/centre.txt"
read -r cx cy cz < "$tmp/centre.txt"
cube d "$(awk -v c="$cx" 'BEGIN { print c - 5e-4 }')" "$(awk -v c="$cy" 'BEGIN { print c - 5e-4 }')" \
    "$(awk -v c="$cz" 'BEGIN { print c - 5e-4 }')" 1e-3
bsp_vs_cgal ico-surface-union union "$tmp/ico.off" "$tmp/d.obj"
bsp_vs_cgal ico-surface-difference difference "$tmp/ico.off" "$tmp/d.obj"
# the intersection is the small box's size itself, and float coordinates
# near 1 resolve it only to ~6e-5 of its side (both backends write floats)
bsp_vs_cgal ico-surface-intersection intersection "$tmp/ico.off" "$tmp/d.obj" - 1e-4
[ $have_cgal = 0 ] && echo "skip: cgal backend not in this build (volumes checked against analytic ones only)"
# 1e-30 against 1: past double precision, refused with a pointer to cgal
printf 'v 0 0 0\nv 1e-30 0 0\nv 0 1e-30 0\nv 0 0 1e-30\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' > "$tmp/tiny.obj"
"$GEO" csg difference "$tmp/tiny.obj" "$tmp/ico.off" -o "$tmp/tiny-out.off" 2> "$tmp/tiny.err"
check "csg 1e-30 against 1: exit 1" [ $? = 1 ]
check "csg 1e-30 against 1: suggests the cgal backend" grep -q -- "--backend cgal" "$tmp/tiny.err"
check "csg 1e-30 against 1: no output" [ ! -e "$tmp/tiny-out.off" ]

# errors
head -n 13 "$tmp/a.obj" > "$tmp/open.obj" # drop a face
"$GEO" csg union "$tmp/open.obj" "$tmp/b.obj" -o "$tmp/bad.obj" 2> "$tmp/open.err"
check "csg open mesh: exit 1" [ $? = 1 ]
check "csg open mesh: says so" grep -q "not closed" "$tmp/open.err"
check "csg open mesh: no output" [ ! -e "$tmp/bad.obj" ]
"$GEO" csg xor "$tmp/a.obj" "$tmp/b.obj" -o "$tmp/x.obj" 2> /dev/null
check "csg unknown operation: exit 2" [ $? = 2 ]
"$GEO" bsp "$tmp/a.obj" --strategy best 2> /dev/null
check "bsp unknown strategy: exit 2" [ $? = 2 ]
"$GEO" bsp "$tmp/a.obj" -o "$tmp/x.obj" 2> /dev/null
check "bsp -o without --eye: exit 2" [ $? = 2 ]
"$GEO" bsp "$tmp/missing.obj" 2> /dev/null
check "bsp missing input: exit 3" [ $? = 3 ]
printf 'v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n' > "$tmp/nan.obj"
"$GEO" bsp "$tmp/nan.obj" 2> /dev/null
check "bsp NaN coordinate: exit 1" [ $? = 1 ]

if [ $failures -ne 0 ]; then
    echo "$failures checks failed"
    exit 1
fi
echo "all checks passed"
