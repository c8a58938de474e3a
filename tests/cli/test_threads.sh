#!/bin/bash
# --threads and GEO_THREADS on the commands with a parallel path: the same
# output bytes for 1, 2, 3 and 8 threads (the figures only, not the timing),
# and exit 2 for a value that is not a whole number from 0 to 1024, given
# either way.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_threads
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }

expect_exit() {
    local want=$1; shift
    local got=0
    "$@" > "$dir/out" 2> "$dir/err" || got=$?
    [ "$got" = "$want" ] || fail "$* exited $got, expected $want: $(cat "$dir/err")"
}

"$GEO" shape sphere --segments 40 -o "$dir/a.obj" -q
"$GEO" shape icosphere -o "$dir/b.obj" -q

# compare: the JSON figures without "seconds".
figures() { python3 -c 'import json,sys; s=json.load(sys.stdin); s.pop("seconds"); print(json.dumps(s, sort_keys=True))'; }
"$GEO" compare "$dir/a.obj" "$dir/b.obj" --samples 200000 --threads 1 --json | figures > "$dir/compare1"
for n in 2 3 8 0; do
    "$GEO" compare "$dir/a.obj" "$dir/b.obj" --samples 200000 --threads $n --json | figures > "$dir/compare$n"
    cmp -s "$dir/compare1" "$dir/compare$n" || fail "compare --threads $n differs from --threads 1"
done
GEO_THREADS=3 "$GEO" compare "$dir/a.obj" "$dir/b.obj" --samples 200000 --json | figures > "$dir/compare_env"
cmp -s "$dir/compare1" "$dir/compare_env" || fail "compare with GEO_THREADS=3 differs"

for bad in -1 1025 abc 2x ""; do
    expect_exit 2 "$GEO" compare "$dir/a.obj" "$dir/b.obj" --threads "$bad"
    grep -q -- "--threads" "$dir/err" || fail "--threads '$bad': the message does not name the option"
done
for bad in -1 1025 abc; do
    expect_exit 2 env GEO_THREADS="$bad" "$GEO" compare "$dir/a.obj" "$dir/b.obj"
    grep -q "GEO_THREADS" "$dir/err" || fail "GEO_THREADS='$bad': the message does not name it"
done
# terrain: the noise methods' heightmaps, byte for byte.
for m in fbm simplex diamond-square; do
    "$GEO" terrain --method $m --size 300 --seed 5 --threads 1 -o "$dir/t1.pfm" -q
    for n in 2 3 8; do
        "$GEO" terrain --method $m --size 300 --seed 5 --threads $n -o "$dir/t$n.pfm" -q
        cmp -s "$dir/t1.pfm" "$dir/t$n.pfm" || fail "terrain $m --threads $n differs from --threads 1"
    done
done
expect_exit 2 "$GEO" terrain --method fbm --size 64 --threads x -o "$dir/t.pfm"
[ ! -e "$dir/t.pfm" ] || fail "terrain --threads x left an output"

# Empty means unset.
GEO_THREADS= "$GEO" compare "$dir/a.obj" "$dir/b.obj" --samples 1000 -q > /dev/null
echo "threads: ok"
