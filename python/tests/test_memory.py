"""The arrays are the library's memory: writes reach the C side, views keep
their mesh alive, in-place calls never leave a view dangling, and repeated
calls do not leak."""
import gc
import os
import weakref

import numpy as np
import pytest

from conftest import geo, rss_kib


def test_writing_positions_changes_what_write_saves(tmp):
    m = geo.shape("box")
    before = tmp / "before.off"
    geo.write(m, before)
    p = m.positions
    assert p.dtype == np.float32 and p.shape == (m.vertex_count, 3) and p.flags.writeable
    p[:, 0] += 10.0
    after = tmp / "after.off"
    geo.write(m, after)
    assert geo.read(after).positions[:, 0].min() >= 9.0
    assert open(before, "rb").read() != open(after, "rb").read()
    # the same memory, not a copy: a second view sees the first one's write
    assert m.positions[0, 0] == p[0, 0]
    assert m.positions.__array_interface__["data"][0] == p.__array_interface__["data"][0]


def test_writing_normals_uvs_colors_reach_the_library(tmp):
    m = geo.shape("sphere", segments=8)
    m.uvs[:] = 0.25
    m.colors = np.ones((m.vertex_count, 4), np.float32) * 0.5
    m.colors[0] = (1, 0, 0, 1)
    path = tmp / "s.ply"
    geo.write(m, path)
    back = geo.read(path)
    assert np.all(back.uvs == 0.25)
    assert back.colors is not None and np.allclose(back.colors[0], (1, 0, 0, 1), atol=1 / 255)


def test_faces_are_read_only_views():
    m = geo.shape("icosphere", level=1)
    f = m.faces
    assert f.shape == (m.face_count, 3) and f.dtype == np.uint32 and not f.flags.writeable
    with pytest.raises(ValueError):
        f[0, 0] = 10**6
    assert np.array_equal(m.offsets, np.arange(m.face_count + 1) * 3)
    assert np.array_equal(m.indices, f.reshape(-1))


def test_polygon_mesh_has_no_triangle_view():
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    m = geo.Mesh.from_arrays(quad, [[0, 1, 2, 3]])
    assert not m.is_triangles
    with pytest.raises(geo.InvalidArgumentError):
        m.faces
    assert list(m.offsets) == [0, 4] and list(m.indices) == [0, 1, 2, 3]


def test_view_outlives_its_mesh():
    m = geo.shape("torus")
    expected = m.positions.copy()
    p = m.positions
    u = m.uvs[10:20]
    handle = weakref.ref(m._h)
    del m
    gc.collect()
    assert handle() is not None, "the view must keep the mesh's memory"
    assert np.array_equal(p, expected)
    p[:] = 1.0  # still writable memory of the (unreachable) mesh
    assert u.shape == (10, 2)
    del p, u
    gc.collect()
    assert handle() is None, "the memory is freed with the last view"


def test_in_place_call_detaches_live_views():
    m = geo.shape("sphere")
    p = m.positions
    before = p.copy()
    geo.simplify(m, ratio=0.2)
    # the old view still reads the old, valid memory; the mesh moved on
    assert np.array_equal(p, before)
    assert m.vertex_count < before.shape[0]
    assert m.positions.shape == (m.vertex_count, 3)


def test_in_place_without_views_works_in_place():
    m = geo.shape("sphere")
    h = m._h
    geo.simplify(m, ratio=0.5)
    assert m._h is h


def test_from_arrays_round_trip(tmp):
    src = geo.shape("cylinder", seams=True)
    m = geo.Mesh.from_arrays(src.positions, src.faces, normals=src.normals, uvs=src.uvs)
    a, b = tmp / "a.obj", tmp / "b.obj"
    geo.write(src, a)
    geo.write(m, b)
    assert open(a, "rb").read() == open(b, "rb").read()
    # copied in: the source's arrays are not shared
    m.positions[0] = 5
    assert src.positions[0, 0] != 5


def test_from_arrays_csr_and_lists():
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], np.float32)
    a = geo.Mesh.from_arrays(pos, [[0, 1, 2, 3], [1, 4, 2]])
    b = geo.Mesh.from_arrays(pos, offsets=[0, 4, 7], indices=[0, 1, 2, 3, 1, 4, 2])
    assert list(a.offsets) == list(b.offsets) == [0, 4, 7]
    assert list(a.indices) == list(b.indices)
    assert a.triangle_count == 3


def _cycle(pos, faces):
    m = geo.Mesh.from_arrays(pos, faces)
    geo.simplify(m, ratio=0.5)
    return m.face_count


def test_create_simplify_destroy_cycles_keep_rss_flat():
    if os.environ.get("GEO_TEST_SANITIZE") in ("1", "ON", "TRUE"):
        # AddressSanitizer's quarantine holds up to 256 MiB of freed blocks,
        # so RSS tells nothing of leaks there (its own leak check does)
        pytest.skip("RSS under AddressSanitizer")
    src = geo.shape("sphere", segments=12)
    pos, faces = src.positions.copy(), src.faces.copy()
    for _ in range(500):  # warm up the allocator and numpy's caches
        _cycle(pos, faces)
    gc.collect()
    start = rss_kib()
    for i in range(10_000):
        assert _cycle(pos, faces) > 0
        if i == 4_999:
            middle = rss_kib()
    gc.collect()
    end = rss_kib()
    growth = end - start
    print(f"RSS {start} KiB -> {middle} KiB (5,000) -> {end} KiB (10,000): growth {growth} KiB")
    # a leak of one mesh per cycle (~12 KiB here) would grow by ~120 MB
    bound = 1024
    assert growth < bound, f"RSS grew by {growth} KiB over 10,000 cycles"
    assert end - middle < bound / 2


def test_materials_and_groups(tmp):
    (tmp / "m.mtl").write_text("newmtl red\nKd 1 0 0\nmap_Kd red.png\nnewmtl blue\nKd 0 0 1\n")
    (tmp / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                               "g first\nusemtl red\nf 1 2 3\ng second\nusemtl blue\nf 2 4 3\n")
    m = geo.read(tmp / "m.obj")
    names = [d["name"] for d in m.materials]
    assert names == ["red", "blue"]
    assert m.materials[0]["diffuse"] == (1.0, 0.0, 0.0) and m.materials[0]["map_diffuse"] == "red.png"
    assert list(m.face_materials) == [0, 1]
    assert [g[0] for g in m.groups] == ["first", "second"]
    assert geo.shape("box").face_materials is None
