#!/usr/bin/env python3
"""bench/bench_python.py: what the Python package adds to the C calls it wraps.

  GEO_LIBRARY=build/libgeo/libgeo.so.0 /usr/bin/python3 bench/bench_python.py [MESH]

(Not run by bench/run, which builds the C benchmarks; it needs numpy.) Both
columns are CPU time of this process (time.process_time), medians over
repeats. "C call" is the library function called through ctypes with its
arguments already built (the foreign call itself, ~1 us); "geo" is the
package's function with its checks, options structs and stats objects. A
mesh simplified in place is copied before each call, outside the timing.

Tables: per-call overhead on a small mesh (a 12-triangle box), and the
simplification of MESH (default: the Stanford bunny from ../shared/data, else
a 70k-triangle torus) to 10% of its triangles.
"""
import ctypes
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import geo  # noqa: E402
from geo import _lib as L  # noqa: E402


def cpu_median(fn, setup, repeats, inner):
    """Median over `repeats` of the CPU seconds per call of fn(state), state from setup() (untimed)."""
    samples = []
    for _ in range(repeats):
        states = [setup() for _ in range(inner)]
        t0 = time.process_time()
        for s in states:
            fn(s)
        samples.append((time.process_time() - t0) / inner)
    return statistics.median(samples)


def raw_simplify(ratio):
    o = L.lib.geo_lod_options_default()
    o.target_ratio = ratio
    st = L.LodStats()

    def call(m):
        if L.lib.geo_lod_simplify(m._ptr, ctypes.byref(o), ctypes.byref(st)):
            raise RuntimeError(L.lib.geo_last_error().decode())
    return call


def row(name, c, py):
    print(f"| {name:<34} | {c * 1e6:>11.2f} | {py * 1e6:>11.2f} | {(py - c) * 1e6:>+10.2f} | "
          f"{100 * (py - c) / c:>+7.1f}% |")


def header(title):
    print(f"\n{title}\n")
    print(f"| {'call':<34} | {'C call (us)':>11} | {'geo (us)':>11} | {'overhead':>10} | {'':>8} |")
    print(f"|{'-' * 36}|{'-' * 13}|{'-' * 13}|{'-' * 12}|{'-' * 10}|")


def main():
    box = geo.shape("box")
    header(f"Per call, a {box.face_count}-triangle box (medians of 15 x 2,000 calls)")
    row("area", cpu_median(lambda m: L.lib.geo_mesh_area(m._ptr), lambda: box, 15, 2000),
        cpu_median(lambda m: m.area(), lambda: box, 15, 2000))
    rep = L.MeshReport()
    row("validate", cpu_median(lambda m: L.lib.geo_mesh_validate(m._ptr, ctypes.byref(rep)), lambda: box, 15, 2000),
        cpu_median(geo.validate, lambda: box, 15, 2000))
    row("positions view (n x 3 array)", cpu_median(lambda m: m._s.positions, lambda: box, 15, 2000),
        cpu_median(lambda m: m.positions, lambda: box, 15, 2000))
    row("simplify ratio 0.5", cpu_median(raw_simplify(0.5), box.copy, 15, 2000),
        cpu_median(lambda m: geo.simplify(m, ratio=0.5), box.copy, 15, 2000))

    path = sys.argv[1] if len(sys.argv) > 1 else None
    if not path:
        for d in (os.environ.get("GEO_SHARED_DATA"), os.path.join(HERE, "..", "..", "shared", "data"),
                  os.path.join(HERE, "..", "..", "..", "shared", "data")):
            if d and os.path.exists(os.path.join(d, "models", "stanford-bunny.obj")):
                path = os.path.join(d, "models", "stanford-bunny.obj")
                break
    mesh = geo.read(path) if path else geo.shape("torus", segments=280, rings=126)
    name = os.path.basename(path) if path else "torus"
    header(f"simplify {name} ({mesh.face_count:,} triangles) to 10% (medians of 7 runs)")
    c = cpu_median(raw_simplify(0.1), mesh.copy, 7, 1)
    py = cpu_median(lambda m: geo.simplify(m, ratio=0.1), mesh.copy, 7, 1)
    row("simplify ratio 0.1", c, py)


if __name__ == "__main__":
    main()
