#!/bin/bash
# geo triangulate: JSON polygons with holes and mesh n-gons, stats, errors.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp=$(mktemp -d "${GEO_TEST_TMP:-/tmp}/triangulate.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
check() { # description, command...
    local what=$1; shift
    if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
json_value() { # file key -> value
    sed -n "s/.*\"$2\": *\([^,}]*\).*/\1/p" "$1" | head -1 | tr -d '"'
}
near() { # a b relative-tolerance
    awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; exit !(d <= t * s + 1e-300) }'
}

# a 10x10 square with a 2x2 hole, closed outline, open hole
printf '[[[0,0],[10,0],[10,10],[0,10],[0,0]],\n [[2,2],[2,4],[4,4],[4,2]]]\n' > "$tmp/square.json"
for method in ear cdt; do
    "$GEO" triangulate "$tmp/square.json" -o "$tmp/square-$method.obj" --method $method --json -q \
        > "$tmp/square-$method.txt"
    rc=$?
    if [ $method = cdt ] && [ $rc = 4 ]; then echo "skip: cdt unsupported in this build"; continue; fi
    check "$method: exit 0" [ $rc = 0 ]
    check "$method: 8 triangles" [ "$(json_value "$tmp/square-$method.txt" triangles)" = 8 ]
    check "$method: area_before 96" near "$(json_value "$tmp/square-$method.txt" area_before)" 96 1e-12
    check "$method: area_after 96" near "$(json_value "$tmp/square-$method.txt" area_after)" 96 1e-12
    check "$method: method named" [ "$(json_value "$tmp/square-$method.txt" method)" = $method ]
    check "$method: seconds reported" [ -n "$(json_value "$tmp/square-$method.txt" seconds)" ]
    check "$method: OBJ has 8 triangles" [ "$(grep -c '^f ' "$tmp/square-$method.obj")" = 8 ]
done

# a real fixture, when the shared data is there
fixture="${GEO_SHARED_DATA:-}/polygons/fixtures/water.json"
if [ -r "$fixture" ]; then
    "$GEO" triangulate "$fixture" -o "$tmp/water.obj" --json -q > "$tmp/water.txt"
    check "water: exit 0" [ $? = 0 ]
    # its outline and hole 8 cross themselves (checked exactly), so the
    # result is not earcut's 2482 triangles, whose reach across them, but
    # CDT's trimmed to the domain (ear clipping's own where CGAL is off)
    check "water: ring warnings" awk -v n="$(json_value "$tmp/water.txt" warnings)" 'BEGIN { exit !(n >= 2) }'
    dev=$(json_value "$tmp/water.txt" deviation)
    check "water: deviation $dev <= 0.0009" awk -v d="$dev" 'BEGIN { exit !(d <= 0.0009) }'
    "$GEO" triangulate "$fixture" -o "$tmp/water.obj" --strict -q 2> "$tmp/water.err"
    check "water --strict: exit 1" [ $? = 1 ]
    check "water --strict: names the ring" grep -q 'water.json: ring 0 (the outline) crosses itself at edge 1' "$tmp/water.err"
fi

# ring problems on a unit square: warnings naming the ring, the area of the
# domain (outline minus holes) and never more; --strict makes them errors
cdt_ok=1
"$GEO" triangulate "$tmp/square.json" -o "$tmp/x.obj" --method cdt -q 2> /dev/null || cdt_ok=0
ring_case() { # name json warning area exact(1: in every build, 0: only with CDT)
    local name=$1 json=$2 warning=$3 area=$4 exact=$5
    printf '%s\n' "$json" > "$tmp/$name.json"
    for method in ear cdt; do
        [ $method = cdt ] && [ $cdt_ok = 0 ] && continue
        "$GEO" triangulate "$tmp/$name.json" -o "$tmp/$name.obj" --method $method --json > "$tmp/$name.txt" 2> "$tmp/$name.err"
        check "$name $method: exit 0" [ $? = 0 ]
        check "$name $method: warns '$warning'" grep -qF "warning: $tmp/$name.json: $warning" "$tmp/$name.err"
        after=$(json_value "$tmp/$name.txt" area_after)
        if [ "$exact" = 1 ] || [ $cdt_ok = 1 ]; then
            check "$name $method: area $after = $area" near "$after" "$area" 1e-12
        else
            # ear clipping's triangles across a crossing ring stay by their centroid: within the outline
            check "$name $method: area $after <= the outline's 1" awk -v a="$after" 'BEGIN { exit !(a <= 1 + 1e-12) }'
        fi
        "$GEO" triangulate "$tmp/$name.json" -o "$tmp/$name-strict.obj" --method $method --strict 2> "$tmp/$name.err"
        check "$name $method --strict: exit 1" [ $? = 1 ]
        check "$name $method --strict: names the ring" grep -qF "$tmp/$name.json: $warning" "$tmp/$name.err"
        check "$name $method --strict: no output" [ ! -e "$tmp/$name-strict.obj" ]
    done
}
ring_case hole-outside '[[[0,0],[1,0],[1,1],[0,1]],[[2,0.25],[2.5,0.25],[2.5,0.75],[2,0.75]]]' \
    'ring 1 (hole 0) lies outside the outline' 1 1
