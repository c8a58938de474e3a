"""The package calls the same library as the geo command: the same inputs
and options must give the same output bytes."""
import os

import numpy as np
import pytest

from conftest import geo, run_cli, same_bytes, shared_file


@pytest.fixture(scope="module")
def torus_obj(cli, tmp_path_factory):
    p = tmp_path_factory.mktemp("in") / "torus.obj"
    run_cli(cli, "shape", "torus", "--segments", "40", "--rings", "24", "-o", p)
    return p


def simplify_inputs(torus_obj):
    out = [torus_obj]
    bunny = shared_file("models", "bunny-small.obj")
    if bunny:
        out.append(bunny)
    return out


SIMPLIFY_CASES = [
    (["--ratio", "0.25"], dict(ratio=0.25)),
    (["--triangles", "500"], dict(triangles=500)),
    (["--error", "0.002"], dict(error=0.002)),
    (["--ratio", "0.3", "--mode", "halfedge", "--lock-border"], dict(ratio=0.3, mode="halfedge", lock_border=True)),
    (["--ratio", "0.3", "--attribute-weights", "uv=0.5,normal=0.25"],
     dict(ratio=0.3, attribute_weights={"uv": 0.5, "normal": 0.25})),
]


@pytest.mark.parametrize("args,kwargs", SIMPLIFY_CASES, ids=[" ".join(a) for a, _ in SIMPLIFY_CASES])
def test_simplify_matches_cli(cli, tmp, torus_obj, args, kwargs):
    for src in simplify_inputs(torus_obj):
        for ext in ("obj", "ply"):
            want, got = tmp / f"cli.{ext}", tmp / f"py.{ext}"
            run_cli(cli, "simplify", src, "-o", want, *args)
            m = geo.read(src)
            st = geo.simplify(m, **kwargs)
            assert st.triangles_out == m.face_count
            geo.write(m, got)
            assert same_bytes(want, got), f"simplify {args} of {os.path.basename(src)} to .{ext} differs"


@pytest.mark.parametrize("args,kwargs", [
    ([], dict()),
    (["--map", "cylindrical"], dict(map="cylindrical")),
    (["--map", "planar", "--axis", "x"], dict(map="planar", axis=(1, 0, 0))),
    (["--map", "box", "--scale", "2,3", "--offset", "0.5,0"], dict(map="box", scale=(2, 3), offset=(0.5, 0))),
    (["--no-seams"], dict(seams=False)),
])
def test_uv_matches_cli(cli, tmp, torus_obj, args, kwargs):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "uv", torus_obj, "-o", want, *args)
    m = geo.read(torus_obj)
    geo.uv(m, **kwargs)
    geo.write(m, got)
    assert same_bytes(want, got)


TERRAIN_CASES = [
    ("fft", ["--size", "128", "--seed", "7"], dict(size=128, seed=7)),
    ("diamond-square", ["--size", "129", "--seed", "3", "--roughness", "0.8"], dict(size=129, seed=3,
                                                                                    roughness=0.8)),
    ("square-square", ["--size", "64", "--beta", "3"], dict(size=64, beta=3)),
    ("fbm", ["--size", "100", "--octaves", "5", "--frequency", "4", "--tile"],
     dict(size=100, octaves=5, frequency=4, tile=True)),
    ("ridged", ["--size", "64", "--gain", "0.6", "--lacunarity", "3"], dict(size=64, gain=0.6, lacunarity=3)),
]


@pytest.mark.parametrize("method,args,kwargs", TERRAIN_CASES, ids=[c[0] for c in TERRAIN_CASES])
def test_terrain_matches_cli(cli, tmp, method, args, kwargs):
    for ext in ("pfm", "png"):
        want, got = tmp / f"cli.{ext}", tmp / f"py.{ext}"
        run_cli(cli, "terrain", "--method", method, *args, "-o", want)
        field = geo.terrain(method, **kwargs)
        assert field.dtype == np.float32 and field.ndim == 2
        geo.write_heightmap(got, field)
        assert same_bytes(want, got), f"terrain {method} .{ext} differs"


def test_terrain_mesh_matches_cli(cli, tmp):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "terrain", "--method", "diamond-square", "--size", "65", "--seed", "11", "--mesh", want)
    field = geo.terrain("diamond-square", size=65, seed=11)
    norm = geo.normalize(field.copy(), 0.0, 1.0)
    m = geo.heightfield_to_mesh(norm, cell_size=1.0, height_scale=field.shape[1] / 8.0)
    geo.write(m, got)
    assert same_bytes(want, got)


def test_terrain_erosion_matches_cli(cli, tmp):
    want, got = tmp / "cli.pfm", tmp / "py.pfm"
    run_cli(cli, "terrain", "--method", "fft", "--size", "64", "--seed", "5", "--erode", "hydraulic",
            "--iterations", "500", "-o", want)
    field = geo.terrain("fft", size=64, seed=5)
    geo.normalize(field)
    geo.erode_hydraulic(field, droplets=500, seed=5)
    geo.write_heightmap(got, field)
    assert same_bytes(want, got)


