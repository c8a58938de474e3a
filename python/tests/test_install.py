"""The package installs without a network: cmake --install beside the
library, and pip install ./python with the system's setuptools."""
import glob
import os
import shutil
import subprocess
import sys

import pytest

from conftest import HERE

SMOKE = ("import geo, numpy as np; m = geo.shape('sphere'); s = geo.simplify(m, ratio=0.5); "
         "assert s.triangles_out == m.face_count; print(geo.__file__, geo.LIBRARY_PATH)")


def _clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("GEO_LIBRARY", "PYTHONPATH", "LD_LIBRARY_PATH")}
    env.update(extra)
    return env


def test_cmake_install_into_a_prefix(tmp):
    build = os.environ.get("GEO_BUILD_DIR")
    cmake = os.environ.get("CMAKE_COMMAND") or shutil.which("cmake")
    if not build or not cmake:
        pytest.skip("GEO_BUILD_DIR / CMAKE_COMMAND not set")
    prefix = tmp / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    pkgs = glob.glob(str(prefix / "lib" / "python3*" / "*-packages" / "geo"))
    assert len(pkgs) == 1, pkgs
    site = os.path.dirname(pkgs[0])
    assert os.path.exists(os.path.join(pkgs[0], "__init__.pyi"))
    assert os.path.exists(os.path.join(pkgs[0], "py.typed"))
    # moved as a whole, the install still finds its library (the path is relative)
    moved = tmp / "moved"
    shutil.move(str(prefix), str(moved))
    site = site.replace(str(prefix), str(moved))
    r = subprocess.run([sys.executable, "-c", SMOKE], env=_clean_env(PYTHONPATH=site), cwd=str(tmp),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert str(moved) in r.stdout and "libgeo.so" in r.stdout


def test_pip_install_offline(tmp):
    lib = os.environ.get("GEO_LIBRARY")
    if not lib:
        pytest.skip("GEO_LIBRARY not set: nothing to bundle")
    lib = os.path.abspath(lib)
    r = subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True, text=True)
    if r.returncode:
        pytest.skip("pip is not installed for this interpreter")
    try:
        import setuptools  # noqa: F401
    except ImportError:
        pytest.skip("setuptools is not installed for this interpreter")
    # a copy of the source, so pip's in-tree build leaves the checkout clean
    src = tmp / "src"
    shutil.copytree(os.path.dirname(HERE), src, ignore=shutil.ignore_patterns("tests", "build", "*.egg-info",
                                                                              "__pycache__"))
    target = tmp / "target"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-index",
                        "--no-deps", "--disable-pip-version-check", "--no-cache-dir", "--target", str(target),
                        str(src)],
                       env=_clean_env(GEO_BUNDLE_LIBRARY=lib, PIP_NO_INPUT="1"), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert os.path.exists(target / "geo" / "libgeo.so.0")
    assert os.path.exists(target / "geo" / "__init__.pyi")
    r = subprocess.run([sys.executable, "-c", SMOKE], env=_clean_env(PYTHONPATH=str(target)), cwd=str(tmp),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert str(target) in r.stdout
