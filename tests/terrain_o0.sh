#!/bin/bash
# terrain_o0.sh OPTIMISED O0 DIR: runs tests/terrain_bits.c linked against the
# library and against the -O0 copy of its generators, and fails unless both
# wrote the same bits (the lines that differ name the generator).
set -euo pipefail
optimised=$1 o0=$2 dir=$3
mkdir -p "$dir"
"$optimised" "$dir/optimised.bin" > "$dir/optimised.txt"
"$o0" "$dir/o0.bin" > "$dir/o0.txt"
test -s "$dir/optimised.bin"
if ! cmp "$dir/optimised.bin" "$dir/o0.bin"; then
    echo "terrain generators give different bits at -O0 (<) and in the library (>):" >&2
    diff "$dir/o0.txt" "$dir/optimised.txt" >&2 || true
    exit 1
fi
echo "-O0 and the library agree on $(wc -l < "$dir/o0.txt") generator outputs ($(wc -c < "$dir/o0.bin") bytes)"
