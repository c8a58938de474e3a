"""Shared fixtures of the geo package's tests. ctest runs them with the
Debian interpreter (numpy, pytest) and sets GEO_LIBRARY, GEO (the CLI),
GEO_SOURCE_DIR, GEO_SHARED_DATA and GEO_TEST_TMP; run by hand they need at
least GEO_LIBRARY (or an installed libgeo), and skip what they lack."""
import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("numpy")

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import geo  # noqa: E402


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("GEO")
    if not path or not os.path.exists(path):
        pytest.skip("GEO (the geo command) is not set: the CLI comparisons need it")
    return path


@pytest.fixture(scope="session")
def source_dir():
    return os.environ.get("GEO_SOURCE_DIR", os.path.dirname(os.path.dirname(HERE)))


@pytest.fixture
def tmp(tmp_path):
    return tmp_path


def run_cli(cli, *args):
    """Runs the geo command quietly; fails the test with its stderr otherwise."""
    r = subprocess.run([cli, *map(str, args), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, f"geo {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}"


def shared_file(*parts):
    d = os.environ.get("GEO_SHARED_DATA") or os.path.join(os.path.dirname(os.path.dirname(HERE)), "..", "shared",
                                                         "data")
    p = os.path.join(d, *parts)
    return p if os.path.exists(p) else None


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def rss_kib():
    """Resident set size of this process, from /proc (Linux)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    pytest.skip("no VmRSS in /proc/self/status")


__all__ = ["geo", "run_cli", "shared_file", "same_bytes", "rss_kib", "shutil"]
