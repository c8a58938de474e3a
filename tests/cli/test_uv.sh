#!/bin/bash
# geo uv end to end: JSON figures, seam handling on a generated cylinder,
# bad input and usage errors with their exit codes, no partial outputs.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_uv
rm -rf "$dir" && mkdir -p "$dir"

# An open 16-sided tube along z (no uvs): faces across the -x side straddle the cut.
awk 'BEGIN {
    n = 16; pi = atan2(0, -1)
    for (r = 0; r < 2; r++) for (j = 0; j < n; j++) printf "v %.6f %.6f %d\n", cos(2*pi*j/n), sin(2*pi*j/n), r
    for (j = 0; j < n; j++) { a = j + 1; b = (j + 1) % n + 1; printf "f %d %d %d %d\n", a, b, b + n, a + n }
}' > "$dir/tube.obj"

"$GEO" uv "$dir/tube.obj" --map cylindrical -o "$dir/tube_uv.obj" --json > "$dir/stats.json"
python3 - "$dir/stats.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for key in ("duplicated_vertices", "max_u_span", "max_v_span", "stretch_l2", "stretch_linf"):
    assert key in s, key
assert s["max_u_span"] < 0.5, s
assert s["seam_vertices"] == 2, s        # one per ring on the cut
assert s["duplicated_vertices"] == 2, s
PY
grep -c '^vt ' "$dir/tube_uv.obj" | grep -qx 34   # 32 vertices + 2 seam copies

# Without seam handling the straddling face spans almost the whole texture.
"$GEO" uv "$dir/tube.obj" --map cylindrical --no-seams -o "$dir/raw.obj" --json \
    | python3 -c 'import json,sys; s=json.load(sys.stdin); assert s["max_u_span"] > 0.9, s'

# Usage errors: exit 2, nothing written.
set +e
"$GEO" uv "$dir/tube.obj" --map conical -o "$dir/bad1.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "unknown map: exit $rc"; exit 1; }
"$GEO" uv "$dir/tube.obj" --axis 0,0,0 -o "$dir/bad2.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "zero axis: exit $rc"; exit 1; }
# Bad data: exit 1 with a message, nothing written.
printf 'v 0 0 0\nv 1 0 0\n' > "$dir/nofaces.obj"
"$GEO" uv "$dir/nofaces.obj" -o "$dir/bad3.obj" 2>"$dir/err.txt"; rc=$?
[ $rc -eq 1 ] || { echo "no faces: exit $rc"; exit 1; }
grep -q "no faces" "$dir/err.txt"
# Missing input: exit 3.
"$GEO" uv "$dir/missing.obj" -o "$dir/bad4.obj" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "missing input: exit $rc"; exit 1; }
set -e
for f in bad1 bad2 bad3 bad4; do [ ! -e "$dir/$f.obj" ] || { echo "partial output $f"; exit 1; }; done
ls "$dir" | grep -q '\.tmp\.' && { echo "temp file left behind"; exit 1; }
echo "geo uv: ok"
