"""Heightfields and noise as 2-D numpy arrays (book §9.2, §9.6)."""
import ctypes
import os

import numpy as np

from . import _lib as L
from ._errors import InvalidArgumentError, LimitError, check
from ._lib import lib
from ._mesh import Mesh, Owner, shared_array

_FBM_KINDS = {"sum": 0, "fbm": 0, "ridged": 1, "turbulence": 2}
_BASES = {"perlin": 0, "simplex": 1}



def _field_array(ptr):
    s = ptr.contents
    return shared_array(Owner(ptr, "geo_heightfield_destroy"), s.data, (s.height, s.width), np.float32, True)


def _as_field(array, name="field", writable=False):
    """A geo_heightfield borrowing a C-contiguous 2-D float32 array (no copy)."""
    if not isinstance(array, np.ndarray):
        raise InvalidArgumentError(f"{name}: expected a 2-D float32 numpy array, got {type(array).__name__}")
    if array.dtype != np.float32:
        raise InvalidArgumentError(f"{name}: dtype {array.dtype}, expected float32")
    if array.ndim != 2 or array.shape[0] < 1 or array.shape[1] < 1:
        raise InvalidArgumentError(f"{name}: shape {array.shape}, expected (height, width), both >= 1")
    if not array.flags.c_contiguous:
        raise InvalidArgumentError(f"{name}: not C-contiguous (use np.ascontiguousarray)")
    if writable and not array.flags.writeable:
        raise InvalidArgumentError(f"{name}: read-only array, but the call writes into it")
    if max(array.shape) > 2**32 - 1:
        raise LimitError(f"{name}: side too large")
    h, w = array.shape
    return L.Heightfield(w, h, array.ctypes.data_as(L.c_float_p), None, None, 0)


def _fbm(kind="sum", basis="perlin", octaves=0, lacunarity=0.0, gain=0.0, octave_offsets=True, period=0):
    o = lib.geo_fbm_options_default()
    if kind not in _FBM_KINDS:
        raise InvalidArgumentError(f"kind: unknown '{kind}' (expected sum, ridged or turbulence)")
    if basis not in _BASES:
        raise InvalidArgumentError(f"basis: unknown '{basis}' (expected perlin or simplex)")
    o.kind, o.basis = _FBM_KINDS[kind], _BASES[basis]
    o.octaves, o.lacunarity, o.gain = int(octaves), float(lacunarity), float(gain)
    o.no_octave_offsets, o.period = not octave_offsets, int(period)
    resolved = L.FbmOptions()
    check(lib.geo_fbm_options_resolve(ctypes.byref(o), ctypes.byref(resolved)))
    return o