ring_case hole-crossing '[[[0,0],[1,0],[1,1],[0,1]],[[0.5,0.25],[1.5,0.25],[1.5,0.75],[0.5,0.75]]]' \
    'ring 1 (hole 0) crosses ring 0 (the outline)' 0.75 0
ring_case holes-crossing '[[[0,0],[1,0],[1,1],[0,1]],[[0.2,0.2],[0.6,0.2],[0.6,0.6],[0.2,0.6]],[[0.4,0.4],[0.8,0.4],[0.8,0.8],[0.4,0.8]]]' \
    'ring 2 (hole 1) crosses ring 1 (hole 0)' 0.72 0
ring_case bowtie '[[[0,0],[1,1],[1,0],[0,1]]]' 'ring 0 (the outline) crosses itself at edge 0' 0.5 0
ring_case nested '[[[0,0],[1,0],[1,1],[0,1]],[[0.1,0.1],[0.9,0.1],[0.9,0.9],[0.1,0.9]],[[0.3,0.3],[0.7,0.3],[0.7,0.7],[0.3,0.7]]]' \
    'ring 2 (hole 1) lies inside ring 1 (hole 0)' 0.36 1
"$GEO" triangulate "$tmp/bowtie.json" -o "$tmp/bowtie-vector.obj" --method vector --json > "$tmp/bowtie-vector.txt" 2> /dev/null
check "bowtie vector: exit 0" [ $? = 0 ]
check "bowtie vector: fallback named" [ -n "$(json_value "$tmp/bowtie-vector.txt" fallback_method)" ]
"$GEO" triangulate "$tmp/square.json" -o "$tmp/x.obj" --strict 2> "$tmp/valid.err"
check "valid polygon --strict: exit 0" [ $? = 0 ]
check "valid polygon: no warning" sh -c "! grep -q warning \"$tmp/valid.err\""
check "--help names --strict" sh -c "\"$GEO\" triangulate --help | grep -q -- --strict"

# mesh n-gons: an L-shaped hexagon and a quad (OBJ)
cat > "$tmp/ngons.obj" <<'OBJ'
v 0 0 0
v 2 0 0
v 2 1 0
v 1 1 0
v 1 2 0
v 0 2 0
v 3 0 1
v 4 0 1
v 4 1 1
v 3 1 1
f 1 2 3 4 5 6
f 7 8 9 10
OBJ
for method in ear vector fan; do
    "$GEO" triangulate "$tmp/ngons.obj" -o "$tmp/ngons-$method.obj" --method $method --json -q > "$tmp/ngons-$method.txt"
    check "mesh $method: exit 0" [ $? = 0 ]
    check "mesh $method: only triangles" [ "$(awk '/^f / && NF != 4' "$tmp/ngons-$method.obj" | wc -l)" = 0 ]
    before=$(json_value "$tmp/ngons-$method.txt" area_before)
    after=$(json_value "$tmp/ngons-$method.txt" area_after)
    if [ $method != fan ]; then
        check "mesh $method: area preserved ($before -> $after)" near "$after" "$before" 1e-6
    fi
done
check "mesh ear: 4 + 2 triangles" [ "$(grep -c '^f ' "$tmp/ngons-ear.obj")" = 6 ]

