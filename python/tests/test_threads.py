"""ctypes releases the GIL during foreign calls: two threads simplifying at
once get the same results as serial runs (and really overlap)."""
import threading

import numpy as np

from conftest import geo, shared_file


def _input():
    p = shared_file("models", "bunny-small.obj")
    return geo.read(p) if p else geo.shape("torus", segments=160, rings=80)


def _run(src, ratio):
    m = src.copy()
    st = geo.simplify(m, ratio=ratio)
    return m.positions.copy(), m.faces.copy(), st.triangles_out, st.error


def test_two_threads_simplify_like_serial():
    src = _input()
    ratios = (0.1, 0.3)
    serial = [_run(src, r) for r in ratios]
    for _ in range(3):
        results = [None, None]
        barrier = threading.Barrier(2)

        def work(i):
            barrier.wait()
            results[i] = _run(src, ratios[i])

        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for want, got in zip(serial, results):
            assert np.array_equal(want[0], got[0]) and np.array_equal(want[1], got[1])
            assert want[2:] == got[2:]


def test_gil_is_released_during_a_call():
    """While one thread is inside a long simplify, the other keeps running Python."""
    src = geo.shape("torus", segments=400, rings=200)
    done = threading.Event()
    ticks = [0]

    def count():
        while not done.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        m = src.copy()
        before = ticks[0]
        geo.simplify(m, ratio=0.05)
        during = ticks[0] - before
    finally:
        done.set()
        t.join()
    assert during > 1000, f"the counting thread ran only {during} times during simplify"


def test_errors_are_per_thread():
    errs = [None, None]

    def bad(i):
        try:
            geo.read(f"/nonexistent/thread{i}.obj")
        except geo.IOError as e:
            errs[i] = str(e)

    threads = [threading.Thread(target=bad, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert "thread0" in errs[0] and "thread1" in errs[1]
