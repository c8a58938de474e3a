#!/bin/bash
# geo-view under Xvfb, driven by --script: a standard view's screenshot is
# the image `geo render` makes of the same view; trackball drags, zoom and
# toggles change it; script errors exit 2 and no display exits 4. Then the
# interactive features, each checked against the input files themselves:
# picking (face, position and barycentrics against the ray computed here),
# the stats overlay's text pixels, watch-mode reloads, the LOD slider
# (triangle counts against the .pm file's levels), the reduced mesh while
# dragging, drag-and-drop, turntable mode and fit-to-view, and the two frame
# qualities (antialiased still frames, one-sample moving frames).
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}" "${GEO_BUILD_DIR:?}"
VIEW=$GEO_BUILD_DIR/viewer/geo-view
[ -x "$VIEW" ] || { echo "skip: geo-view not built"; exit 77; }
command -v xvfb-run > /dev/null || { echo "skip: xvfb-run not installed"; exit 77; }
# GLFW unloads libGL at exit, and Mesa's GLX driver leaves its driconf
# strings behind; LeakSanitizer cannot attribute (or be told to ignore)
# frames of an unloaded library, so leak checks stay with the headless tests.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# xvfb-run under a time limit. Exit 5 is xvfb-run's own failure to clean up
# its temporary directory after the program ran (seen under load), never
# geo-view's, and it hides the program's status: the program's own status
# is kept in a file, and used when xvfb-run says 5; without one (the program
# did not get to run), run again.
xrun() {
    local rc attempt
    for attempt in 1 2 3; do
        rm -f "$XRUN_STATUS"
        timeout 120 xvfb-run -a -s "-screen 0 640x480x24" sh -c '"$@"; s=$?; echo $s > "$XRUN_STATUS"; exit $s' xrun "$@"
        rc=$?
        [ $rc -eq 5 ] && [ -s "$XRUN_STATUS" ] && rc=$(cat "$XRUN_STATUS")
        [ $rc -eq 5 ] || return $rc
        echo "xvfb-run could not clean up (attempt $attempt); again" >&2
    done
    return $rc
}
dir=$GEO_TEST_TMP/cli_view
rm -rf "$dir" && mkdir -p "$dir"
export XRUN_STATUS="$dir/.xrun-status"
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
xrun "$VIEW" torus.obj --size 160x120 --script script.txt \
    2> view.err; rc=$?
set -e
if [ $rc -eq 4 ]; then echo "skip: no GL 3.3 under Xvfb: $(cat view.err)"; exit 77; fi
[ $rc -eq 0 ] || { echo "geo-view: exit $rc"; cat view.err; exit 1; }

cat > png.py <<'PY'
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
PY
python3 - <<'PY'
from png import load, differing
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
xrun "$VIEW" torus.obj --size 64x64 --script bad.txt 2> bad.err; rc=$?
[ $rc -eq 2 ] || { echo "bad script: exit $rc"; exit 1; }
grep -q "bad.txt:2" bad.err
# No display at all: exit 4 with a message, not a crash.
env -u DISPLAY -u WAYLAND_DISPLAY "$VIEW" torus.obj --script script.txt 2> nodisplay.err; rc=$?
[ $rc -eq 4 ] || { echo "no display: exit $rc"; cat nodisplay.err; exit 1; }
"$VIEW" --help | grep -q "trackball"
"$VIEW" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "no file: exit $rc"; exit 1; }
set -e
for word in pick turntable "fit to view" "stats overlay" "--watch" "LOD slider" screenshot "drop a file"; do
    "$VIEW" --help | grep -q -- "$word" || { echo "--help does not mention '$word'"; exit 1; }
done

run_view() { # run_view OUT ERR ARGS...: geo-view under Xvfb, failing the test on a non-zero exit
    local out=$1 err=$2
    shift 2
    set +e
    xrun "$VIEW" "$@" > "$out" 2> "$err"; local rc=$?
    set -e
    [ $rc -eq 0 ] || { echo "geo-view $*: exit $rc"; cat "$err"; exit 1; }
}

