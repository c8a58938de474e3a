"""The README's Python example runs as printed (on a generated stand-in for the bunny)."""
import os
import re
import subprocess
import sys

import pytest

from conftest import geo


def _example(source_dir, name):
    path = os.path.join(source_dir, name)
    if not os.path.exists(path):
        pytest.skip(f"{name} not found")
    blocks = re.findall(r"^```python\n(.*?)^```", open(path).read(), re.S | re.M)
    assert blocks, f"{name} has no ```python block"
    return blocks[0]


@pytest.mark.parametrize("name", ["README.md", os.path.join("python", "README.md")])
def test_readme_example_runs(tmp, source_dir, name):
    code = _example(source_dir, name)
    assert len([line for line in code.splitlines() if line.strip()]) <= 11
    bunny = geo.shape("torus", segments=64, rings=32)
    geo.write(bunny, tmp / "bunny.obj")
    r = subprocess.run([sys.executable, "-c", code], cwd=str(tmp), capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p)))
    assert r.returncode == 0, r.stderr
    assert "triangles" in r.stdout or "->" in r.stdout
    out = [f for f in os.listdir(tmp) if f.startswith("bunny_10")]
    assert out, os.listdir(tmp)
    m = geo.read(tmp / out[0])
    assert 0 < m.face_count < bunny.face_count
