#!/bin/bash
# Files an OBJ refers to (mtllib) are read within bounds: a device or a FIFO
# is refused without reading (or blocking), a library over the 64 MiB cap is
# refused by its size, the warning names the OBJ's line and never echoes the
# referenced file's text; and material names are looked up by hash, so many
# usemtl names or many newmtl materials take linear time.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_obj_refs"
rm -rf "$tmp" && mkdir -p "$tmp/a/b" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "skip: /usr/bin/time not installed"; exit 77; }

tri='v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
up=../../../../../../../../../..

# run SECONDS NAME OBJ: `geo info` within SECONDS and 200 MB, exit 0, a
# warning naming NAME:1 (the mtllib line)
run() {
    local seconds=$1 obj=$3
    timeout "$seconds" /usr/bin/time -v -o "$tmp/time" "$GEO" info "$obj" > /dev/null 2> "$tmp/err"
    local rc=$?
    [ $rc = 0 ] || fail "$obj: exit $rc ($(head -c 300 "$tmp/err"))"
    local kb
    kb=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$tmp/time")
    [ -n "$kb" ] && [ "$kb" -lt 200000 ] || fail "$obj: max RSS ${kb:-?} KB (limit 200 MB)"
    grep -qF -- "$2:1: material library" "$tmp/err" || fail "$obj: no warning at $2:1: $(head -c 300 "$tmp/err")"
}

# /dev/zero through a symlink and through a relative path
ln -s /dev/zero "$tmp/a/b/zero.mtl"
printf "mtllib zero.mtl\n$tri" > "$tmp/a/b/sym.obj"
run 10 sym.obj "$tmp/a/b/sym.obj"
grep -qF "is not a regular file" "$tmp/err" || fail "symlink to /dev/zero: $(head -c 300 "$tmp/err")"
printf "mtllib $up/dev/zero\n$tri" > "$tmp/a/b/rel.obj"
run 10 rel.obj "$tmp/a/b/rel.obj"
grep -qF "is not a regular file" "$tmp/err" || fail "relative /dev/zero: $(head -c 300 "$tmp/err")"

# a FIFO with no writer: refused, never waited on
mkfifo "$tmp/a/b/fifo.mtl" || fail "mkfifo"
printf "mtllib fifo.mtl\n$tri" > "$tmp/a/b/fifo.obj"
run 5 fifo.obj "$tmp/a/b/fifo.obj"
grep -qF "is not a regular file" "$tmp/err" || fail "FIFO: $(head -c 300 "$tmp/err")"

# a file that is no library: the warning quotes none of its text
if [ -r /etc/passwd ] && grep -q '^root:' /etc/passwd; then
    printf "mtllib $up/etc/passwd\n$tri" > "$tmp/a/b/pw.obj"
    run 10 pw.obj "$tmp/a/b/pw.obj"
    grep -q "root:" "$tmp/err" && fail "/etc/passwd echoed: $(head -c 300 "$tmp/err")"
fi
# the same for a library whose later lines are foreign: no token with ':' or '/'
printf 'newmtl a\nKd 1 1 1\nsecret:x:0:0:/root:/bin/sh\n' > "$tmp/a/b/foreign.mtl"
printf "mtllib foreign.mtl\n$tri" > "$tmp/a/b/foreign.obj"
timeout 10 "$GEO" info "$tmp/a/b/foreign.obj" > /dev/null 2> "$tmp/err" || fail "foreign.obj: exit $?"
grep -q "secret" "$tmp/err" && fail "foreign MTL line echoed: $(head -c 300 "$tmp/err")"
grep -qF "foreign.mtl:3:" "$tmp/err" || fail "foreign MTL line not named: $(head -c 300 "$tmp/err")"

# a library over the cap: refused by its size (a sparse file, nothing read)
truncate -s 65M "$tmp/a/b/huge.mtl" || fail "truncate"
printf "mtllib huge.mtl\n$tri" > "$tmp/a/b/huge.obj"
run 10 huge.obj "$tmp/a/b/huge.obj"
grep -qF "larger than the 64 MiB limit" "$tmp/err" || fail "oversize MTL: $(head -c 300 "$tmp/err")"

# 160k distinct usemtl names; 100k materials in one library
awk 'BEGIN { print "v 0 0 0\nv 1 0 0\nv 0 1 0"; for (i = 0; i < 160000; i++) print "usemtl m" i "\nf 1 2 3" }' \
    > "$tmp/use.obj"
start=$(date +%s.%N)
timeout 20 "$GEO" info "$tmp/use.obj" > /dev/null 2> "$tmp/err" || fail "160k usemtl: exit $? ($(head -c 300 "$tmp/err"))"
t=$(echo "$(date +%s.%N) - $start" | bc)
echo "160k usemtl names: ${t}s"
[ "$(echo "$t < 5" | bc)" = 1 ] || fail "160k usemtl names took ${t}s"
awk 'BEGIN { for (i = 0; i < 100000; i++) print "newmtl m" i "\nKd 1 0 0" }' > "$tmp/lib.mtl"
printf "mtllib lib.mtl\n${tri}usemtl m99999\nf 1 2 3\n" > "$tmp/mat.obj"
start=$(date +%s.%N)
timeout 20 "$GEO" convert "$tmp/mat.obj" "$tmp/mat_out.obj" > /dev/null 2> "$tmp/err" ||
    fail "100k materials: exit $? ($(head -c 300 "$tmp/err"))"
t=$(echo "$(date +%s.%N) - $start" | bc)
echo "100k materials: ${t}s"
[ "$(echo "$t < 5" | bc)" = 1 ] || fail "100k materials took ${t}s"
# first-seen order kept: the library's order, then the undefined ones
[ "$(grep -c '^newmtl ' "$tmp/mat_out.mtl")" = 100000 ] || fail "100k materials: written library lacks materials"
[ "$(grep -m1 '^newmtl ' "$tmp/mat_out.mtl")" = "newmtl m0" ] || fail "100k materials: order changed"
grep -q '^usemtl m99999$' "$tmp/mat_out.obj" || fail "100k materials: usemtl lost"
echo "PASS"
