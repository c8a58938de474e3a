"""Bad input raises a geo.Error subclass with the library's message and never crashes."""
import numpy as np
import pytest

from conftest import geo

TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)


def test_hierarchy():
    assert issubclass(geo.IOError, geo.Error) and issubclass(geo.IOError, OSError)
    assert issubclass(geo.InvalidDataError, ValueError) and issubclass(geo.InvalidArgumentError, ValueError)
    assert issubclass(geo.UnsupportedError, NotImplementedError)
    assert issubclass(geo.OutOfMemoryError, MemoryError)
    for cls in (geo.LimitError, geo.UnsupportedError, geo.OutOfMemoryError):
        assert issubclass(cls, geo.Error)


def test_missing_file_is_an_os_error():
    with pytest.raises(OSError) as e:
        geo.read("/nonexistent/dir/mesh.obj")
    assert isinstance(e.value, geo.IOError) and "/nonexistent/dir/mesh.obj" in str(e.value)


def test_parse_error_names_file_and_line(tmp):
    p = tmp / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(geo.InvalidDataError) as e:
        geo.read(p)
    assert f"{p}:4:" in str(e.value), str(e.value)
    assert e.value.status == 2 and e.value.status_name == "invalid-data"


def test_unknown_names_list_the_valid_ones():
    with pytest.raises(geo.InvalidArgumentError, match="collapse"):
        geo.simplify(geo.shape("box"), mode="nope")
    with pytest.raises(geo.InvalidArgumentError, match="sphere"):
        geo.shape("blob")


def test_unknown_extension(tmp):
    p = tmp / "x.unknown-extension"
    p.write_text("v 0 0 0\n")
    with pytest.raises((geo.InvalidArgumentError, geo.UnsupportedError)) as e:
        geo.read(p)
    assert "unknown-extension" in str(e.value)


@pytest.mark.parametrize("positions", [
    TRI.astype(np.float64),                      # wrong dtype
    TRI.astype(np.int32),
    np.asfortranarray(np.zeros((3, 3), np.float32)) [:, ::-1],  # non-contiguous
    np.zeros((3, 3, 1), np.float32),             # wrong shape
    np.zeros((3, 2), np.float32),
    np.zeros(9, np.float32),
    [["a", "b", "c"]],
])
def test_from_arrays_rejects_bad_positions(positions):
    with pytest.raises(geo.InvalidArgumentError):
        geo.Mesh.from_arrays(positions, [[0, 1, 2]])


def test_from_arrays_rejects_non_contiguous_view():
    big = np.zeros((6, 3), np.float32)
    with pytest.raises(geo.InvalidArgumentError, match="contiguous"):
        geo.Mesh.from_arrays(big[::2], [[0, 1, 2]])


def test_from_arrays_accepts_read_only_input():
    """from_arrays copies, so a read-only source is fine; calls that write into an array refuse one."""
    ro = TRI.copy()
    ro.flags.writeable = False
    m = geo.Mesh.from_arrays(ro, [[0, 1, 2]])
    assert m.vertex_count == 3
    out = np.zeros((4, 4), np.float32)
    out.flags.writeable = False
    with pytest.raises(geo.InvalidArgumentError, match="read-only"):
        geo.fbm_grid(4, 4, out=out)
    with pytest.raises(geo.InvalidArgumentError, match="read-only"):
        geo.erode_thermal(out)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_from_arrays_rejects_non_finite(bad):
    p = TRI.copy()
    p[1, 2] = bad
    with pytest.raises(geo.InvalidDataError) as e:
        geo.Mesh.from_arrays(p, [[0, 1, 2]])
    assert "vertex 1" in str(e.value) or "1" in str(e.value)


def test_nan_written_through_a_view_is_caught_by_the_algorithms():
    m = geo.shape("sphere")
    m.positions[5, 0] = np.nan
    for call in (lambda: geo.simplify(m, ratio=0.5), lambda: geo.uv(m), lambda: geo.compare(m, m, samples=100)):
        with pytest.raises(geo.InvalidDataError):
            call()


@pytest.mark.parametrize("faces", [[[0, 1, 3]], [[0, 1, -1]], [[0, 1, 2**32]], [[0, 1]], [[0.5, 1, 2]],
                                   np.array([[0, 1, 2]], np.float32), np.array([[True, False, True]])])