def terrain(method="fft", *, size=0, seed=1, beta=0.0, roughness=0.0, frequency=0.0, octaves=0, lacunarity=0.0,
            gain=0.0, tile=False, strict_size=False, memory_limit=0):
    """A generated heightfield as a (height, width) float32 array that owns
    the library's memory: method "fft", "diamond-square", "square-square",
    "midpoint" (one row), "perlin", "simplex", "fbm", "ridged" or
    "turbulence"; the same options and seed give the bits `geo terrain`
    writes. A size the method cannot use is rounded up (strict_size=True:
    geo.InvalidArgumentError). Sizes over the memory limit raise geo.LimitError."""
    o = lib.geo_terrain_options_default()
    if not isinstance(method, str):
        raise InvalidArgumentError(f"method: expected a name, got {method!r}")
    v = L.c_enum()
    check(lib.geo_terrain_method_from_name(method.encode(), ctypes.byref(v)))
    o.method = v.value
    for name, value in (("size", size), ("seed", seed), ("octaves", octaves)):
        if int(value) < 0 or int(value) > 2**32 - 1:
            raise InvalidArgumentError(f"{name}: expected an unsigned 32-bit value, got {value!r}")
    o.size, o.seed = int(size), int(seed)
    o.beta, o.roughness, o.frequency = float(beta), float(roughness), float(frequency)
    o.fbm.octaves, o.fbm.lacunarity, o.fbm.gain = int(octaves), float(lacunarity), float(gain)
    o.tile, o.reject_bad_size, o.memory_limit = bool(tile), bool(strict_size), int(memory_limit)
    out = L.HeightfieldP()
    st = L.TerrainStats()
    check(lib.geo_terrain_generate(ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    return _field_array(out)


def normalize(field, lo=0.0, hi=1.0):
    """Maps the samples onto [lo, hi] in place (a constant field becomes lo)."""
    hf = _as_field(field, writable=True)
    lib.geo_heightfield_normalize(ctypes.byref(hf), float(lo), float(hi))
    return field


def summarize(field):
    """(min, max, mean) of a heightfield, as the library computes them."""
    hf = _as_field(field)
    s = L.HeightfieldSummary()
    lib.geo_heightfield_summarize(ctypes.byref(hf), ctypes.byref(s))
    return float(s.min), float(s.max), float(s.mean)


def erode_thermal(field, *, iterations=0, talus=0.0, rate=0.0):
    """Thermal weathering in place (Musgrave et al. 1989); zeros mean the defaults."""
    hf = _as_field(field, writable=True)
    o = L.ThermalOptions(int(iterations), float(talus), float(rate))
    check(lib.geo_terrain_erode_thermal(ctypes.byref(hf), ctypes.byref(o)))
    return field


def erode_hydraulic(field, *, droplets=0, max_steps=0, inertia=0.0, capacity=0.0, erosion=0.0, deposition=0.0,
                    evaporation=0.0, min_slope=0.0, seed=0):
    """Droplet hydraulic erosion in place, seeded; zeros mean the defaults."""
    hf = _as_field(field, writable=True)
    o = L.HydraulicOptions(int(droplets), int(max_steps), float(inertia), float(capacity), float(erosion),
                           float(deposition), float(evaporation), float(min_slope), int(seed))
    check(lib.geo_terrain_erode_hydraulic(ctypes.byref(hf), ctypes.byref(o)))
    return field


def spectral_slope(field, n=None, *, window=False):
    """The measured power-spectrum exponent beta of the n x n block at (0, 0)."""
    hf = _as_field(field)
    if n is None:
        n = min(field.shape) & ~1
    beta = ctypes.c_double()
    check(lib.geo_heightfield_spectral_slope(ctypes.byref(hf), int(n), bool(window), ctypes.byref(beta)))
    return beta.value


def heightfield_to_mesh(field, *, cell_size=1.0, height_scale=1.0, memory_limit=0):
    """The full grid mesh of a heightfield: vertex (x, y) at (x * cell, h *
    height_scale, y * cell), y up, with normals and uvs."""
    hf = _as_field(field)
    o = L.TerrainMeshOptions(float(cell_size), float(height_scale), int(memory_limit))
    out = L.MeshP()
    check(lib.geo_heightfield_to_mesh(ctypes.byref(hf), ctypes.byref(o), ctypes.byref(out)))
    return Mesh._adopt(out)


def write_heightmap(path, field, lo=None, hi=None):
    """Writes a heightfield image as `geo terrain -o` does: .pfm and .r32 as
    floats, others (.png, .pgm, .r16) as 16 bits over [lo, hi] (default:
    the field's min and max)."""
    hf = _as_field(field)
    path = os.fspath(path)
    fmt = lib.geo_image_format_from_path(os.fsencode(path))
    if fmt == 0:
        raise InvalidArgumentError(f"{path}: unknown heightmap format (use .png, .pgm, .pfm, .r16, .r32)")
    ext = os.path.splitext(path)[1]
    floats = fmt == 3 or ext in (".r32", ".R32")
    if lo is None or hi is None:
        s = L.HeightfieldSummary()
        lib.geo_heightfield_summarize(ctypes.byref(hf), ctypes.byref(s))
        lo = s.min if lo is None else lo
        hi = s.max if hi is None else hi
    im = L.ImageP()
    check(lib.geo_image_from_floats(hf.data, hf.width, hf.height, float(lo), float(hi), 2 if floats else 1,
                                    ctypes.byref(im)))
    try:
        check(lib.geo_image_write(os.fsencode(path), im, fmt))
    finally:
        lib.geo_image_destroy(im)


# ---- noise ---------------------------------------------------------------------

def _seed(seed):
    s = int(seed)
    if s < 0 or s > 2**32 - 1:
        raise InvalidArgumentError(f"seed: expected an unsigned 32-bit value, got {seed!r}")
    return s


def _pointwise(fn, coords, seed, extra=()):
    s = _seed(seed)
    arrays = [np.asarray(c, dtype=np.float32) for c in coords]
    if all(a.ndim == 0 for a in arrays):
        return float(fn(*[float(a) for a in arrays], *extra, s))
    try:
        arrays = np.broadcast_arrays(*arrays)
    except ValueError as e:
        raise InvalidArgumentError(f"coordinates: {e}") from None
    out = np.empty(arrays[0].shape, np.float32)
    flat = [a.reshape(-1).tolist() for a in arrays]
    out.reshape(-1)[:] = [fn(*p, *extra, s) for p in zip(*flat)]
    return out


def perlin2(x, y, seed=0):
    """Improved Perlin noise at (x, y): scalars or broadcastable arrays (float32 result)."""
    return _pointwise(lib.geo_perlin2, (x, y), seed)


def perlin3(x, y, z, seed=0):
    """Improved Perlin noise at (x, y, z)."""
    return _pointwise(lib.geo_perlin3, (x, y, z), seed)


def simplex2(x, y, seed=0):
    """Simplex noise at (x, y)."""
    return _pointwise(lib.geo_simplex2, (x, y), seed)


def simplex3(x, y, z, seed=0):
    """Simplex noise at (x, y, z)."""
    return _pointwise(lib.geo_simplex3, (x, y, z), seed)


def fbm2(x, y, seed=0, **options):
    """A fractal sum of noise at (x, y); options as fbm_grid's."""
    o = _fbm(**options)
    return _pointwise(lambda a, b, oo, s: lib.geo_fbm2(a, b, ctypes.byref(oo), s), (x, y), seed, (o,))


def fbm_grid(width, height, *, x0=0.0, dx=1.0, y0=0.0, dy=1.0, seed=0, kind="sum", basis="perlin", octaves=0,
             lacunarity=0.0, gain=0.0, octave_offsets=True, period=0, out=None):
    """The fractal sum over a grid, out[j, i] at (x0 + i dx, y0 + j dy), in one
    library call (the fast path: each row is bit for bit geo_fbm2_row's).
    `out`, when given, is a writable C-contiguous (height, width) float32 array."""
    o = _fbm(kind, basis, octaves, lacunarity, gain, octave_offsets, period)
    w, h = int(width), int(height)
    if w < 1 or h < 1:
        raise InvalidArgumentError(f"width, height: expected >= 1, got {width}, {height}")
    if w * h > (1 << 30):
        raise LimitError(f"fbm_grid: {w} x {h} samples, over the 2^30 a grid may have")
    if out is None:
        out = np.empty((h, w), np.float32)
    else:
        _as_field(out, "out", writable=True)
        if out.shape != (h, w):
            raise InvalidArgumentError(f"out: shape {out.shape}, expected {(h, w)}")
    check(lib.geo_fbm2_grid(None, float(x0), float(dx), float(y0), float(dy), w, h, ctypes.byref(o), _seed(seed),
                            out.ctypes.data_as(L.c_float_p), w))
    return out
