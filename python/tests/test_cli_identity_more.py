"""Subdivision, PN triangles, BSP order, CSG and fractals: the same bytes as the geo command."""
import subprocess

import pytest

from conftest import geo, run_cli, same_bytes


@pytest.fixture(scope="module")
def inputs(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("in")
    run_cli(cli, "shape", "box", "-o", d / "box.obj")
    run_cli(cli, "shape", "icosphere", "--level", "1", "-o", d / "ico.obj")
    run_cli(cli, "shape", "sphere", "--segments", "16", "--radius", "0.7", "-o", d / "sphere.obj")
    return d


@pytest.mark.parametrize("args,kwargs", [
    (["--level", "2"], dict(level=2)),
    (["--scheme", "loop", "--level", "2", "--limit"], dict(scheme="loop", level=2, limit=True)),
    (["--level", "1", "--backend", "builtin"], dict(level=1, backend="builtin")),
])
def test_subdivide_matches_cli(cli, tmp, inputs, args, kwargs):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    r = subprocess.run([cli, "subdivide", inputs / "box.obj", "-o", want, "-q", *args], capture_output=True,
                       text=True)
    if r.returncode == 4:
        pytest.skip(r.stderr.strip())
    assert r.returncode == 0, r.stderr
    m = geo.subdivide(geo.read(inputs / "box.obj"), **kwargs)
    geo.write(m, got)
    assert same_bytes(want, got)


@pytest.mark.parametrize("args,kwargs", [(["--level", "4"], dict(level=4)),
                                         (["--level", "3", "--linear-normals"], dict(level=3, linear_normals=True))])
def test_pn_matches_cli(cli, tmp, inputs, args, kwargs):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "pn", inputs / "ico.obj", "-o", want, *args)
    geo.write(geo.pn_triangles(geo.read(inputs / "ico.obj"), **kwargs), got)
    assert same_bytes(want, got)


def test_bsp_order_matches_cli(cli, tmp, inputs):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "bsp", inputs / "sphere.obj", "--eye", "3,1.5,0.25", "-o", want)
    m = geo.bsp_order(geo.read(inputs / "sphere.obj"), (3, 1.5, 0.25))
    assert m.stats.fragments >= m.face_count
    geo.write(m, got)
    assert same_bytes(want, got)


@pytest.mark.parametrize("op", ["union", "intersection", "difference"])
def test_csg_matches_cli(cli, tmp, inputs, op):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "csg", op, inputs / "box.obj", inputs / "sphere.obj", "-o", want)
    m = geo.csg(op, geo.read(inputs / "box.obj"), geo.read(inputs / "sphere.obj"))
    assert abs(m.volume() - m.stats.volume_out) < 1e-6 * max(1.0, abs(m.stats.volume_out))
    geo.write(m, got)
    assert same_bytes(want, got)


def test_fractals_match_cli(cli, tmp):
    want, got = tmp / "cli.obj", tmp / "py.obj"
    run_cli(cli, "fractal", "tree", "--seed", "3", "--depth", "4", "-o", want)
    geo.write(geo.fractal_tree(seed=3, depth=4), got)
    assert same_bytes(want, got)
    want, got = tmp / "cli.png", tmp / "py.png"
    run_cli(cli, "fractal", "julia", "--size", "120x80", "-o", want)
    img = geo.escape_fractal(width=120, height=80, julia=True)
    assert img.shape == (80, 120, 3) and img.dtype.name == "uint8"
    geo.write_image(got, img)
    assert same_bytes(want, got)
    k = geo.koch(3, snowflake=True)
    assert k.face_count == 0 and len(k.line_offsets) == 2 and len(k.line_indices) == 3 * 4**3 + 1