def test_from_arrays_rejects_bad_faces(faces):
    with pytest.raises((geo.InvalidDataError, geo.InvalidArgumentError)):
        geo.Mesh.from_arrays(TRI, faces)


def test_out_of_range_index_has_the_library_message():
    # geo_mesh_add_faces calls an index past the vertices a bad argument
    with pytest.raises(geo.InvalidArgumentError) as e:
        geo.Mesh.from_arrays(TRI, [[0, 1, 7]])
    assert "7" in str(e.value) and "3" in str(e.value), str(e.value)


def test_bad_csr():
    for off, idx in (([0, 4], [0, 1, 2]), ([1, 3], [0, 1, 2]), ([0, 3, 2], [0, 1, 2]), ([], [])):
        with pytest.raises(geo.InvalidDataError):
            geo.Mesh.from_arrays(TRI, offsets=off, indices=idx)
    with pytest.raises(geo.InvalidArgumentError):
        geo.Mesh.from_arrays(TRI, offsets=[0, 3])


def test_empty_inputs():
    empty = geo.Mesh.from_arrays(np.zeros((0, 3), np.float32))
    assert empty.vertex_count == 0 and empty.positions.shape == (0, 3) and empty.faces.shape == (0, 3)
    for call in (lambda: geo.simplify(empty, ratio=0.5), lambda: geo.compare(empty, empty, samples=10),
                 lambda: geo.uv(empty), lambda: geo.validate(empty), lambda: geo.weld(empty),
                 lambda: geo.compute_normals(empty), lambda: geo.info(empty)):
        try:
            call()
        except geo.Error:
            pass
    with pytest.raises(geo.InvalidArgumentError):
        geo.triangulate_polygon([])
    with pytest.raises(geo.InvalidArgumentError):
        geo.triangulate_polygon([np.zeros((0,))])
    with pytest.raises(geo.InvalidArgumentError):
        geo.PatchSet.from_array(np.zeros((0, 16, 3)))


def test_huge_sizes_are_refused_before_allocating():
    # a (2^32, 3) array that takes no memory: every row is the same
    huge = np.broadcast_to(np.zeros(3, np.float32), (2**32, 3))
    with pytest.raises(geo.LimitError):
        geo.Mesh.from_arrays(huge)
    with pytest.raises(geo.LimitError):
        geo.terrain("fft", size=65536)
    with pytest.raises(geo.LimitError):
        geo.fbm_grid(1 << 20, 1 << 20)
    with pytest.raises(geo.LimitError):
        geo.shape("sphere", segments=1 << 21)
    with pytest.raises(geo.LimitError):
        geo.tessellate(geo.PatchSet.example(), level=1 << 20)
    with pytest.raises((geo.InvalidArgumentError, geo.LimitError)):
        geo.terrain("fft", size=2**33)


def test_bad_option_values():
    m = geo.shape("box")
    for kwargs in (dict(ratio=0), dict(ratio=1.5), dict(ratio=float("nan")), dict(triangles=0), dict(error=-1),
                   dict(attribute_weights={"uvs": 1}), dict(attribute_weights=(1, 2)),
                   dict(attribute_weights={"uv": -1})):
        with pytest.raises(geo.InvalidArgumentError):
            geo.simplify(m, **kwargs)
    with pytest.raises(geo.InvalidArgumentError):
        geo.transform(m, np.eye(3))
    with pytest.raises(geo.InvalidArgumentError):
        geo.uv(m, axis=(0, 0))
    with pytest.raises(geo.InvalidArgumentError):
        geo.simplify("not a mesh")
    with pytest.raises(geo.InvalidArgumentError):
        geo.terrain("diamond-square", size=100, strict_size=True)


def test_bad_bytes_and_polygons(tmp):
    for fmt in ("obj", "off", "ply", "stl"):
        with pytest.raises(geo.Error):
            geo.read_bytes(b"\x00garbage\xff" * 10, format=fmt)
    p = tmp / "bad.json"
    p.write_text("[[[0, 0], [1, 0], [nan, 1]]]")
    with pytest.raises(geo.InvalidDataError) as e:
        geo.read_polygon(p)
    assert str(p) in str(e.value)
    with pytest.raises(geo.InvalidDataError):
        geo.triangulate_polygon([[[0, 0], [1, 0], [np.nan, 1]]])


