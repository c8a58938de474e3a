#!/bin/bash
# Degenerate but valid input through every algorithm: unused vertices (at the
# start, middle and end), collinear and coincident points, zero-area faces
# among good ones, single triangles, polygons without area. Each run must
# end with a result (exit 0, and a file geo info reads) or a clear error
# (exit 1 with a message; 4 where a backend is not built in or a method does
# not take the input), never a signal or a usage error.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp=$(mktemp -d "${GEO_TEST_TMP:-/tmp}/degenerate.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
runs=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# run NAME OUT CMD...: CMD must exit 0 or 1; 1 must say why on stderr; 0
# with OUT (not "-") must have written a file geo info reads.
run() {
    local name=$1 out=$2; shift 2
    runs=$((runs + 1))
    [ "$out" != - ] && rm -f "$out"
    "$@" > "$tmp/stdout" 2> "$tmp/stderr"
    local rc=$?
    if grep -q 'ERROR: AddressSanitizer\|ERROR: LeakSanitizer\|runtime error:' "$tmp/stderr"; then
        fail "$name: sanitizer report ($(grep -m1 'ERROR\|runtime error' "$tmp/stderr"))"
    elif [ $rc -ge 128 ]; then
        fail "$name: killed by signal $((rc - 128)) ($(head -c 200 "$tmp/stderr" | tr '\n' ' '))"
    elif [ $rc = 1 ] || [ $rc = 4 ]; then
        # 1: the input cannot be used, 4: not built in or not supported
        [ -s "$tmp/stderr" ] || fail "$name: exit $rc without a message"
    elif [ $rc != 0 ]; then
        fail "$name: exit $rc ($(head -c 200 "$tmp/stderr" | tr '\n' ' '))"
    elif [ "$out" != - ]; then
        if [ ! -f "$out" ]; then
            fail "$name: exit 0 but no $out"
        elif ! grep -q '^v ' "$out"; then
            : # an empty result (nothing of the input had area), which geo info does not read
        elif ! "$GEO" info "$out" > /dev/null 2> "$tmp/info_err"; then
            fail "$name: geo info cannot read the output ($(head -c 200 "$tmp/info_err"))"
        fi
    fi
}

obj() { # name, then lines of the OBJ on stdin
    cat > "$tmp/$1.obj"
}
tet='v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1'
tet_faces='f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4'

# The examples from the reports
printf 'v 5 5 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 2 3 4\n' | obj unused_start
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 4 0 0\nv 5 0 0\nf 1 2 3\nf 2 3 4\nf 3 4 5\nf 4 5 6\nf 1 3 5\nf 2 4 6\n' |
    obj collinear6
printf 'v 0 0 0\nv 0 0 0\nv 1 1 1\nv 1 1 1\nv 2 2 2\nv 2 2 2\nf 1 2 3\nf 2 3 4\nf 3 4 5\nf 4 5 6\n' | obj dup_line
{ echo "$tet"; printf 'v 9 9 9\nv 8 8 8\nv 7 7 7\n'; echo "$tet_faces"; } | obj tet_unused_end
{ echo "$tet"; echo "$tet_faces"; } | obj tet

# Variants
printf 'v 0 0 0\nv 1 0 0\nv 7 7 7\nv 0 1 0\nf 1 2 4\n' | obj unused_middle
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 7 7 7\nv 8 8 8\nf 1 2 3\n' | obj unused_end
{ printf 'v 9 9 9\nv 8 8 8\n'; echo "$tet"; echo "$tet_faces" | awk '{ print "f", $2 + 2, $3 + 2, $4 + 2 }'; } |
    obj tet_unused_start
{ printf 'v 0 0 0\nv 1 0 0\nv 5 5 5\nv 0 1 0\nv 0 0 1\n'; printf 'f 1 4 2\nf 1 2 5\nf 1 5 4\nf 2 4 5\n'; } |
    obj tet_unused_middle
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' | obj single
printf 'v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n' | obj single_collinear
printf 'v 1 1 1\nv 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n' | obj coincident_closed
printf 'v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n' | obj coincident_single
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3 4\n' | obj collinear_quad
# a closed tetrahedron flattened into a plane: zero volume
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.25 0.25 0\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' | obj flat_tet
# a grid of good triangles with zero-area ones among them: a sliver on
# collinear corners and a face on two coincident vertices
awk 'BEGIN {
    for (j = 0; j < 4; j++) for (i = 0; i < 4; i++) printf "v %d %d 0\n", i, j
    for (j = 0; j < 3; j++) for (i = 0; i < 3; i++) {
        a = j * 4 + i + 1; printf "f %d %d %d\nf %d %d %d\n", a, a + 1, a + 5, a, a + 5, a + 4
    }
    print "v 1.5 0 0"; print "v 3 3 0"
    print "f 1 17 2"; print "f 16 18 12"
}' | obj mixed
# a closed tetrahedron with one coincident pair of corners
printf 'v 0 0 0\nv 1 0 0\nv 1 0 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' | obj tet_coincident

meshes="unused_start collinear6 dup_line tet_unused_end unused_middle unused_end tet_unused_start tet_unused_middle
single single_collinear coincident_closed coincident_single collinear_quad flat_tet mixed tet_coincident"