@pytest.mark.parametrize("name,args,kwargs", [
    ("teapot.bpt", [], dict()),
    ("teapot.bpt", ["--level", "5", "--uvs", "--quads"], dict(level=5, uvs=True, quads=True)),
    ("teacup.bpt", ["--tolerance", "0.01"], dict(tolerance=0.01)),
    ("teaspoon.bpt", ["--level", "4", "--method", "horner", "--flip", "--no-normals"],
     dict(level=4, method="horner", flip=True, normals=False)),
])
def test_tessellate_matches_cli(cli, tmp, source_dir, name, args, kwargs):
    src = os.path.join(source_dir, "data", name)
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "tessellate", src, "-o", want, *args)
    m = geo.tessellate(geo.read_patches(src), **kwargs)
    assert m.stats.faces == m.face_count
    geo.write(m, got)
    assert same_bytes(want, got)


def polygon_inputs(source_dir):
    out = [os.path.join(source_dir, "data", "gear.json")]
    for name in ("building.json", "dude.json", "eberly-6.json", "bad-hole.json"):
        p = shared_file("polygons", "fixtures", name)
        if p:
            out.append(p)
    return out


@pytest.mark.parametrize("method", ["ear", "cdt"])
def test_triangulate_matches_cli(cli, tmp, source_dir, method):
    for src in polygon_inputs(source_dir):
        want, got = tmp / "cli.obj", tmp / "py.obj"
        r = __import__("subprocess").run([cli, "triangulate", src, "--method", method, "-o", want, "-q"],
                                         capture_output=True, text=True)
        if r.returncode == 4:
            pytest.skip(f"geo triangulate --method {method}: {r.stderr.strip()}")
        assert r.returncode == 0, r.stderr
        rings = geo.read_polygon(src)
        t = geo.triangulate_polygon(rings, method=method)
        geo.write(t.to_mesh(), got)
        assert same_bytes(want, got), f"triangulate {os.path.basename(src)} --method {method} differs"


def test_triangulate_mesh_matches_cli(cli, tmp):
    src = tmp / "box.obj"
    run_cli(cli, "shape", "cylinder", "--segments", "12", "-o", src)
    poly = tmp / "poly.obj"
    # a mesh with polygons: the cylinder's caps as 12-gons
    m = geo.read(src)
    pos = m.positions.copy()
    top = [i for i in range(m.vertex_count) if pos[i, 2] > 0.99 and abs(pos[i, 0]) + abs(pos[i, 1]) > 0.5]
    top.sort(key=lambda i: np.arctan2(pos[i, 1], pos[i, 0]))
    geo.write(geo.Mesh.from_arrays(pos, [top]), poly)
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "triangulate", poly, "-o", want)
    m = geo.read(poly)
    st = geo.triangulate(m)
    assert st.polygons == 1 and st.triangles == 10
    geo.write(m, got)
    assert same_bytes(want, got)


def test_shape_matches_cli(cli, tmp):
    for kind, args, kwargs in (("sphere", ["--segments", "20"], dict(segments=20)),
                               ("box", ["--seams", "--size", "1,2,3"], dict(seams=True, size=(1, 2, 3))),
                               ("icosphere", ["--level", "0"], dict(level=0))):
        want, got = tmp / "cli.ply", tmp / "py.ply"
        run_cli(cli, "shape", kind, *args, "-o", want)
        geo.write(geo.shape(kind, **kwargs), got)
        assert same_bytes(want, got), kind


def test_simplify_levels_and_progressive_match_cli(cli, tmp, torus_obj):
    run_cli(cli, "simplify", torus_obj, "--levels", "0.5,0.2,0.05", "-o", tmp / "cli_%d.obj",
            "--progressive", tmp / "cli.pm")
    # --levels with --progressive builds the progressive mesh from the input, as progressive() does
    levels = geo.simplify_levels(geo.read(torus_obj), [0.5, 0.2, 0.05])
    for i, (m, st) in enumerate(levels):
        assert st.triangles_out == m.face_count
        geo.write(m, tmp / f"py_{i}.obj")
        assert same_bytes(tmp / f"cli_{i}.obj", tmp / f"py_{i}.obj"), f"level {i}"
    pm = geo.progressive(geo.read(torus_obj))
    pm.write(tmp / "py.pm")
    assert same_bytes(tmp / "cli.pm", tmp / "py.pm")
    back = geo.ProgressiveMesh.read(tmp / "py.pm")
    assert back.base_vertices == pm.base_vertices
    assert np.array_equal(back.collapse_to, pm.collapse_to)
    coarse = pm.extract(pm.base_vertices + 10)
    assert coarse.vertex_count >= pm.base_vertices
    assert np.all(pm.collapse_to <= np.arange(pm.vertex_count))
