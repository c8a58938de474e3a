#!/bin/bash
# geo compress and .drc input to other commands.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_compress"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

awk 'BEGIN { n = 40; print "OFF"; print n * n, 2 * (n - 1) * (n - 1), 0;
             for (j = 0; j < n; j++) for (i = 0; i < n; i++) printf "%d %d %.6f\n", i, j, sin(i * 0.2) * cos(j * 0.3);
             for (j = 0; j + 1 < n; j++) for (i = 0; i + 1 < n; i++) {
                 a = j * n + i; printf "3 %d %d %d\n3 %d %d %d\n", a, a + 1, a + n, a + 1, a + n + 1, a + n } }' \
    > "$tmp/grid.off"

"$GEO" compress "$tmp/grid.off" -o "$tmp/grid.drc" -q
rc=$?
if [ $rc -eq 4 ]; then
    echo "Draco not built in: compress reports unsupported (exit 4)"
    "$GEO" info "$tmp/grid.drc" 2>/dev/null; [ $? -eq 4 ] || [ ! -e "$tmp/grid.drc" ] || fail "drc read without Draco"
    exit 0
fi
[ $rc -eq 0 ] || fail "compress exit $rc"
"$GEO" compress "$tmp/grid.off" -o "$tmp/grid14.drc" --qp 14 --cl 10 --json > "$tmp/stats.json" || fail "compress --json"
grep -q '"triangles":3042' "$tmp/stats.json" || fail "stats: $(cat "$tmp/stats.json")"
[ "$(stat -c %s "$tmp/grid14.drc")" -gt "$(stat -c %s "$tmp/grid.drc")" ] || fail "14 bits are not larger than 11"
"$GEO" convert "$tmp/grid.drc" "$tmp/back.obj" || fail "convert from drc"
"$GEO" info "$tmp/back.obj" --json | grep -q '"faces":3042' || fail "faces lost"
"$GEO" info "$tmp/grid.drc" --json | grep -q '"format":"drc"' || fail "info on drc"
"$GEO" convert "$tmp/grid.off" "$tmp/conv.drc" && "$GEO" info "$tmp/conv.drc" -q > /dev/null || fail "convert to drc"

"$GEO" compress "$tmp/grid.off" -o "$tmp/x.drc" --qp 0 2>/dev/null; [ $? -eq 2 ] || fail "--qp 0 is a usage error"
"$GEO" compress "$tmp/grid.off" -o "$tmp/x.drc" --cl 11 2>/dev/null; [ $? -eq 2 ] || fail "--cl 11 is a usage error"
"$GEO" compress "$tmp/grid.off" 2>/dev/null; [ $? -eq 2 ] || fail "missing -o is a usage error"
head -c 40 "$tmp/grid.drc" > "$tmp/cut.drc"
"$GEO" convert "$tmp/cut.drc" "$tmp/cut.obj" 2> "$tmp/err"; [ $? -eq 1 ] || fail "truncated drc: exit"
grep -q "cut.drc" "$tmp/err" || fail "truncated drc: message $(cat "$tmp/err")"
[ ! -e "$tmp/cut.obj" ] || fail "output written for bad input"
[ ! -e "$tmp/x.drc" ] || fail "output written after a usage error"
echo ok
