#!/bin/bash
# geo render and geo-view with materials: --crease normals for meshes
# without them (a capped cylinder's rim stays sharp), --texture for an
# untextured mesh, a missing texture as a warning (exit 0, not a failure),
# --no-textures, bad option values as usage errors, and geo-view drawing
# the textured spider as geo render does, with T turning textures off.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}" "${GEO_BUILD_DIR:?}"
dir=$GEO_TEST_TMP/cli_render_materials
rm -rf "$dir" && mkdir -p "$dir"
cd "$dir"

"$GEO" shape cylinder -o cyl.obj -q
# STL keeps no vertex normals: the renderer has to make them
"$GEO" convert cyl.obj cyl.off -q
"$GEO" convert cyl.obj cyl.stl -q
set +e
"$GEO" render cyl.off -o probe.png --size 8x8 -q 2>probe.err; rc=$?
set -e
[ $rc -eq 0 ] || { echo "skip: geo render cannot run here (exit $rc): $(cat probe.err)"; exit 77; }

for f in --crease --texture --no-textures; do
    "$GEO" render --help | grep -q -- "$f" || { echo "render --help lacks $f"; exit 1; }
done
for bad in -1 181 x; do
    set +e
    "$GEO" render cyl.off -o bad.png --crease "$bad" -q 2>/dev/null; rc=$?
    set -e
    [ $rc -eq 2 ] || { echo "--crease $bad: exit $rc, want 2"; exit 1; }
done
[ ! -e bad.png ]

# The capped cylinder: smooth everywhere (--crease 0) blends the caps'
# normals into the side's along the rims; the default crease keeps them apart.
"$GEO" render cyl.stl -o smooth.png --size 128x128 --samples 0 --crease 0 -q
"$GEO" render cyl.stl -o crease.png --size 128x128 --samples 0 -q
"$GEO" render cyl.stl -o crease40.png --size 128x128 --samples 0 --crease 40 -q
cmp -s crease.png crease40.png || { echo "the default crease is not 40 degrees"; exit 1; }
cat > png.py <<'PY'
import struct, zlib
def load(path):
    d = open(path, "rb").read(); pos = 8; idat = b""
    while pos < len(d):
        n = struct.unpack(">I", d[pos:pos + 4])[0]; t = d[pos + 4:pos + 8]; c = d[pos + 8:pos + 8 + n]; pos += 12 + n
        if t == b"IHDR": w, h, _, ct = struct.unpack(">IIBB", c[:10])
        if t == b"IDAT": idat += c
    raw = zlib.decompress(idat); ch = {2: 3, 6: 4, 0: 1}[ct]; stride = w * ch; rows = []; prev = bytearray(stride); i = 0
    for y in range(h):
        f = raw[i]; i += 1; line = bytearray(raw[i:i + stride]); i += stride
        for x in range(stride):
            a = line[x - ch] if x >= ch else 0; b = prev[x]; c = prev[x - ch] if x >= ch else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * ch:x * ch + 3]) for x in range(w)]); prev = line
    return w, h, rows
def differing(a, b, tol):
    return sum(1 for ra, rb in zip(a, b) for pa, pb in zip(ra, rb) if max(abs(x - y) for x, y in zip(pa, pb)) > tol)
PY
python3 - <<'PY'
from png import load, differing
w, h, s = load("smooth.png"); _, _, c = load("crease.png")
d = differing(s, c, 6)
print("crease: %d of %d pixels differ from the smooth normals" % (d, w * h))
assert d > 0.01 * w * h, "crease normals changed nothing"
PY

# A texture that cannot be loaded: a warning naming it, the image written.
"$GEO" render cyl.obj -o missing.png --size 64x64 --texture nonexistent.png 2>missing.err
grep -q "warning: --texture nonexistent.png: texture not loaded" missing.err
[ -s missing.png ]
# its fallback is visible, and --no-textures turns it off
"$GEO" render cyl.obj -o notex.png --size 64x64 --texture nonexistent.png --no-textures -q
cmp -s missing.png notex.png && { echo "the missing texture's fallback is not drawn"; exit 1; }
"$GEO" render cyl.obj -o missing_q.png --size 64x64 --texture nonexistent.png -q 2>missing_q.err
[ ! -s missing_q.err ] || { echo "-q printed: $(cat missing_q.err)"; exit 1; }

# geo-view: the spider as geo render draws it; T turns its textures off.
spider=${ASSIMP_MODELS:-/usr/share/assimp/models}/OBJ/spider.obj
VIEW=$GEO_BUILD_DIR/viewer/geo-view
if [ -r "$spider" ] && [ -x "$VIEW" ] && command -v xvfb-run >/dev/null; then
    "$VIEW" --help | grep -q "T textures on/off"
    "$GEO" render "$spider" -o ref.png --size 160x120 --view iso --samples 0 -q
    printf 'view iso\nscreenshot tex.png\nkey t\nscreenshot notex.png\n' > script.txt
    set +e
    # The GL driver geo-view loads under Xvfb leaks from frames of an unloaded
    # library (as in test_view.sh): leak checks stay with the headless tests.
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
        timeout 120 xvfb-run -a -s "-screen 0 640x480x24" "$VIEW" "$spider" --size 160x120 --script script.txt \
        >view.out 2>view.err; rc=$?
    set -e
    # exit 5: xvfb-run failing to clean up after geo-view finished
    [ $rc -eq 0 ] || { [ $rc -eq 5 ] && [ -s notex.png ]; } || { echo "geo-view: exit $rc"; cat view.err; exit 1; }
    python3 - <<'PY'
from png import load, differing
w, h, ref = load("ref.png"); _, _, tex = load("tex.png"); _, _, notex = load("notex.png")
assert differing(ref, tex, 8) <= 0.002 * w * h, "geo-view's textured spider is not geo render's"
assert differing(tex, notex, 8) > 0.05 * w * h, "T did not turn the textures off"
PY
else
    echo "note: geo-view part skipped (no spider, geo-view or xvfb-run)"
fi
echo "render materials: ok"