# a U-shaped octagon whose fan from its first corner folds over (fan area 9,
# true area 7), and a quad bent by 0.4 at one corner: warned about, measured
# on its best plane
cat > "$tmp/bent.obj" <<'OBJ'
v 1 1 0
v 1 3 0
v 0 3 0
v 0 0 0
v 3 0 0
v 3 3 0
v 2 3 0
v 2 1 0
v 10 0 0
v 11 0 0
v 11 1 0.4
v 10 1 0
f 1 2 3 4 5 6 7 8
f 9 10 11 12
OBJ
# vector area of the quad: |(p2 - p0) x (p3 - p1)| / 2 = |(1,1,0.4) x (-1,1,0)| / 2
quad=$(awk 'BEGIN { printf "%.12g", sqrt(0.4 * 0.4 + 0.4 * 0.4 + 4) / 2 }')
want=$(awk -v q="$quad" 'BEGIN { printf "%.12g", 7 + q }')
for method in ear cdt vector; do
    "$GEO" triangulate "$tmp/bent.obj" -o "$tmp/bent-$method.obj" --method $method --json \
        > "$tmp/bent-$method.txt" 2> "$tmp/bent-$method.err"
    rc=$?
    if [ $method = cdt ] && [ $rc = 4 ]; then echo "skip: cdt unsupported in this build"; continue; fi
    check "bent $method: exit 0" [ $rc = 0 ]
    check "bent $method: one non-planar face" [ "$(json_value "$tmp/bent-$method.txt" nonplanar)" = 1 ]
    check "bent $method: warned" grep -q 'warning: 1 non-planar faces' "$tmp/bent-$method.err"
    before=$(json_value "$tmp/bent-$method.txt" area_before)
    after=$(json_value "$tmp/bent-$method.txt" area_after)
    check "bent $method: area_before $before = 7 + vector area of the quad" near "$before" "$want" 1e-6
    check "bent $method: area kept on the faces' planes ($after)" near "$after" "$before" 1e-6
    surface=$(json_value "$tmp/bent-$method.txt" surface_area_after)
    check "bent $method: the bent quad covers more in space ($surface)" \
        awk -v s="$surface" -v a="$after" 'BEGIN { exit !(s > a + 1e-3) }'
    check "bent $method: 6 + 2 triangles" [ "$(grep -c '^f ' "$tmp/bent-$method.obj")" = 8 ]
done

# a real quad mesh with strongly bent faces (some cross themselves even on
# their best plane): every method goes through, the vector method hands
# those faces to ear clipping and says so
spot="${GEO_SHARED_DATA:-}/models/spot/spot_control_mesh.obj"
if [ -r "$spot" ]; then
    "$GEO" triangulate "$spot" -o "$tmp/spot.obj" --method vector --json > "$tmp/spot.txt" 2> "$tmp/spot.err"
    check "spot vector: exit 0" [ $? = 0 ]
    check "spot vector: faces handed to ear clipping counted" \
        awk -v n="$(json_value "$tmp/spot.txt" fallbacks)" 'BEGIN { exit !(n > 0) }'
    check "spot vector: warned about them" grep -q 'cross themselves' "$tmp/spot.err"
    check "spot vector: only triangles" [ "$(awk '/^f / && NF != 4' "$tmp/spot.obj" | wc -l)" = 0 ]
fi

# bad input: clear errors, right exit codes, no partial output
printf '[[[0,0],[1,0],\n[1]]]' > "$tmp/bad.json"
"$GEO" triangulate "$tmp/bad.json" -o "$tmp/bad.obj" 2> "$tmp/bad.err"
check "malformed JSON: exit 1" [ $? = 1 ]
check "malformed JSON: names file:line" grep -q 'bad.json:2' "$tmp/bad.err"
check "malformed JSON: no output" [ ! -e "$tmp/bad.obj" ]
printf '[[[0,0],[1,0],[1,1e999]]]' > "$tmp/inf.json"
"$GEO" triangulate "$tmp/inf.json" -o "$tmp/inf.obj" 2> /dev/null
check "non-finite coordinate: exit 1" [ $? = 1 ]
printf '[[[0,0],[1,0],\n [1e308,1]]]' > "$tmp/huge.json"
"$GEO" triangulate "$tmp/huge.json" -o "$tmp/huge.obj" 2> "$tmp/huge.err"
check "1e308 coordinate: exit 1" [ $? = 1 ]
check "1e308 coordinate: names file:line:column" grep -q 'huge.json:2:3: coordinate 1e+308 is out of range' "$tmp/huge.err"
"$GEO" triangulate "$tmp/square.json" -o "$tmp/x.obj" --method nope 2> /dev/null
check "unknown method: exit 2" [ $? = 2 ]
"$GEO" triangulate "$tmp/square.json" 2> /dev/null
check "missing -o: exit 2" [ $? = 2 ]
"$GEO" triangulate "$tmp/missing.json" -o "$tmp/x.obj" 2> /dev/null
check "missing input: exit 3" [ $? = 3 ]
"$GEO" triangulate "$tmp/square.json" -o "$tmp/x.obj" --method fan 2> /dev/null
check "fan with holes: exit 4" [ $? = 4 ]
"$GEO" triangulate --help > /dev/null
check "--help: exit 0" [ $? = 0 ]

