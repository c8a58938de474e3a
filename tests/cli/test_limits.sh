#!/bin/bash
# Output-size limits: every command whose output the options (and the data)
# can make arbitrarily large estimates it before any work and refuses at
# once past --memory-limit (also spelled --max-memory), naming the estimate,
# with README's exit codes: 2 when the options alone pass the limit (terrain,
# render, fractal), 1 when the data take part (tessellate, pn, subdivide).
# A refusal must be fast and small (it allocates nothing big); a run whose
# estimate is just under the limit must succeed, and its peak memory stay
# within the limit, beyond what the process takes before any work, to 2 MiB
# (unchecked under the sanitizers, whose own memory would
# dominate).
set -uo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}" "${GEO_SOURCE_DIR:?}"
dir=$GEO_TEST_TMP/cli_limits
rm -rf "$dir" && mkdir -p "$dir"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
sanitize=${GEO_TEST_SANITIZE:-0}
[ "$sanitize" = 1 ] || sanitize=0
# A refusal takes milliseconds; the bound is for a regression that starts
# the work (the sanitizers slow start-up a few times).
max_seconds=2
[ "$sanitize" = 1 ] && max_seconds=10
max_refusal_kb=$((200 * 1024))
teapot=$GEO_SOURCE_DIR/data/teapot.bpt
have_time=0
[ -x /usr/bin/time ] && have_time=1

"$GEO" shape icosphere --level 1 -o "$dir/ico.obj" -q || { echo "cannot make the input"; exit 1; }

# measure NAME ARGS...: runs geo with a timeout (and, without the sanitizers,
# an address-space cap, so a regression cannot take the machine); sets rc,
# secs, kb (peak RSS, 0 when unknown) and leaves stderr in $dir/NAME.err.
measure() {
    local name=$1; shift
    local cap=""
    [ "$sanitize" = 1 ] || cap="ulimit -v $((6 * 1024 * 1024));"
    local start end
    start=$(date +%s%N)
    if [ $have_time = 1 ]; then
        bash -c "$cap"' exec /usr/bin/time -f "%M" -o "$0.rss" timeout 120 "$@"' "$dir/$name" "$GEO" "$@" \
            > "$dir/$name.out" 2> "$dir/$name.err"
        rc=$?
        kb=$(tail -1 "$dir/$name.rss" 2>/dev/null | tr -cd 0-9)
        [ -n "$kb" ] || kb=0
    else
        bash -c "$cap"' exec timeout 120 "$@"' sh "$GEO" "$@" > "$dir/$name.out" 2> "$dir/$name.err"
        rc=$?
        kb=0
    fi
    end=$(date +%s%N)
    local ms=$(((end - start) / 1000000))
    secs=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
}

# refuses NAME EXIT TEXT ARGS...: refused with exit EXIT, TEXT and the
# estimate in the message, fast and small, and nothing written.
refuses() {
    local name=$1 want=$2 text=$3; shift 3
    measure "$name" "$@"
    local err
    err=$(head -c 600 "$dir/$name.err")
    [ $rc -eq "$want" ] || fail "$name: exit $rc, expected $want: $err"
    grep -qF -- "$text" "$dir/$name.err" || fail "$name: message lacks '$text': $err"
    grep -qE '\(~[0-9.]+ [KMGTPE]i?B\), over the memory limit of [0-9]+ MiB' "$dir/$name.err" ||
        fail "$name: message lacks the estimate: $err"
    awk -v s="$secs" -v m="$max_seconds" 'BEGIN { exit !(s < m) }' || fail "$name: took $secs s (limit $max_seconds)"
    [ "$kb" -le $max_refusal_kb ] || fail "$name: peak RSS $kb KB"
    ls "$dir" | grep -q '^out\.' && fail "$name: left an output"
    rm -f "$dir"/out.*
    echo "ok: $name: exit $rc in ${secs}s, ${kb} KB: $(head -1 "$dir/$name.err")"
}

# ---- the issue's examples and their kin: refused at once ----
refuses tessellate_2000 1 "level 2000 on 32 patches would make 128,128,032 vertices and 256,000,000 triangles" \
    tessellate "$teapot" --level 2000 -o "$dir/out.obj"
refuses tessellate_adaptive 1 "tolerance 1e-07 on 32 patches would make" \
    tessellate "$teapot" --tolerance 1e-7 --level 100000 -o "$dir/out.obj"