def test_seeded_random_arrays_never_crash():
    """Random shapes, dtypes and values into from_arrays, simplify and friends: a result or a geo.Error."""
    rng = np.random.default_rng(20261225)
    outcomes = {"ok": 0, "error": 0}
    dtypes = [np.float32, np.float32, np.float32, np.float64, np.int64, np.uint32, np.int8]
    for i in range(400):
        n = int(rng.integers(0, 40))
        width = int(rng.choice([3, 3, 3, 2, 4]))
        dt = dtypes[int(rng.integers(len(dtypes)))]
        pos = (rng.normal(size=(n, width)) * 10).astype(dt)
        if n and rng.random() < 0.2:
            pos.flat[int(rng.integers(pos.size))] = rng.choice([np.nan, np.inf, 1e38]) if pos.dtype.kind == "f" \
                else 0
        f = int(rng.integers(0, 60))
        k = int(rng.choice([3, 3, 3, 4, 2, 5]))
        faces = rng.integers(-2 if rng.random() < 0.1 else 0, max(n, 1) + (2 if rng.random() < 0.2 else 0),
                             size=(f, k))
        if rng.random() < 0.3:
            faces = faces.astype(np.uint32) if faces.size and faces.min() >= 0 else faces
        try:
            m = geo.Mesh.from_arrays(pos, faces)
            geo.validate(m)
            geo.simplify(m, ratio=float(rng.uniform(0.05, 1.0)))
            m2 = m.copy()
            geo.weld(m2, epsilon=float(rng.uniform(0, 1)))
            geo.compute_normals(m2, crease_angle=float(rng.uniform(0, 90)))
            geo.uv(m2, map=str(rng.choice(["planar", "cylindrical", "spherical", "box"])))
            geo.compare(m, m2, samples=200, seed=i)
            outcomes["ok"] += 1
        except geo.Error:
            outcomes["error"] += 1
    assert outcomes["ok"] > 20 and outcomes["error"] > 20, outcomes


def test_random_polygons_never_crash():
    rng = np.random.default_rng(7)
    for i in range(300):
        rings = [rng.normal(size=(int(rng.integers(0, 12)), 2)) * 5 for _ in range(int(rng.integers(1, 4)))]
        if rng.random() < 0.1 and len(rings[0]):
            rings[0][0, 0] = np.inf
        try:
            t = geo.triangulate_polygon(rings, method=str(rng.choice(["ear", "fan", "vector", "cdt"])))
            assert t.triangles.size == 0 or t.triangles.max() < t.points.shape[0]
        except geo.Error:
            pass


def test_random_bytes_into_readers_never_crash():
    rng = np.random.default_rng(99)
    seed_obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n"
    for i in range(300):
        data = bytearray(seed_obj * int(rng.integers(1, 4)))
        for _ in range(int(rng.integers(1, 8))):
            data[int(rng.integers(len(data)))] = int(rng.integers(256))
        try:
            geo.read_bytes(bytes(data), format=str(rng.choice(["obj", "off", "ply", "stl"])))
        except geo.Error:
            pass


def test_random_generator_options_never_crash():
    rng = np.random.default_rng(31)
    methods = ["fft", "diamond-square", "square-square", "midpoint", "perlin", "simplex", "fbm", "ridged",
               "turbulence"]
    for i in range(150):
        kwargs = dict(size=int(rng.integers(0, 80)), seed=int(rng.integers(0, 2**32)),
                      beta=float(rng.choice([0, rng.uniform(-1, 9)])), roughness=float(rng.choice([0, rng.uniform(-1, 3)])),
                      frequency=float(rng.choice([0, rng.uniform(-2, 50)])), octaves=int(rng.integers(0, 30)),
                      lacunarity=float(rng.choice([0, rng.uniform(-1, 20)])), gain=float(rng.choice([0, rng.uniform(-1, 2)])),
                      tile=bool(rng.random() < 0.5))
        try:
            f = geo.terrain(str(rng.choice(methods)), **kwargs)
            assert f.ndim == 2 and f.dtype == np.float32
        except geo.Error:
            pass
    for i in range(100):
        control = rng.normal(size=(int(rng.integers(1, 4)), 4, 4, 3))
        ps = geo.PatchSet.from_array(control)
        ps.control[0, 0, 0, 0] = rng.choice([np.nan, np.inf, 1e300, 0.0])  # written through the shared view
        try:
            geo.tessellate(ps, level=int(rng.integers(1, 12)), tolerance=float(rng.choice([0, 0.01])))
        except geo.Error:
            pass
