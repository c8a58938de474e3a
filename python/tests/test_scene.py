"""glTF scenes: the node tree, primitives and materials as read, and
flattening, which gives what geo.read gives (and geo convert writes)."""
import os

import numpy as np
import pytest

from conftest import geo, run_cli, same_bytes

MODELS = os.environ.get("ASSIMP_MODELS", "/usr/share/assimp/models")


def _scene_or_skip(path):
    try:
        return geo.read_scene(path)
    except geo.UnsupportedError as e:
        pytest.skip(str(e))


def test_written_glb_reads_back_as_a_scene(tmp):
    m = geo.shape("torus", segments=24, rings=12)
    try:
        geo.write(m, tmp / "t.glb")
    except geo.UnsupportedError as e:
        pytest.skip(str(e))  # a build without glTF
    s = _scene_or_skip(tmp / "t.glb")
    assert len(s.nodes) >= 1 and len(s.meshes) == 1
    prim = s.meshes[0]["primitives"][0]
    assert prim["mode"] == "triangles" and prim["mesh"].face_count == m.face_count
    assert np.allclose(s.nodes[0]["matrix"], np.eye(4))
    flat = s.flatten()
    assert np.array_equal(flat.positions, geo.read(tmp / "t.glb").positions)


def test_textured_scene_matches_convert(cli, tmp):
    src = os.path.join(MODELS, "glTF2", "BoxTextured-glTF", "BoxTextured.gltf")
    if not os.path.exists(src):
        pytest.skip(f"{src} not found (Debian assimp-testmodels)")
    s = _scene_or_skip(src)
    assert s.images and (s.images[0]["uri"] or s.images[0]["data"])
    assert s.textures and s.materials and s.materials[0]["base_color_texture"]["texture"] == 0
    # a node tree with a transform: the flattened mesh is what geo convert writes
    # (same names in two directories: the .obj names its .mtl)
    (tmp / "cli").mkdir()
    (tmp / "py").mkdir()
    run_cli(cli, "convert", src, "-o", tmp / "cli" / "box.obj")
    warnings = geo.write(s.flatten(), tmp / "py" / "box.obj")
    assert warnings == []
    for name in ("box.obj", "box.mtl", "CesiumLogoFlat.png"):
        assert same_bytes(tmp / "cli" / name, tmp / "py" / name), name


def test_bad_scene_files(tmp):
    p = tmp / "bad.gltf"
    p.write_text('{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}]}')
    try:
        geo.read_scene(p)
    except geo.UnsupportedError as e:
        pytest.skip(str(e))
    except geo.InvalidDataError as e:
        assert "bad.gltf" in str(e)
    else:
        raise AssertionError("a dangling accessor reference must fail")
    with pytest.raises(geo.IOError):
        geo.read_scene(tmp / "missing.glb")
