#!/bin/bash
# geo render end to end: a PNG of the requested size, turntable frames,
# exit 4 (not a crash) when no GL library loads, usage / data / I/O errors
# with their exit codes and no partial output.
set -euo pipefail
: "${GEO:?}" "${GEO_TEST_TMP:?}"
dir=$GEO_TEST_TMP/cli_render
rm -rf "$dir" && mkdir -p "$dir"

"$GEO" shape torus -o "$dir/torus.obj" -q

set +e
"$GEO" render "$dir/torus.obj" -o "$dir/probe.png" --size 8x8 -q 2>"$dir/probe.err"; rc=$?
set -e
if [ $rc -eq 4 ]; then
    if grep -q "built without the renderer" "$dir/probe.err"; then
        echo "skip: geo built without the renderer"; exit 77
    fi
    echo "skip: no GL backend: $(cat "$dir/probe.err")"; exit 77
fi
[ $rc -eq 0 ] || { echo "probe render failed: exit $rc"; cat "$dir/probe.err"; exit 1; }

# Size and JSON figures; the PNG header holds the size.
"$GEO" render "$dir/torus.obj" -o "$dir/torus.png" --size 96x64 --view front --shading flat --wireframe \
    --background 1,1,1 --json -q > "$dir/stats.json"
python3 - "$dir/stats.json" "$dir/torus.png" <<'PY'
import json, struct, sys
s = json.load(open(sys.argv[1]))
assert s["width"] == 96 and s["height"] == 64 and s["frames"] == 1, s
assert s["triangles"] == 2304, s
assert s["backend"] in ("egl", "osmesa"), s
png = open(sys.argv[2], "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", png[16:24])
assert (w, h) == (96, 64), (w, h)
PY

# Grid and axes change the picture (the model's pixels aside, checked in test_render).
"$GEO" render "$dir/torus.obj" -o "$dir/plain.png" --size 64x64 -q
"$GEO" render "$dir/torus.obj" -o "$dir/grid.png" --size 64x64 --grid --axes -q
! cmp -s "$dir/plain.png" "$dir/grid.png"