refuses tessellate_alias 1 "over the memory limit of 2 MiB" \
    tessellate "$teapot" --level 100 --max-memory 2 -o "$dir/out.obj"
refuses pn_1000 1 "level 1000 on 80 triangles would make 40,120,080 vertices and 80,000,000 triangles" \
    pn "$dir/ico.obj" --level 1000 -o "$dir/out.obj"
refuses subdivide_12 1 "ico.obj: subdivide: level 12 on 80 faces would make 1,006,632,960 quads" \
    subdivide "$dir/ico.obj" --level 12 -o "$dir/out.obj"
refuses subdivide_loop 1 "triangles" subdivide "$dir/ico.obj" --scheme loop --level 9 --memory-limit 64 -o "$dir/out.obj"
refuses terrain_mesh 2 "--size 16384 needs a 16384x16384 field and its grid mesh" \
    terrain --method fft --size 16384 --mesh "$dir/out.obj" -o "$dir/out.png"
refuses terrain_size 2 "--size 65537 needs" terrain --method diamond-square --size 65537 -o "$dir/out.png"
refuses fractal_tree 2 "tree: 12 levels of 3 branches with 6 sides would make" \
    fractal tree --depth 12 --memory-limit 100 -o "$dir/out.obj"
refuses fractal_mandelbrot 2 "mandelbrot: a 16384x16384 RGB image" \
    fractal mandelbrot --size 16384x16384 --memory-limit 500 -o "$dir/out.png"
refuses fractal_koch 2 "koch: depth 10 would make" fractal koch --depth 10 --memory-limit 10 -o "$dir/out.svg"
if "$GEO" render "$dir/ico.obj" -o "$dir/probe.png" --size 8x8 -q 2> /dev/null; then
    refuses render_size 2 "--size 16384x16384 with --samples 4 needs a framebuffer" \
        render "$dir/ico.obj" --size 16384x16384 --samples 4 -o "$dir/out.png"
    have_render=1
else
    echo "skip: render (no GL backend in this build or on this machine)"
    have_render=0
fi

# One spelling, one range, in every command that takes it.
for cmd in "tessellate $teapot" "pn $dir/ico.obj" "subdivide $dir/ico.obj" "terrain" "render $dir/ico.obj" \
    "fractal tree" "bsp $dir/ico.obj"; do
    # shellcheck disable=SC2086
    "$GEO" $cmd --memory-limit 0 -o "$dir/out.x" > /dev/null 2> "$dir/range.err"
    rc=$?
    if [ $rc -eq 4 ] && grep -qF "built without the renderer" "$dir/range.err"; then
        echo "skip: $cmd --memory-limit 0 (built without the renderer)"
        continue
    fi
    [ $rc -eq 2 ] || fail "$cmd --memory-limit 0: exit $rc, expected 2"
    grep -qF -- "--memory-limit: expected a whole number from 1 to 1048576" "$dir/range.err" ||
        fail "$cmd --memory-limit 0: $(head -c 300 "$dir/range.err")"
    name=${cmd%% *}
    "$GEO" "$name" --help | grep -qF -- "--memory-limit MB  refuse at once work whose output and working memory" ||
        fail "geo $name --help does not document --memory-limit"
    "$GEO" "$name" --help | grep -qF -- "(default 1024; also spelled --max-memory)" ||
        fail "geo $name --help does not give the default"
done
"$GEO" bsp "$dir/ico.obj" --max-memory 64 --json > /dev/null 2>&1 || fail "bsp --max-memory 64 refused"

# ---- just under the limit: produced, within it ----
# estimate NAME ARGS...: the estimate in MiB (rounded up) from a refusal at 1 MiB.
estimate_mib() {
    local name=$1; shift
    "$GEO" "$@" --memory-limit 1 > /dev/null 2> "$dir/$name.est"
    sed -n 's/.*(~\([0-9.]*\) \([KMG]i*B\)), over the memory limit.*/\1 \2/p' "$dir/$name.est" | awk '
        { v = $1; if ($2 == "KiB") v /= 1024; if ($2 == "GiB") v *= 1024; printf "%d\n", v + 1 }'
}