o=$tmp/out.obj
for m in $meshes; do
    in=$tmp/$m.obj
    for opt in "" "--error 0.01" "--mode halfedge" "--triangles 1" "--ratio 0.1 --lock-border" \
        "--backend cgal" "--backend openmesh"; do
        # shellcheck disable=SC2086
        run "simplify $m $opt" "$o" "$GEO" simplify "$in" -o "$o" -q $opt
    done
    for map in planar cylindrical spherical box lscm; do
        run "uv $m --map $map" "$o" "$GEO" uv "$in" --map $map -o "$o" -q
    done
    for backend in bsp cgal; do
        for op in union intersection difference; do
            run "csg $op $m tet --backend $backend" "$o" "$GEO" csg $op "$in" "$tmp/tet.obj" -o "$o" -q --backend $backend
            run "csg $op tet $m --backend $backend" "$o" "$GEO" csg $op "$tmp/tet.obj" "$in" -o "$o" -q --backend $backend
        done
        run "csg union $m $m --backend $backend" "$o" "$GEO" csg union "$in" "$in" -o "$o" -q --backend $backend
    done
    for method in ear cdt fan vector; do
        run "triangulate $m --method $method" "$o" "$GEO" triangulate "$in" -o "$o" -q --method $method
    done
    for weight in area angle uniform; do
        run "normals $m --weight $weight" "$o" "$GEO" normals "$in" -o "$o" -q --weight $weight
    done
    run "normals $m --crease 30" "$o" "$GEO" normals "$in" -o "$o" -q --crease 30
    run "pn $m" "$o" "$GEO" pn "$in" --level 2 -o "$o" -q
    for scheme in catmark loop; do
        for backend in builtin opensubdiv; do
            run "subdivide $m $scheme $backend" "$o" "$GEO" subdivide "$in" --scheme $scheme --backend $backend -o "$o" -q
            run "subdivide $m $scheme $backend --limit" "$o" "$GEO" subdivide "$in" --scheme $scheme --backend $backend \
                --limit -o "$o" -q
        done
    done
    run "bsp $m" - "$GEO" bsp "$in" -q
    run "bsp $m --eye" "$o" "$GEO" bsp "$in" --eye 5,4,3 -o "$o" -q
    run "compare $m tet" - "$GEO" compare "$in" "$tmp/tet.obj" --samples 500 -q
    run "compare tet $m" - "$GEO" compare "$tmp/tet.obj" "$in" --samples 500 -q
    run "compare $m $m" - "$GEO" compare "$in" "$in" --samples 500 -q
done

# Polygons without area, as the reports had them, and more
polygons=(
    '[[[0,0],[1,1],[2,2]]]'
    '[[[0,0],[0,0],[0,0],[0,0]]]'
    '[[[0,0],[1,1]]]'
    '[[]]'
    '[[[3,3]]]'
    '[[[0,0],[1,0],[2,0],[3,0],[2,0],[1,0]]]'
    '[[[0,0],[4,0],[4,4],[0,4]],[[1,1],[2,2],[3,3]]]'
    '[[[0,0],[4,0],[4,4],[0,4]],[[1,1],[1,1],[1,1]]]'
    '[[[0,0],[4,0],[4,4],[0,4]],[]]'
    '[[[0,0],[1,1],[2,2]],[[0,0],[4,0],[4,4]]]'
    '[[[1e-30,0],[2e-30,0],[0,1e-30]]]'
)
for i in "${!polygons[@]}"; do
    p=$tmp/polygon$i.json
    echo "${polygons[$i]}" > "$p"
    for method in ear cdt fan vector; do
        run "triangulate ${polygons[$i]} --method $method" "$o" "$GEO" triangulate "$p" -o "$o" -q --method $method
    done
done

# LSCM's UVs land on the vertices of the original mesh: the same triangle
# with unused vertices around it maps each corner where it maps alone.
corner_uvs() { # OBJ -> "x y z u v" per face corner, in face order
    awk '$1 == "v" { v[++nv] = $2 " " $3 " " $4 } $1 == "vt" { t[++nt] = $2 " " $3 }
         $1 == "f" { for (i = 2; i <= NF; i++) { split($i, c, "/"); print v[c[1]], t[c[2]] } }' "$1"
}
if "$GEO" uv "$tmp/single.obj" --map lscm -o "$tmp/lscm_ref.obj" -q 2> /dev/null; then
    corner_uvs "$tmp/lscm_ref.obj" > "$tmp/lscm_ref.txt"
    for m in unused_start unused_middle unused_end; do
        # the same triangle, its corners in the same order
        case $m in
        unused_start) tri='f 2 3 4' ;;
        unused_middle) tri='f 1 2 4' ;;
        unused_end) tri='f 1 2 3' ;;
        esac
        "$GEO" uv "$tmp/$m.obj" --map lscm -o "$tmp/lscm_$m.obj" -q
        rc=$?
        if [ $rc != 0 ]; then
            fail "uv $m --map lscm: exit $rc, expected a map"
            continue
        fi
        corner_uvs "$tmp/lscm_$m.obj" > "$tmp/lscm_$m.txt"
        if cmp -s "$tmp/lscm_ref.txt" "$tmp/lscm_$m.txt"; then
            echo "ok: uv $m --map lscm: corners keep their UVs ($tri)"
        else
            fail "uv $m --map lscm: corner UVs differ from the triangle alone"
        fi
    done
fi

echo "$runs runs, $failures failures"
[ $failures = 0 ]