# ---- picking: a cube of quads (an OFF file, so face ids and vertex indices
# are the file's), clicked from the front view.
cat > cube.off <<'MESH'
OFF
8 6 0
-0.5 -0.5 -0.5
0.5 -0.5 -0.5
0.5 0.5 -0.5
-0.5 0.5 -0.5
-0.5 -0.5 0.5
0.5 -0.5 0.5
0.5 0.5 0.5
-0.5 0.5 0.5
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 2 3 7 6
4 0 4 7 3
4 1 2 6 5
MESH
cat > pick.txt <<'SCRIPT'
view front
click 80 60            # the centre: the front quad's midpoint, on its fan diagonal
click 100 50
click 57.5 80.25
click 3 3
key c                  # culling off: the back face is still behind the front one
click 100 50
view back
key c
click 100 50
SCRIPT
run_view pick.out pick.err cube.off --size 160x120 --script pick.txt
python3 - <<'PY'
import math
lines = [l.split() for l in open("pick.out")]
picks = [l for l in lines if l[0] == "pick"]
assert len(picks) == 6, picks
vs, faces = [], []
rows = [l.split() for l in open("cube.off")][2:]
vs = [tuple(map(float, r)) for r in rows[:8]]
faces = [tuple(map(int, r[1:])) for r in rows[8:]]
# The front view's camera, from the framing geo render documents: the bounding
# sphere (for this cube the sphere through its corners, radius half the
# diagonal) fills the narrower 35 degree field of view, with 2% margin.
w, h = 160, 120
half = math.radians(35) / 2
radius = math.sqrt(3) / 2
def check(p, x, y, facing):
    # facing +1: the front view (eye on +Z, right = +X); -1: the back view
    # (eye on -Z, right = -X). Either way the hit lies on the face z = 0.5 facing.
    face = int(p[2]); corners = list(map(int, p[4:7]))
    pos = list(map(float, p[8:11])); bary = list(map(float, p[12:15]))
    f = faces[face]
    zf = 0.5 * facing
    assert all(abs(vs[c][2] - zf) < 1e-9 for c in f), ("not the face towards the camera", p)
    assert corners[0] == f[0] and any(corners[1:] == [f[i], f[i + 1]] for i in range(1, len(f) - 1)), \
        ("not a fan triangle of the face", p, f)
    assert abs(sum(bary) - 1) < 1e-6 and min(bary) >= -1e-6, p
    recon = [sum(b * vs[c][k] for b, c in zip(bary, corners)) for k in range(3)]
    assert max(abs(a - b) for a, b in zip(recon, pos)) < 1e-5, (recon, pos)
    depth = radius / math.sin(half) * 1.02 - 0.5
    nx, ny = 2 * x / w - 1, 1 - 2 * y / h
    want = (facing * nx * math.tan(half) * w / h * depth, ny * math.tan(half) * depth, zf)
    assert max(abs(a - b) for a, b in zip(want, pos)) < 2e-3, (want, pos)
check(picks[0], 80, 60, 1)
centre = picks[0]
assert int(centre[2]) == 1, centre  # the quad 4 5 6 7 on z = +0.5
# On the diagonal from corner 4 to corner 6: half of each, none of the third corner.
weights = dict(zip(map(int, centre[4:7]), map(float, centre[12:15])))
assert abs(weights[4] - 0.5) < 1e-6 and abs(weights[6] - 0.5) < 1e-6, centre
check(picks[1], 100, 50, 1)
check(picks[2], 57.5, 80.25, 1)
assert picks[3] == ["pick", "none"], picks[3]
check(picks[4], 100, 50, 1)
check(picks[5], 100, 50, -1)
PY

