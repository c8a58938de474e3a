#!/bin/bash
# Faults while writing: SIGKILL and SIGINT mid-write leave the previous output
# intact and no temporary file; a full device is reported with path and errno text.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_faults"
rm -rf "$tmp" && mkdir -p "$tmp/out" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

# A mesh big enough that writing it as ASCII PLY takes a while: a 700 x 700 grid.
awk 'BEGIN { n = 700; print "OFF"; print n * n, 2 * (n - 1) * (n - 1), 0;
             for (j = 0; j < n; j++) for (i = 0; i < n; i++) printf "%d %d %.6f\n", i, j, sin(i * 0.01) * cos(j * 0.013);
             for (j = 0; j + 1 < n; j++) for (i = 0; i + 1 < n; i++) {
                 a = j * n + i; printf "3 %d %d %d\n3 %d %d %d\n", a, a + 1, a + n, a + 1, a + n + 1, a + n } }' \
    > "$tmp/big.off" || fail "cannot make the input"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$tmp/small.off"
# What a complete conversion writes: a signal that lands after the rename
# leaves this in place, which is correct, but tests nothing.
"$GEO" convert "$tmp/big.off" "$tmp/complete.ply" --ascii -q || fail "reference write"

# Waits until $1 has a file open for writing in $tmp/out (an unnamed O_TMPFILE
# shows as "#inode (deleted)"), i.e. is mid-write; fails after ~20 s.
wait_for_write() {
    for _ in $(seq 2000); do
        kill -0 "$1" 2>/dev/null || return 1
        for fd in /proc/"$1"/fd/*; do
            case $(readlink "$fd" 2>/dev/null) in "$tmp/out/"*) return 0 ;; esac
        done
        sleep 0.01
    done
    return 1
}

for sig in KILL INT; do
    # Under load the write may finish between seeing it and the signal: retry then.
    for attempt in 1 2 3 4 5; do
        "$GEO" convert "$tmp/small.off" "$tmp/out/mesh.ply" --ascii -q || fail "first write"
        cp "$tmp/out/mesh.ply" "$tmp/previous.ply"
        # job control on: a background job of a script otherwise starts with SIGINT ignored
        set -m
        "$GEO" convert "$tmp/big.off" "$tmp/out/mesh.ply" --ascii -q &
        pid=$!
        set +m
        if ! wait_for_write $pid; then
            wait $pid
            rc=$?
            [ $rc -eq 0 ] && continue
            fail "SIG$sig: never saw the write in progress (exit $rc)"
        fi
        kill -s $sig $pid
        wait $pid
        rc=$?
        if [ $rc -ne 0 ] && ! cmp -s "$tmp/out/mesh.ply" "$tmp/complete.ply"; then break; fi
        echo "SIG$sig came after the write finished (attempt $attempt); again"
    done
    case $sig in
    KILL) [ $rc -eq 137 ] || fail "SIGKILL: exit $rc" ;;
    INT) [ $rc -eq 130 ] || fail "SIGINT: exit $rc, expected 130" ;;
    esac
    cmp -s "$tmp/out/mesh.ply" "$tmp/previous.ply" || fail "SIG$sig: previous output changed"
    left=$(ls -A "$tmp/out" | grep -v '^mesh\.ply$')
    [ -z "$left" ] || fail "SIG$sig: left behind: $left"
done

# The interrupted run's target is replaced by a complete run.
"$GEO" convert "$tmp/big.off" "$tmp/out/mesh.ply" -q || fail "full write"
[ "$(ls -A "$tmp/out")" = mesh.ply ] || fail "extra files after a full write"
"$GEO" info "$tmp/out/mesh.ply" --json | grep -q '"faces": *977202' || fail "full write is not complete"

# A full device: exit 3, the path and errno text in the message.
for fmt in obj ply off stl drc; do
    "$GEO" convert "$tmp/small.off" - --to $fmt -q > /dev/full 2> "$tmp/err"
    rc=$?
    if [ $fmt = drc ] && [ $rc -eq 4 ]; then continue; fi
    [ $rc -eq 3 ] || fail "/dev/full ($fmt): exit $rc"
    grep -q "No space left on device" "$tmp/err" || fail "/dev/full ($fmt): $(cat "$tmp/err")"
    grep -qE "(-|<stdout>):" "$tmp/err" || fail "/dev/full ($fmt): no path in: $(cat "$tmp/err")"
done
# A directory that cannot hold the output: path and errno text.
"$GEO" convert "$tmp/small.off" "$tmp/missing/dir/x.ply" 2> "$tmp/err"
[ $? -eq 3 ] || fail "missing directory: wrong exit"
grep -q "$tmp/missing/dir/x.ply.*No such file or directory" "$tmp/err" || fail "missing directory: $(cat "$tmp/err")"
echo "ok"