# geo demo renders every model it wrote onto a contact sheet: one tile per
# model with faces, in a square-ish grid of 160 px tiles with 4 px gaps.
# (Exit 3: an input such as libcgal-demo's bunny is not on this machine; the rest is still drawn.)
"$GEO" demo -o "$dir/demo" > "$dir/demo.log" || [ $? -eq 3 ]
grep -q "gallery.png: contact sheet of the [0-9]* models" "$dir/demo.log"
python3 - "$dir/demo" <<'PY'
import math, os, re, struct, sys
d = sys.argv[1]
log = open(os.path.join(os.path.dirname(d), "demo.log")).read()
tiles = int(re.search(r"contact sheet of the (\d+) models", log).group(1))
models = [f for f in os.listdir(d) if f.rsplit(".", 1)[-1] in ("obj", "off", "ply", "stl")]
assert 0 < tiles <= len(models), (tiles, len(models))
png = open(os.path.join(d, "gallery.png"), "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n"
w, h = struct.unpack(">II", png[16:24])
cols = math.ceil(math.sqrt(len(models)))
rows = math.ceil(tiles / cols)
assert (w, h) == (4 + cols * 164, 4 + rows * 176), (w, h, cols, rows)
PY

# geo convert --optimize-order keeps the surface (counts, area) and refuses polygons.
"$GEO" convert "$dir/torus.obj" "$dir/torus_ordered.ply" --optimize-order -q
"$GEO" info "$dir/torus.obj" --json > "$dir/info_a.json"
"$GEO" info "$dir/torus_ordered.ply" --json > "$dir/info_b.json"
python3 - "$dir/info_a.json" "$dir/info_b.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for k in ("vertices", "faces"):
    assert a[k] == b[k], (k, a[k], b[k])
assert abs(a["area"] - b["area"]) <= 1e-5 * a["area"], (a["area"], b["area"])
PY
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n' > "$dir/quad.obj"
set +e
"$GEO" convert "$dir/quad.obj" "$dir/quad_ordered.obj" --optimize-order 2>/dev/null; rc=$?
set -e
[ $rc -ne 0 ] && [ ! -e "$dir/quad_ordered.obj" ] || { echo "polygons with --optimize-order: exit $rc"; exit 1; }

# Both backends by name, when they work here.
for b in egl osmesa; do
    set +e
    "$GEO" render "$dir/torus.obj" -o "$dir/torus_$b.png" --size 48x48 --backend $b -q 2>/dev/null; rc=$?
    set -e
    [ $rc -eq 0 ] || [ $rc -eq 4 ] || { echo "--backend $b: exit $rc"; exit 1; }
done
if [ -f "$dir/torus_egl.png" ] && [ -f "$dir/torus_osmesa.png" ]; then
    cmp -s "$dir/torus_egl.png" "$dir/torus_osmesa.png" || { echo "EGL and OSMesa images differ"; exit 1; }
fi

# Turntable: N numbered frames, all different, the same bytes on a second run.
"$GEO" render "$dir/torus.obj" -o "$dir/spin.png" --size 32x32 --turntable 4 -q
for i in 000 001 002 003; do [ -s "$dir/spin_$i.png" ] || { echo "missing frame $i"; exit 1; }; done
[ ! -e "$dir/spin_004.png" ] && [ ! -e "$dir/spin.png" ]
! cmp -s "$dir/spin_000.png" "$dir/spin_001.png"
cp "$dir/spin_002.png" "$dir/first.png"
"$GEO" render "$dir/torus.obj" -o "$dir/spin.png" --size 32x32 --turntable 4 -q
cmp "$dir/spin_002.png" "$dir/first.png"

# No GL library can be loaded: exit 4 with a message naming the backends.
set +e
GEO_RENDER_LIBEGL=/nonexistent/libEGL.so.1 GEO_RENDER_LIBOSMESA=/nonexistent/libOSMesa.so.8 \
    "$GEO" render "$dir/torus.obj" -o "$dir/none.png" 2>"$dir/none.err"; rc=$?
[ $rc -eq 4 ] || { echo "no backend: exit $rc"; exit 1; }
grep -q "no GL backend" "$dir/none.err" && grep -q "OSMesa" "$dir/none.err"
[ ! -e "$dir/none.png" ]
GEO_RENDER_LIBEGL=/nonexistent/libEGL.so.1 "$GEO" render "$dir/torus.obj" -o "$dir/none.png" --backend egl \
    2>/dev/null; rc=$?
[ $rc -eq 4 ] || { echo "forced EGL unavailable: exit $rc"; exit 1; }
# A library that loads but is not a GL backend.
GEO_RENDER_LIBEGL=libz.so.1 GEO_RENDER_LIBOSMESA=libz.so.1 "$GEO" render "$dir/torus.obj" -o "$dir/none.png" \
    2>/dev/null; rc=$?
[ $rc -eq 4 ] || { echo "non-GL library: exit $rc"; exit 1; }
[ ! -e "$dir/none.png" ]

# Usage errors: exit 2.
for args in "--size 0x10" "--size 10" "--size 10x10x" "--view diagonal" "--shading toon" "--fov 0" \
            "--camera 1,2,3" "--camera 0,0,1,0,0,1,0,1,0" "--background 2,0,0" "--backend vulkan" \
            "--turntable 0" "--samples 100"; do
    # shellcheck disable=SC2086
    "$GEO" render "$dir/torus.obj" -o "$dir/bad.png" $args 2>/dev/null; rc=$?
    [ $rc -eq 2 ] || { echo "'$args': exit $rc"; exit 1; }
done
"$GEO" render "$dir/torus.obj" 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "missing -o: exit $rc"; exit 1; }

# Bad data: exit 1; missing input and unwritable output: exit 3.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n' > "$dir/badindex.obj"
"$GEO" render "$dir/badindex.obj" -o "$dir/bad.png" 2>/dev/null; rc=$?
[ $rc -eq 1 ] || { echo "bad index: exit $rc"; exit 1; }
printf 'v 0 0 0\nv 1 0 0\nl 1 2\n' > "$dir/nofaces.obj"
"$GEO" render "$dir/nofaces.obj" -o "$dir/bad.png" 2>/dev/null; rc=$?
[ $rc -eq 1 ] || { echo "no faces: exit $rc"; exit 1; }
# the framebuffer's size comes from the options alone: a usage error, before the mesh is read
"$GEO" render "$dir/torus.obj" -o "$dir/bad.png" --size 16384x16384 2>/dev/null; rc=$?
[ $rc -eq 2 ] || { echo "oversized image: exit $rc"; exit 1; }
"$GEO" render "$dir/missing.obj" -o "$dir/bad.png" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "missing input: exit $rc"; exit 1; }
"$GEO" render "$dir/torus.obj" -o "$dir/no/such/dir/out.png" 2>/dev/null; rc=$?
[ $rc -eq 3 ] || { echo "unwritable output: exit $rc"; exit 1; }
set -e
[ ! -e "$dir/bad.png" ]
ls "$dir" | grep -v -q '\.tmp' # no temp files left behind
! ls -a "$dir" | grep -q 'tmp\.'
echo ok