# ---- stats overlay: text-coloured pixels in the top left corner only when shown.
cat > overlay.txt <<'SCRIPT'
view front
screenshot plain.png
key s
screenshot stats.png
stats
key s
click 255 120          # on the torus' tube, right of the hole
screenshot picked.png
SCRIPT
run_view overlay.out overlay.err torus.obj --size 320x240 --script overlay.txt
grep -q "^stats vertices [0-9]* triangles [0-9]* drawn" overlay.out
python3 - <<'PY'
from png import load
def text_pixels(path):
    w, h, rows = load(path); n = 0
    for y in range(0, 60):
        r = rows[y]
        for x in range(0, 200):
            if r[3 * x] > 200 and 160 < r[3 * x + 1] < 240 and r[3 * x + 2] < 100: n += 1
    return n
plain, stats = text_pixels("plain.png"), text_pixels("stats.png")
assert plain == 0, plain
assert stats > 200, stats
# A pick shows its face and barycentrics at the bottom left, and a marker on the point.
w, h, rows = load("picked.png")
info = sum(1 for y in range(h - 40, h) for x in range(0, 200)
           if rows[y][3 * x] > 200 and 160 < rows[y][3 * x + 1] < 240 and rows[y][3 * x + 2] < 100)
assert info > 100, info
marker = sum(1 for y in range(110, 131) for x in range(245, 266)
             if rows[y][3 * x] > 200 and rows[y][3 * x + 1] < 90 and 110 < rows[y][3 * x + 2] < 190)
assert marker >= 10, marker
assert text_pixels("picked.png") == 0  # the stats are off again
PY

# ---- watch mode: the file is replaced while geo-view runs; it reloads and
# keeps the camera (a zoomed view stays zoomed); a broken version in between
# is reported and skipped.
"$GEO" shape box -o watched.obj -q
"$GEO" shape sphere -o sphere.obj -q
cat > watch.txt <<'SCRIPT'
view front
zoom 1.5
screenshot watch1.png
stats
wait-reload 60
stats
screenshot watch2.png
SCRIPT
rm -f watch1.png watch2.png
set +e
timeout 120 xvfb-run -a -s "-screen 0 640x480x24" "$VIEW" watched.obj --watch --size 160x120 --script watch.txt \
    > watch.out 2> watch.err &
pid=$!
for _ in $(seq 600); do [ -s watch1.png ] && break; sleep 0.1; done
sleep 0.2
# First a broken file: reported, and the last good model stays; then the sphere.
printf 'v 0 0 0\nf 1 2 3\n' > watched.tmp && mv watched.tmp watched.obj
for _ in $(seq 600); do grep -q "reload failed" watch.err && break; sleep 0.1; done
cp sphere.obj watched.tmp && mv watched.tmp watched.obj
wait $pid; rc=$?
set -e
# (exit 5 after geo-view finished is xvfb-run failing to clean up, as above)
[ $rc -eq 0 ] || { [ $rc -eq 5 ] && grep -q "problem while cleaning up" watch.err; } ||
    { echo "watch: exit $rc"; cat watch.err; exit 1; }
grep -q "reloaded" watch.err
grep -q "reload failed, keeping the last good model: .*watched.obj" watch.err
python3 - <<'PY'
from png import load, differing
lines = [l.split() for l in open("watch.out") if l.startswith("stats")]
sphere = sum(1 for l in open("sphere.obj") if l.startswith("f "))
assert lines[0][4] == "12" and lines[1][4] == str(sphere), lines
w, h, a = load("watch1.png"); _, _, b = load("watch2.png")
assert differing(a, b, 8) > 0.05 * w * h, "the reload did not change the picture"
PY

