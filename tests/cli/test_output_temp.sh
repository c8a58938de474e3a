#!/bin/bash
# Named temporary files (the fallback where O_TMPFILE is unavailable, forced
# here with GEO_OUTPUT_NAMED_TEMP=1): a failed write and SIGINT leave none;
# SIGKILL leaves one .NAME.geo-tmp-PID-N, which the next successful write of
# that target removes once it is 15 minutes old, and nothing else is touched.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_output_temp"
rm -rf "$tmp" && mkdir -p "$tmp/out" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
export GEO_OUTPUT_NAMED_TEMP=1

awk 'BEGIN { n = 700; print "OFF"; print n * n, 2 * (n - 1) * (n - 1), 0;
             for (j = 0; j < n; j++) for (i = 0; i < n; i++) printf "%d %d %.6f\n", i, j, sin(i * 0.01) * cos(j * 0.013);
             for (j = 0; j + 1 < n; j++) for (i = 0; i + 1 < n; i++) {
                 a = j * n + i; printf "3 %d %d %d\n3 %d %d %d\n", a, a + 1, a + n, a + 1, a + n + 1, a + n } }' \
    > "$tmp/big.off" || fail "cannot make the input"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$tmp/small.off"
temps() { ls -A "$tmp/out" | grep -E '^\.mesh\.ply\.geo-tmp-[0-9]+-[0-9]+$'; }

# Waits until the named temp file of process $1 exists, i.e. it is mid-write.
wait_for_temp() {
    for _ in $(seq 2000); do
        kill -0 "$1" 2>/dev/null || return 1
        [ -e "$tmp/out/.mesh.ply.geo-tmp-$1-0" ] && return 0
        sleep 0.01
    done
    return 1
}

# Interrupts a write of big.off over a small mesh.ply with signal $1; sets rc.
interrupted_write() {
    for attempt in 1 2 3 4 5; do
        "$GEO" convert "$tmp/small.off" "$tmp/out/mesh.ply" --ascii -q || fail "first write"
        cp "$tmp/out/mesh.ply" "$tmp/previous.ply"
        set -m # a background job of a script otherwise starts with SIGINT ignored
        "$GEO" convert "$tmp/big.off" "$tmp/out/mesh.ply" --ascii -q &
        pid=$!
        set +m
        if ! wait_for_temp $pid; then
            wait $pid
            rc=$?
            [ $rc -eq 0 ] && continue
            fail "SIG$1: never saw a named temp file (exit $rc)"
        fi
        kill -s "$1" $pid
        wait $pid
        rc=$?
        [ $rc -eq 0 ] || return 0
        echo "SIG$1 came after the write finished (attempt $attempt); again"
    done
    fail "SIG$1: the write always finished first"
}

interrupted_write INT
[ $rc -eq 130 ] || fail "SIGINT: exit $rc, expected 130"
cmp -s "$tmp/out/mesh.ply" "$tmp/previous.ply" || fail "SIGINT: previous output changed"
[ "$(ls -A "$tmp/out")" = mesh.ply ] || fail "SIGINT: left behind: $(ls -A "$tmp/out")"

interrupted_write KILL
[ $rc -eq 137 ] || fail "SIGKILL: exit $rc"
cmp -s "$tmp/out/mesh.ply" "$tmp/previous.ply" || fail "SIGKILL: previous output changed"
stale=$(temps)
[ "$stale" = ".mesh.ply.geo-tmp-$pid-0" ] || fail "SIGKILL: expected one stale temp, found: $(ls -A "$tmp/out")"

# Decoys the cleanup must leave alone, all old: another target's temp, a live
# process's temp (this shell), a name off the pattern, a symlink.
sh -c 'exit 0' &
dead=$!
wait $dead
touch "$tmp/out/.other.ply.geo-tmp-$dead-0" "$tmp/out/.mesh.ply.geo-tmp-$$-0" "$tmp/out/.mesh.ply.geo-tmp-x"
ln -s "$tmp/small.off" "$tmp/out/.mesh.ply.geo-tmp-$dead-1"
decoys=".mesh.ply.geo-tmp-$$-0 .mesh.ply.geo-tmp-$dead-1 .mesh.ply.geo-tmp-x .other.ply.geo-tmp-$dead-0"
old=$(( $(date +%s) - 20 * 60 ))
for f in $decoys; do touch -h -d "@$old" "$tmp/out/$f"; done

# A young stale temp may belong to a writer on another host: kept.
"$GEO" convert "$tmp/small.off" "$tmp/out/mesh.ply" -q || fail "write after SIGKILL"
[ -e "$tmp/out/$stale" ] || fail "a temp file younger than 15 minutes was removed"
# Once old, the next successful write of mesh.ply removes it, and only it.
touch -d "@$old" "$tmp/out/$stale"
"$GEO" convert "$tmp/small.off" "$tmp/out/mesh.ply" -q || fail "second write after SIGKILL"
[ -e "$tmp/out/$stale" ] && fail "the stale temp $stale survived a successful write"
for f in $decoys; do
    [ -e "$tmp/out/$f" ] || [ -L "$tmp/out/$f" ] || fail "removed $f, which is not a stale temp of mesh.ply"
done
[ -e "$tmp/small.off" ] || fail "the symlink's target was removed"
rm -f "$tmp/out/".mesh.ply.geo-tmp-* "$tmp/out/".other.ply.geo-tmp-*

# Failed writes remove their temp file: the rename fails (target is a directory) ...
mkdir "$tmp/out/adir"
"$GEO" convert "$tmp/small.off" "$tmp/out/adir" --to ply -q 2> "$tmp/err"
[ $? -eq 3 ] || fail "rename onto a directory: wrong exit ($(cat "$tmp/err"))"
grep -q "adir" "$tmp/err" || fail "rename onto a directory: no path in: $(cat "$tmp/err")"
# ... or writing fails (a file size limit: EFBIG, with SIGXFSZ ignored).
( trap '' XFSZ; ulimit -f 64; exec "$GEO" convert "$tmp/big.off" "$tmp/out/mesh.ply" --ascii -q ) 2> "$tmp/err"
[ $? -eq 3 ] || fail "EFBIG: wrong exit ($(cat "$tmp/err"))"
grep -q "mesh.ply.*File too large" "$tmp/err" || fail "EFBIG: $(cat "$tmp/err")"
left=$(ls -A "$tmp/out" | grep -v -x -e mesh.ply -e adir)
[ -z "$left" ] || fail "failed writes left behind: $left"
"$GEO" info "$tmp/out/mesh.ply" --json | grep -q '"faces": *1\b' || fail "a failed write changed mesh.ply"
# A target name near NAME_MAX still gets a temp name that fits, either way.
long=$(printf 'm%.0s' $(seq 246)).ply
"$GEO" convert "$tmp/small.off" "$tmp/out/$long" -q || fail "named temp for a 250-byte target name"
GEO_OUTPUT_NAMED_TEMP=0 "$GEO" convert "$tmp/small.off" "$tmp/out/$long" -q ||
    fail "O_TMPFILE write of a 250-byte target name"
echo "ok"
