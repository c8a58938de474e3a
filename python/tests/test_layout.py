"""Every ctypes structure of geo/_lib.py has the size and field offsets the
C compiler gives the struct in libgeo's headers: a header change not
mirrored in the binding fails here instead of corrupting memory."""
import os
import shutil
import subprocess

import pytest

from conftest import geo


def _compiler():
    cc = os.environ.get("GEO_C_COMPILER") or shutil.which("cc") or shutil.which("gcc")
    if not cc or not (os.path.exists(cc) or shutil.which(cc)):
        pytest.skip("no C compiler to compare the struct layouts with (GEO_C_COMPILER)")
    return cc


def test_struct_layouts_match_the_headers(tmp, source_dir):
    from geo import _lib
    cc = _compiler()
    lines = ["#include <stddef.h>", "#include <stdio.h>", "#include <geo/geo.h>", "int main(void) {"]
    expected = {}
    for cname, cls in _lib.STRUCTS.items():
        lines.append(f'printf("{cname} %zu\\n", sizeof({cname}));')
        expected[cname] = _ctypes_size(cls)
        for field, _ in cls._fields_:
            key = f"{cname}.{field}"
            lines.append(f'printf("{key} %zu\\n", offsetof({cname}, {field}));')
            expected[key] = getattr(cls, field).offset
    lines.append('printf("enum %zu\\n", sizeof(geo_status));')
    expected["enum"] = _ctypes_size(_lib.c_enum)
    lines += ["return 0;", "}"]
    src = tmp / "layout.c"
    src.write_text("\n".join(lines) + "\n")
    exe = tmp / "layout"
    include = os.path.join(source_dir, "libgeo", "include")
    subprocess.run([cc, "-std=c11", "-I", include, str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    actual = {k: int(v) for k, v in (line.split() for line in out.splitlines())}
    wrong = {k: (expected[k], actual[k]) for k in expected if expected[k] != actual[k]}
    assert not wrong, f"ctypes (binding, C) differ: {wrong}"
    assert len(actual) == len(expected)


def _ctypes_size(t):
    import ctypes
    return ctypes.sizeof(t)


def test_every_bound_function_is_exported():
    from geo import _lib
    for name in _lib._PROTOS:
        assert hasattr(_lib.lib, name), name


def test_only_the_public_api_is_exported():
    """The shared library's dynamic symbols are geo_* only (its version script)."""
    nm = shutil.which("nm")
    if not nm:
        pytest.skip("no nm")
    out = subprocess.run([nm, "-D", "--defined-only", geo.LIBRARY_PATH], capture_output=True, text=True,
                         check=True).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    foreign = [n for n in names if not n.startswith("geo_")]
    assert names and not foreign, foreign[:10]