# ---- LOD slider on a progressive mesh: triangle counts follow the file's levels.
"$GEO" simplify sphere.obj -o sphere_s.obj --ratio 0.1 --progressive sphere.pm -q
cat > lod.txt <<'SCRIPT'
view iso
lod 1
screenshot lod_full.png
lod 0
screenshot lod_base.png
key ]
key ]
key [
lod 0.5
key end
key home
click 88 226          # on the slider, a quarter of the way along
stats
SCRIPT
run_view lod.out lod.err sphere.pm --size 320x240 --script lod.txt
python3 - <<'PY'
from png import load, differing
rows = [l.split() for l in open("sphere.pm")]
nv, base, nt = int(rows[1][1]), int(rows[1][3]), int(rows[1][5])
levels = [int(r[4]) for r in rows if r[0] == "f"]
def triangles(n): return sum(1 for l in levels if l < n)
got = [(int(l[2]), int(l[4])) for l in (x.split() for x in open("lod.out")) if l[0] == "lod"]
assert len(got) == 9, got  # the slider click prints the ninth
for vertices, tris in got:
    assert tris == triangles(vertices), (vertices, tris, triangles(vertices))
assert got[0] == (nv, nt) and got[1][0] == base, got
assert got[1][1] < got[2][1] < got[3][1] and got[4][1] == got[2][1], got
assert abs(got[5][0] - (base + (nv - base) / 2)) <= 1, got[5]
assert got[6][0] == nv and got[7][0] == base, got
stats = [l.split() for l in open("lod.out") if l.startswith("stats")][0]
# The slider's track runs from 12 px to width - 12 px.
quarter = base + (nv - base) * (88 - 12) / (320 - 24)
assert abs(got[8][0] - quarter) <= 0.02 * (nv - base), (got[8], quarter)
assert int(stats[2]) == got[8][0], stats
w, h, a = load("lod_full.png"); _, _, b = load("lod_base.png")
assert differing(a, b, 8) > 0.002 * w * h, "the coarsest level looks like the finest"
PY

# ---- reduced mesh while the camera moves, drag-and-drop, turntable, fit-to-view.
cat > interact.txt <<'SCRIPT'
view front
stats
press 20 20
move 60 40
stats                  # dragging: the reduced mesh
release 60 40
stats
view front
screenshot fit_ref.png
pan 30 -20
zoom 2
key z                  # fit to view: centred and framed again, same direction
screenshot fit.png
key o                  # turntable: a horizontal drag keeps the up axis vertical
drag 40 60 100 60
screenshot turntable.png
drop cube.off
stats
SCRIPT
run_view interact.out interact.err torus.obj --size 160x120 --reduce-above 200 --script interact.txt
python3 - <<'PY'
from png import load, differing
s = [l.split() for l in open("interact.out") if l.startswith("stats")]
full = int(s[0][4])
assert s[0][6] == str(full) and "reduced" not in s[0], s[0]
assert "reduced" in s[1] and 0 < int(s[1][6]) <= 50, s[1]
assert int(s[2][6]) == full and "reduced" not in s[2], s[2]
assert s[3][2] == "8" and s[3][4] == "12", s[3]
w, h, ref = load("fit_ref.png"); _, _, fit = load("fit.png"); _, _, tt = load("turntable.png")
assert differing(ref, fit, 8) <= 0.002 * w * h, "fit to view did not restore the framing"
assert differing(fit, tt, 8) > 0.01 * w * h, "the turntable drag did not turn the view"
PY
grep -q "opened cube.off" interact.err

# ---- the moving mesh of a large model: at once a vertex-clustered one, after
# `simplified` the quadric simplification. Both stay within the budget
# (--reduce-above / 4) and look like the full mesh drawn while moving.
"$GEO" subdivide torus.obj --scheme loop --level 2 -o fine.obj -q
cat > reduced.txt <<'SCRIPT'
view front
press 40 40
move 70 55
stats
screenshot moving_reduced.png
release 70 55
simplified
press 40 40
move 70 55
stats
screenshot moving_simplified.png
release 70 55
SCRIPT
run_view reduced.out reduced.err fine.obj --size 160x120 --reduce-above 8000 --script reduced.txt
sed 's/moving_/full_/' reduced.txt > full.txt
run_view full.out full.err fine.obj --size 160x120 --reduce-above 1000000000 --script full.txt
python3 - <<'PY'
from png import load, differing
s = [l.split() for l in open("reduced.out") if l.startswith("stats")]
full = int(s[0][4])
assert full == 36864, s[0]
for row in s:
    assert "reduced" in row and 1000 <= int(row[6]) <= 2000, row
for name in ("reduced", "simplified"):
    w, h, mine = load("moving_%s.png" % name)
    _, _, full = load("full_%s.png" % name)
    d = differing(mine, full, 24)
    print("moving %s: %d of %d pixels differ from the full mesh's" % (name, d, w * h))
    assert d <= 0.02 * w * h, name
PY
grep -q "clustered in" reduced.err
grep -q "simplified in" reduced.err
# ---- still and moving frames. With --samples 4 the still frame is geo
# render's antialiased image of the same view; a frame drawn mid-drag has one
# sample per pixel (the image --samples 0 gives at that camera); a frame whose
# scene did not change (only the overlay did) reuses the kept still image; the
# timing command counts each kind.
"$GEO" render torus.obj -o ref_aa.png --size 160x120 --view front -q
cat > frames.txt <<'SCRIPT'
view front
screenshot still_aa.png
press 20 20
move 60 40
screenshot moving.png
release 60 40
screenshot after_aa.png
key s                  # the overlay on and off: the scene is not drawn again
key s
timing
SCRIPT
run_view frames.out frames.err torus.obj --size 160x120 --samples 4 --script frames.txt
printf 'view front\npress 20 20\nmove 60 40\nrelease 60 40\nscreenshot after_1.png\n' > frames1.txt
run_view frames1.out frames1.err torus.obj --size 160x120 --script frames1.txt
python3 - <<'PY'
from png import load, differing
w, h, ref_aa = load("ref_aa.png"); _, _, ref = load("ref.png")
_, _, still = load("still_aa.png"); _, _, moving = load("moving.png")
_, _, after_aa = load("after_aa.png"); _, _, after_1 = load("after_1.png")
total = w * h
assert differing(still, ref_aa, 8) <= 0.002 * total, "the antialiased still frame is not geo render's"
assert differing(still, ref, 8) > 40, "--samples 4 did not antialias the still frame"
assert differing(moving, after_1, 8) <= 0.002 * total, "a moving frame is not the one-sample image"
assert differing(moving, after_aa, 8) > 40, "the frame after the drag was not antialiased again"
t = open("frames.out").read().split()
i = t.index("timing")
counts = {t[k]: (int(t[k + 1]), float(t[k + 3]), float(t[k + 5])) for k in range(i + 1, len(t), 6)}
assert set(counts) == {"moving", "still", "reused"}, counts
assert counts["moving"][0] >= 2 and counts["still"][0] >= 2 and counts["reused"][0] >= 2, counts
assert all(n == 0 or (cpu >= 0 and wall > 0) for n, cpu, wall in counts.values()), counts
PY
set +e
"$VIEW" torus.obj --samples x 2> samples.err; rc=$?
set -e
[ $rc -eq 2 ] || { echo "--samples x: exit $rc"; exit 1; }
"$VIEW" --help | grep -q -- "--samples" || { echo "--help does not mention --samples"; exit 1; }

# ---- a corrupt progressive mesh: exit 1 naming the line, with or without a display.
printf 'geopm 1\nvertices 2 base 1 triangles 0\nv 0 0 0 0\nv 1 0 0 1\n' > bad.pm
set +e
env -u DISPLAY -u WAYLAND_DISPLAY "$VIEW" bad.pm > /dev/null 2> badpm.err; rc=$?
set -e
[ $rc -eq 1 ] || { echo "bad .pm: exit $rc"; cat badpm.err; exit 1; }
grep -q "bad.pm:4" badpm.err
echo ok