# fits NAME ARGS...: refused one MiB under its estimate (when that is a
# limit), produced at the estimate rounded up, with the peak RSS within that
# limit plus what the process takes before any work (measured by a refusal).
fits() {
    local name=$1; shift
    local mib
    mib=$(estimate_mib "$name" "$@")
    [ -n "$mib" ] || { fail "$name: no estimate at 1 MiB: $(head -c 300 "$dir/$name.est")"; return; }
    measure "${name}_base" "$@" --memory-limit 1
    local base=$kb
    if [ "$mib" -gt 2 ]; then
        measure "${name}_under" "$@" --memory-limit $((mib - 2))
        [ $rc -eq 1 ] || [ $rc -eq 2 ] || fail "$name: at $((mib - 2)) MiB: exit $rc"
    fi
    measure "$name" "$@" --memory-limit "$mib"
    [ $rc -eq 0 ] || { fail "$name: at its estimate, $mib MiB: exit $rc: $(head -c 300 "$dir/$name.err")"; return; }
    if [ "$sanitize" = 0 ] && [ "$kb" -gt 0 ]; then
        local allowed=$((mib * 1024 + base + 2 * 1024))
        [ "$kb" -le "$allowed" ] || fail "$name: peak RSS $kb KB over the $mib MiB limit (+ $base KB to start)"
    fi
    echo "ok: $name: estimate $mib MiB, produced in ${secs}s, peak RSS $kb KB (start $base KB)"
    rm -f "$dir"/out.*
}

fits tessellate_fit tessellate "$teapot" --level 100 -o "$dir/out.ply"
fits tessellate_adaptive_fit tessellate "$teapot" --tolerance 1e-4 -o "$dir/out.ply"
fits pn_fit pn "$dir/ico.obj" --level 100 -o "$dir/out.ply"
fits subdivide_fit subdivide "$dir/ico.obj" --level 5 -o "$dir/out.ply"
fits subdivide_builtin_fit subdivide "$dir/ico.obj" --level 5 --backend builtin --limit -o "$dir/out.ply"
fits terrain_fit terrain --method fft --size 512 --mesh "$dir/out.ply" -o "$dir/out.png"
fits fractal_tree_fit fractal tree --depth 9 -o "$dir/out.ply"
fits fractal_mandelbrot_fit fractal mandelbrot --size 1200x1000 --iterations 16 -o "$dir/out.png"
fits fractal_koch_fit fractal snowflake --depth 9 -o "$dir/out.svg"
if [ $have_render = 1 ]; then
    # the GL driver's own memory is not the framebuffer's: only the limit's effect is checked
    "$GEO" render "$dir/ico.obj" --size 400x300 --samples 4 --memory-limit 5 -o "$dir/out.png" -q ||
        fail "render at its estimate"
    "$GEO" render "$dir/ico.obj" --size 400x300 --samples 4 --memory-limit 4 -o "$dir/out.png" -q 2> /dev/null
    rc=$?
    [ $rc -eq 2 ] || fail "render one MiB under its estimate: exit $rc"
fi

# ---- a fault of the input is named as the input's, never the output's ----
# Coordinates near float's range overflow the limit tangents (OpenSubdiv) or
# the refinement: the message names the input file, exit 1, nothing written.
printf 'v 1e38 1e38 0\nv 1e38 -1e38 0\nv -1e38 1e38 1e38\nv 1e38 0 -1e38\nf 1 2 3\nf 1 3 4\nf 2 4 3\nf 1 4 2\n' \
    > "$dir/huge.obj"
for scheme in catmark loop; do
    "$GEO" subdivide "$dir/huge.obj" --scheme $scheme --level 3 --limit -o "$dir/out.obj" -q 2> "$dir/huge.err"
    rc=$?
    err=$(head -c 400 "$dir/huge.err")
    if [ $rc -ne 0 ]; then
        [ $rc -eq 1 ] || fail "subdivide --limit, huge coordinates ($scheme): exit $rc: $err"
        grep -qF "geo subdivide: $dir/huge.obj: " "$dir/huge.err" || fail "subdivide --limit ($scheme) blames: $err"
        grep -qF "out.obj" "$dir/huge.err" && fail "subdivide --limit ($scheme) names the output: $err"
        [ ! -e "$dir/out.obj" ] || fail "subdivide --limit ($scheme) left an output"
    fi
    rm -f "$dir/out.obj"
done
"$GEO" subdivide "$dir/ico.obj" --level 12 --limit -o "$dir/out.obj" 2> "$dir/blame.err"
grep -qF "geo subdivide: $dir/ico.obj: subdivide: level 12" "$dir/blame.err" ||
    fail "subdivide past its limit does not name the input: $(head -c 300 "$dir/blame.err")"

[ $failures -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "limits: all checks passed"
