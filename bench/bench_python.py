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


def cpu_medians(fn_c, fn_geo, setup, repeats, inner):
    """Medians over `repeats` of the CPU seconds per call of fn_c(state) and
    fn_geo(state), states from setup() (untimed). The two alternate within
    each repeat, so a change in the machine's load falls on both alike."""
    samples = ([], [])
    for _ in range(repeats):
        for k, fn in enumerate((fn_c, fn_geo)):
            states = [setup() for _ in range(inner)]
            t0 = time.process_time()
            for s in states:
                fn(s)
            samples[k].append((time.process_time() - t0) / inner)
    return statistics.median(samples[0]), statistics.median(samples[1])


def raw_simplify(ratio):
    o = L.lib.geo_lod_options_default()
    o.target_ratio = ratio
    st = L.LodStats()

    def call(m):
        if L.lib.geo_lod_simplify(m._ptr, ctypes.byref(o), ctypes.byref(st)):
            raise RuntimeError(L.lib.geo_last_error().decode())
    return call


def row(name, c, py):
    print(f"| {name:<38} | {c * 1e6:>11.2f} | {py * 1e6:>11.2f} | {(py - c) * 1e6:>+10.2f} | "
          f"{100 * (py - c) / c:>+7.1f}% |")


def header(title):
    print(f"\n{title}\n")
    print(f"| {'call':<38} | {'C call (us)':>11} | {'geo (us)':>11} | {'overhead':>10} | {'':>8} |")
    print(f"|{'-' * 40}|{'-' * 13}|{'-' * 13}|{'-' * 12}|{'-' * 10}|")


def main():
    box = geo.shape("box")
    header(f"Per call, a {box.face_count}-triangle box (medians of 15 x 2,000 calls)")
    row("area", *cpu_medians(lambda m: L.lib.geo_mesh_area(m._ptr), lambda m: m.area(), lambda: box, 15, 2000))
    rep = L.MeshReport()
    row("validate", *cpu_medians(lambda m: L.lib.geo_mesh_validate(m._ptr, ctypes.byref(rep)), geo.validate,
                                 lambda: box, 15, 2000))
    row("positions (struct field / n x 3 view)", *cpu_medians(lambda m: m._s.positions, lambda m: m.positions,
                                                              lambda: box, 15, 2000))
    row("simplify ratio 0.5", *cpu_medians(raw_simplify(0.5), lambda m: geo.simplify(m, ratio=0.5), box.copy, 15,
                                           2000))

    path = sys.argv[1] if len(sys.argv) > 1 else None
    if not path:
        for d in (os.environ.get("GEO_SHARED_DATA"), os.path.join(HERE, "..", "..", "shared", "data"),
                  os.path.join(HERE, "..", "..", "..", "shared", "data")):
            if d and os.path.exists(os.path.join(d, "models", "stanford-bunny.obj")):
                path = os.path.join(d, "models", "stanford-bunny.obj")
                break
    mesh = geo.read(path) if path else geo.shape("torus", segments=280, rings=126)
    name = os.path.basename(path) if path else "torus"
    header(f"simplify {name} ({mesh.face_count:,} triangles) to 10% (medians of 9 runs each)")
    row("simplify ratio 0.1", *cpu_medians(raw_simplify(0.1), lambda m: geo.simplify(m, ratio=0.1), mesh.copy, 9,
                                           1))


if __name__ == "__main__":
    main()
