#!/bin/bash
# geo-view under Xvfb, driven by --script: a standard view's screenshot is
# the image `geo render` makes of the same view; trackball drags, zoom and
# toggles change it; script errors exit 2 and no display exits 4.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}" "${GEO_BUILD_DIR:?}"
VIEW=$GEO_BUILD_DIR/viewer/geo-view
[ -x "$VIEW" ] || { echo "skip: geo-view not built"; exit 77; }
command -v xvfb-run > /dev/null || { echo "skip: xvfb-run not installed"; exit 77; }
# GLFW unloads libGL at exit, and Mesa's GLX driver leaves its driconf
# strings behind; LeakSanitizer cannot attribute (or be told to ignore)
# frames of an unloaded library, so leak checks stay with the headless tests.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
dir=$GEO_TEST_TMP/cli_view
rm -rf "$dir" && mkdir -p "$dir"
cd "$dir"

"$GEO" shape torus -o torus.obj -q
set +e
"$GEO" render torus.obj -o ref.png --size 160x120 --view front --samples 0 -q 2>/dev/null; rc=$?
set -e
[ $rc -eq 0 ] || { echo "skip: geo render cannot run here (exit $rc)"; exit 77; }

cat > script.txt <<'SCRIPT'
# the same camera as geo render --view front
view front
screenshot front.png
drag 60 60 110 75      # trackball
screenshot dragged.png
key w                  # wireframe on
key f                  # flat shading
zoom 1.5
pan 8 -4
screenshot wire.png
SCRIPT
set +e
timeout 120 xvfb-run -a -s "-screen 0 640x480x24" "$VIEW" torus.obj --size 160x120 --script script.txt \
    2> view.err; rc=$?
set -e
if [ $rc -eq 4 ]; then echo "skip: no GL 3.3 under Xvfb: $(cat view.err)"; exit 77; fi
[ $rc -eq 0 ] || { echo "geo-view: exit $rc"; cat view.err; exit 1; }

python3 - <<'PY'
import struct, zlib
def load(path):
    d = open(path, "rb").read(); i = 8; idat = b""
    while i < len(d):
        n, t = struct.unpack(">I4s", d[i:i + 8]); c = d[i + 8:i + 8 + n]; i += 12 + n
        if t == b"IHDR": w, h, depth, ctype = struct.unpack(">IIBB", c[:10]); assert (depth, ctype) == (8, 2)
        if t == b"IDAT": idat += c
    raw = zlib.decompress(idat); stride = 3 * w; prev = bytearray(stride); rows = []; p = 0
    for _ in range(h):
        f = raw[p]; line = bytearray(raw[p + 1:p + 1 + stride]); p += 1 + stride
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0; b = prev[x]; c = prev[x - 3] if x >= 3 else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                q = a + b - c; pa, pb, pc = abs(q - a), abs(q - b), abs(q - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line); prev = line
    return w, h, rows
def differing(a, b, tol):
    n = 0
    for ra, rb in zip(a, b):
        for x in range(0, len(ra), 3):
            n += max(abs(ra[x + k] - rb[x + k]) for k in range(3)) > tol
    return n
w, h, front = load("front.png"); assert (w, h) == (160, 120), (w, h)
_, _, ref = load("ref.png")
_, _, dragged = load("dragged.png")
_, _, wire = load("wire.png")
total = w * h
d = differing(front, ref, 8)
assert d <= 0.002 * total, f"window and headless front views differ in {d} pixels"
assert differing(front, dragged, 8) > 0.02 * total, "a trackball drag did not turn the view"
assert differing(dragged, wire, 8) > 0.02 * total, "zoom/pan/toggles changed nothing"
PY

# A bad script line: exit 2 naming the line.
printf 'view front\nspin 3\n' > bad.txt
set +e
timeout 120 xvfb-run -a -s "-screen 0 640x480x24" "$VIEW" torus.obj --size 64x64 --script bad.txt 2> bad.err; rc=$?
[ $rc -eq 2 ] || { echo "bad script: exit $rc"; exit 1; }
grep -q "bad.txt:2" bad.err
# No display at all: exit 4 with a message, not a crash.
env -u DISPLAY -u WAYLAND_DISPLAY "$VIEW" torus.obj --script script.txt 2> nodisplay.err; rc=$?
[ $rc -eq 4 ] || { echo "no display: exit $rc"; cat nodisplay.err; exit 1; }
"$VIEW" --help | grep -q "trackball"
"$VIEW" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "no file: exit $rc"; exit 1; }
set -e
echo ok
