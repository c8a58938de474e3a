#!/bin/bash
# Numbers in text that do not fit are errors naming file:line (never wrapped
# modulo 2^64), binary files are located by byte offset, a cut-short binary STL
# says what it is, and option values out of range are usage errors (exit 2)
# found when the options are parsed, before any work.
set -u
: "${GEO:?GEO must point at the geo binary}"
tmp="${GEO_TEST_TMP:-/tmp}/cli_checked_input"
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect CODE NEEDLE ARGS...: exit CODE and NEEDLE on stderr
expect() {
    local code=$1 needle=$2
    shift 2
    timeout 60 "$GEO" "$@" > /dev/null 2> "$tmp/err"
    local rc=$?
    [ $rc = "$code" ] || fail "$*: exit $rc, expected $code ($(head -c 300 "$tmp/err"))"
    grep -qF -- "$needle" "$tmp/err" || fail "$*: message lacks '$needle': $(head -c 300 "$tmp/err")"
}

big=18446744073709551616   # 2^64: read as 0 when it wraps
big3=18446744073709551619  # 2^64 + 3: read as 3
ply_head='ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n'
printf "${ply_head}element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 $big\n" \
    > "$tmp/index.ply"
printf "ply\nformat ascii 1.0\nelement vertex $big3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n" \
    > "$tmp/count.ply"
printf "${ply_head}element face $big3\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" \
    > "$tmp/faces.ply"
printf "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 $big\n" > "$tmp/index.off"
printf "OFF\n$big3 0 0\n0 0 0\n1 0 0\n0 1 0\n" > "$tmp/count.off"
printf "OFF\n3 $big3 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" > "$tmp/faces.off"
printf "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n$big3 0 1 2\n" > "$tmp/corners.off"
expect 1 "index.ply:13: vertex index out of range" info "$tmp/index.ply"
expect 1 "count.ply:3: element count out of range" info "$tmp/count.ply"
expect 1 "faces.ply:7: element count out of range" info "$tmp/faces.ply"
expect 1 "index.off:6: vertex index out of range" info "$tmp/index.off"
expect 1 "count.off:2: vertex count out of range" info "$tmp/count.off"
expect 1 "faces.off:2: face count out of range" info "$tmp/faces.off"
expect 1 "corners.off:6: face corner count out of range" info "$tmp/corners.off"
expect 1 "index.ply:13:" convert "$tmp/index.ply" "$tmp/out.obj"
[ -e "$tmp/out.obj" ] && fail "a mesh with a wrapped index was written"

# An 80-byte STL (a binary header and nothing else) says what it is.
head -c 80 /dev/zero > "$tmp/header.stl"
expect 1 "binary STL cut short" info "$tmp/header.stl"
grep -q "expected 'solid'" "$tmp/err" && fail "80-byte STL still reported as a bad ASCII STL"
# Binary OFF errors carry a byte offset, not a line 0.
printf '4OFF BINARY\n\0\0\0\3\0\0\0\1\0\0\0\0' > "$tmp/w0.off"
head -c 16 /dev/zero >> "$tmp/w0.off"
for _ in 1 2; do printf '\0\0\0\0\0\0\0\0\0\0\0\0\x3f\x80\0\0' >> "$tmp/w0.off"; done
printf '\0\0\0\3\0\0\0\0\0\0\0\1\0\0\0\2\0\0\0\0' >> "$tmp/w0.off"
expect 1 "w0.off: byte 24: vertex 0 has homogeneous coordinate w = 0" info "$tmp/w0.off"
grep -q "w0.off:0:" "$tmp/err" && fail "binary OFF error at line 0"

# Option values out of range: exit 2, at parse time (no output, no work).
expect 2 "--size 65537 needs" terrain --method diamond-square --size 65537 -o "$tmp/t.png"
[ -e "$tmp/t.png" ] && fail "terrain wrote an output for a rejected size"
expect 2 "--size" terrain --method fft --size 65536 -o "$tmp/t.png"
expect 2 "--size" terrain --method square-square --size 40000 -o "$tmp/t.png"
expect 2 "--strict-size" terrain --method diamond-square --size 100 --strict-size -o "$tmp/t.png"
expect 2 "LOD mesh needs" terrain --method fbm --size 100 --mesh "$tmp/m.obj" --lod-eye 0,0,100
expect 2 "--segments" shape sphere --segments 4000000000 -o "$tmp/s.obj"
expect 2 "--rings" shape sphere --rings 4000000000 -o "$tmp/s.obj"
expect 2 "--level" shape icosphere --level 40 -o "$tmp/s.obj"
expect 2 "exceed the limit" shape grid --segments 1048576 --rings 1048576 -o "$tmp/s.obj"
[ -e "$tmp/s.obj" ] && fail "shape wrote an output for rejected options"
# and the values in range still work
"$GEO" terrain --method diamond-square --size 65 -o "$tmp/ok.png" -q || fail "terrain --size 65"
"$GEO" shape icosphere --level 2 -o "$tmp/ok.obj" -q || fail "shape --level 2"
echo "checked input: ok"
