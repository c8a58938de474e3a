#!/bin/bash
# geo convert across OFF, PLY and STL: pipes, exit codes, no partial output.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_formats"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$tmp/cube.off" <<'EOM'
OFF
# a unit cube
8 6 0
0 0 0
1 0 0
0 1 0
1 1 0
0 0 1
1 0 1
0 1 1
1 1 1
4 0 2 3 1
4 4 5 7 6
4 0 1 5 4
4 2 6 7 3
4 0 4 6 2
4 1 3 7 5
EOM

# every encoding and back to OFF keeps the text identical (shortest floats)
for out in a.ply b.stl; do
  "$GEO" convert -q "$tmp/cube.off" "$tmp/$out" || fail "convert to $out"
done
"$GEO" convert -q --ascii "$tmp/cube.off" "$tmp/c.ply" || fail "convert to ascii ply"
"$GEO" convert -q --big-endian "$tmp/cube.off" "$tmp/d.ply" || fail "convert to big-endian ply"
head -c 40 "$tmp/d.ply" | grep -q binary_big_endian || fail "big-endian header"
for f in a.ply c.ply d.ply; do
  "$GEO" convert -q "$tmp/$f" "$tmp/back.off" || fail "convert $f back"
  grep -v '^#' "$tmp/cube.off" | tr -s ' \n' > "$tmp/want" 
  tr -s ' \n' < "$tmp/back.off" > "$tmp/got"
  cmp -s "$tmp/want" "$tmp/got" || fail "$f did not round-trip"
done
# STL welds back to 8 vertices and 12 triangles
"$GEO" convert -q "$tmp/b.stl" "$tmp/stl.off" || fail "convert stl back"
sed -n 2p "$tmp/stl.off" | grep -q '^8 12 ' || fail "stl weld: $(sed -n 2p "$tmp/stl.off")"

# stdin and stdout (a pipe has no size: the reader buffers it within the memory limit)
cat "$tmp/a.ply" | "$GEO" convert -q --from ply - --to off - > "$tmp/pipe.off" || fail "pipe"
tr -s ' \n' < "$tmp/pipe.off" | cmp -s "$tmp/want" - || fail "pipe output differs"

# bad input: exit 1, a message naming the file and line, and no output file
printf 'OFF\n1000000000000 1 0\n0 0 0\n' > "$tmp/huge.off"
"$GEO" convert "$tmp/huge.off" "$tmp/huge.ply" 2> "$tmp/err"
rc=$?
[ $rc -eq 1 ] || fail "huge count: exit $rc"
grep -q 'huge.off:2: header declares 1000000000000 vertices' "$tmp/err" || fail "huge message: $(cat "$tmp/err")"
[ ! -e "$tmp/huge.ply" ] || fail "partial output left behind"
ls "$tmp" | grep -q '\.tmp\.' && fail "temp file left behind"
head -c 200 "$tmp/b.stl" > "$tmp/cut.stl"
"$GEO" convert "$tmp/cut.stl" "$tmp/cut.off" 2> "$tmp/err"
rc=$?
[ $rc -eq 1 ] || fail "truncated stl: exit $rc"
grep -q 'declares 12 triangles' "$tmp/err" || fail "truncated message: $(cat "$tmp/err")"
exit 0