# a 160k-corner spiral strip: ears only at its tips, so ear clipping once
# took 9 s of CPU; now it stays near-linear (CDT past its budget, said so);
# without CGAL there is nothing to fall back on, so only builds with it are timed
"$GEO" triangulate "$tmp/square.json" -o "$tmp/x.obj" --method cdt -q 2> /dev/null
if [ $? = 4 ]; then
    echo "skip: spiral timing (cdt unsupported in this build)"
else
    awk 'BEGIN { k = 80000; pi = atan2(0, -1); printf "[["
        for (i = 0; i < k; i++) { t = i / (k - 1) * 400 * pi; r = 1 + t
            printf "%s[%.17g,%.17g]", i ? "," : "", (r + 0.5) * cos(t), (r + 0.5) * sin(t) }
        for (i = k - 1; i >= 0; i--) { t = i / (k - 1) * 400 * pi; r = 1 + t
            printf ",[%.17g,%.17g]", r * cos(t), r * sin(t) }
        print "]]" }' > "$tmp/spiral.json"
    "$GEO" triangulate "$tmp/spiral.json" -o "$tmp/spiral.obj" --json -q > "$tmp/spiral.txt"
    check "spiral: exit 0" [ $? = 0 ]
    secs=$(json_value "$tmp/spiral.txt" seconds)
    limit=3; [ "${GEO_TEST_SANITIZE:-0}" = 1 ] && limit=15 # the sanitizers slow the linear path a few times
    check "spiral: ear clipping in $secs s < $limit s" awk -v s="$secs" -v l="$limit" 'BEGIN { exit !(s < l) }'
    check "spiral: 159998 triangles" [ "$(json_value "$tmp/spiral.txt" triangles)" = 159998 ]
    if [ -n "$(json_value "$tmp/spiral.txt" budget_fallbacks)" ]; then
        check "spiral: fallback named" [ "$(json_value "$tmp/spiral.txt" fallback_method)" = cdt ]
    fi
fi

# the vector method on stars: no split points, so no duplicates, cracks or
# flipped triangles; the boundary is the star's own 2k edges
for k in 5 10 17 50; do
    awk -v k=$k 'BEGIN { pi = atan2(0, -1); printf "[["
        for (i = 0; i < 2 * k; i++) { r = i % 2 ? 0.4 : 1; a = pi * i / k
            printf "%s[%.17g,%.17g]", i ? "," : "", r * cos(a), r * sin(a) }
        print "]]" }' > "$tmp/star$k.json"
    "$GEO" triangulate "$tmp/star$k.json" -o "$tmp/star$k.obj" --method vector --json > "$tmp/star$k.txt" 2> "$tmp/star$k.err"
    check "star $k vector: exit 0" [ $? = 0 ]
    check "star $k vector: $((2 * k - 2)) triangles" [ "$(grep -c '^f ' "$tmp/star$k.obj")" = $((2 * k - 2)) ]
    check "star $k vector: no point added" [ "$(grep -c '^v ' "$tmp/star$k.obj")" = $((2 * k)) ]
    check "star $k vector: no warning" sh -c "! grep -q warning \"$tmp/star$k.err\""
    boundary=$(awk '/^f / { for (i = 2; i <= 4; i++) { a = $i; b = $(i == 4 ? 2 : i + 1); sub(/\/.*/, "", a); sub(/\/.*/, "", b)
        e = a < b ? a " " b : b " " a; n[e]++ } } END { c = 0; for (e in n) if (n[e] == 1) c++; print c }' "$tmp/star$k.obj")
    check "star $k vector: $boundary boundary edges = $((2 * k))" [ "$boundary" = $((2 * k)) ]
done

# a polygon of 20k random points crosses itself ~4e7 times: refused at once
# (CDT would need a point at each crossing), not minutes and gigabytes
if [ $cdt_ok = 1 ]; then
    awk 'BEGIN { srand(1); printf "[["; for (i = 0; i < 20000; i++) printf "%s[%.6f,%.6f]", i ? "," : "", rand(), rand(); print "]]" }' \
        > "$tmp/random.json"
    timeout 60 "$GEO" triangulate "$tmp/random.json" -o "$tmp/random.obj" 2> "$tmp/random.err"
    check "random polygon: exit 1" [ $? = 1 ]
    check "random polygon: says why" grep -q "too many to triangulate; ring 0 crosses at edge" "$tmp/random.err"
    check "random polygon: no output" [ ! -e "$tmp/random.obj" ]
fi

if [ $failures -ne 0 ]; then
    echo "$failures checks failed"
    exit 1
fi
echo "all checks passed"
