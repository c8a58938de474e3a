"""Subdivision, PN triangles, BSP drawing order, CSG and fractals."""
import ctypes
from ctypes import POINTER, Structure, c_bool, c_char_p, c_double, c_float, c_uint32, c_uint64, c_void_p

import numpy as np

from . import _lib as L
from ._errors import InvalidArgumentError, check
from ._lib import c_enum, lib
from ._mesh import Mesh, Owner, shared_array
from ._ops import Stats, _enum, _mesh


class SubdivideOptions(Structure):
    _fields_ = [("scheme", c_enum), ("level", c_uint32), ("limit", c_bool), ("backend", c_enum),
                ("max_faces", c_uint64), ("memory_limit", c_uint64)]


class SubdivideStatsStruct(Structure):
    _fields_ = [("vertices", c_uint32), ("faces", c_uint32), ("estimated_faces", c_uint64), ("backend", c_char_p),
                ("seconds", c_double)]


class PnOptions(Structure):
    _fields_ = [("level", c_uint32), ("linear_normals", c_bool), ("no_normals", c_bool), ("max_vertices", c_uint64),
                ("memory_limit", c_uint64)]


class PnStatsStruct(Structure):
    _fields_ = [("triangles_in", c_uint32), ("points_evaluated", c_uint64), ("vertices", c_uint32),
                ("faces", c_uint32), ("seconds", c_double)]


class BspOptions(Structure):
    _fields_ = [("strategy", c_enum), ("seed", c_uint64), ("candidates", c_uint32), ("split_weight", c_float),
                ("score_sample", c_uint32), ("epsilon", c_double), ("memory_limit", c_uint64),
                ("max_depth", c_uint32)]


class BspStatsStruct(Structure):
    _fields_ = [("input_polygons", c_uint32), ("degenerate", c_uint32), ("nonplanar", c_uint32), ("nodes", c_uint32),
                ("fragments", c_uint32), ("splits", c_uint32), ("growth", c_double), ("max_depth", c_uint32),
                ("mean_leaf_depth", c_double), ("memory_bytes", c_uint64), ("seconds", c_double)]


class CsgOptions(Structure):
    _fields_ = [("backend", c_enum), ("bsp", BspOptions)]


class CsgStatsStruct(Structure):
    _fields_ = [("polygons_a", c_uint32), ("polygons_b", c_uint32), ("polygons_out", c_uint32),
                ("volume_a", c_double), ("volume_b", c_double), ("volume_out", c_double), ("seconds", c_double)]


class TreeOptions(Structure):
    _fields_ = [("depth", c_uint32), ("seed", c_uint32), ("branches", c_uint32), ("length_ratio", c_float),
                ("radius_ratio", c_float), ("spread_degrees", c_float), ("randomness", c_float), ("sides", c_uint32),
                ("no_leaves", c_bool), ("leaf_size", c_float), ("memory_limit", c_uint64)]


class TreeStatsStruct(Structure):
    _fields_ = [("branches", c_uint32), ("leaves", c_uint32)]


class EscapeOptions(Structure):
    _fields_ = [("width", c_uint32), ("height", c_uint32), ("center", c_double * 2), ("scale", c_double),
                ("max_iterations", c_uint32), ("radius", c_double), ("julia", c_bool), ("c", c_double * 2),
                ("memory_limit", c_uint64)]


class EscapeStatsStruct(Structure):
    _fields_ = [("inside_fraction", c_double)]


L.STRUCTS.update({
    "geo_subdivide_options": SubdivideOptions, "geo_subdivide_stats": SubdivideStatsStruct,
    "geo_pn_options": PnOptions, "geo_pn_stats": PnStatsStruct, "geo_bsp_options": BspOptions,
    "geo_bsp_stats": BspStatsStruct, "geo_csg_options": CsgOptions, "geo_csg_stats": CsgStatsStruct,
    "geo_tree_options": TreeOptions, "geo_tree_stats": TreeStatsStruct, "geo_escape_options": EscapeOptions,
    "geo_escape_stats": EscapeStatsStruct,
})

_S = c_enum
_PROTOS = {
    "geo_subdivide_options_default": (SubdivideOptions, []),
    "geo_subdivision_scheme_from_name": (_S, [c_char_p, POINTER(c_enum)]),
    "geo_subdivision_backend_from_name": (_S, [c_char_p, POINTER(c_enum)]),
    "geo_mesh_subdivide": (_S, [L.MeshP, POINTER(SubdivideOptions), POINTER(L.MeshP), POINTER(SubdivideStatsStruct)]),
    "geo_pn_options_default": (PnOptions, []),
    "geo_pn_tessellate": (_S, [L.MeshP, POINTER(PnOptions), POINTER(L.MeshP), POINTER(PnStatsStruct)]),
    "geo_bsp_options_default": (BspOptions, []),
    "geo_bsp_strategy_from_name": (_S, [c_char_p, POINTER(c_enum)]),
    "geo_bsp_build": (_S, [L.MeshP, POINTER(BspOptions), POINTER(c_void_p), POINTER(BspStatsStruct)]),
    "geo_bsp_destroy": (None, [c_void_p]),
    "geo_bsp_fragment_count": (c_uint32, [c_void_p]),
    "geo_bsp_order": (_S, [c_void_p, c_double * 3, c_bool, c_void_p, L.c_u32_p, L.c_u32_p]),
    "geo_bsp_fragments_mesh": (_S, [c_void_p, L.c_u32_p, c_uint32, POINTER(L.MeshP)]),
    "geo_csg_op_from_name": (_S, [c_char_p, POINTER(c_enum)]),
    "geo_csg_backend_from_name": (_S, [c_char_p, POINTER(c_enum)]),
    "geo_csg": (_S, [c_enum, L.MeshP, L.MeshP, POINTER(CsgOptions), POINTER(L.MeshP), POINTER(CsgStatsStruct)]),
    "geo_fractal_koch": (_S, [c_uint32, c_bool, POINTER(L.MeshP)]),
    "geo_fractal_tree": (_S, [POINTER(TreeOptions), POINTER(L.MeshP), POINTER(TreeStatsStruct)]),
    "geo_fractal_escape": (_S, [POINTER(EscapeOptions), POINTER(L.ImageP), POINTER(EscapeStatsStruct)]),
    "geo_image_create": (_S, [c_void_p, c_uint32, c_uint32, c_uint32, c_enum, c_uint64, POINTER(L.ImageP)]),
}
for _name, (_res, _args) in _PROTOS.items():
    _f = getattr(lib, _name)
    _f.restype, _f.argtypes = _res, _args
L._PROTOS.update(_PROTOS)


class SubdivideStats(Stats):
    """geo_subdivide_stats."""


class PnStats(Stats):
    """geo_pn_stats."""


class BspStats(Stats):
    """geo_bsp_stats."""


class CsgStats(Stats):
    """geo_csg_stats."""


def _derived(ptr, source):
    m = Mesh._adopt(ptr)
    m.source_path = source.source_path
    return m


def subdivide(mesh, *, scheme="catmull-clark", level=1, limit=False, backend="auto", max_faces=0, memory_limit=0):
    """A new mesh refined `level` times: scheme "catmull-clark" (quads) or
    "loop" (triangles); limit=True moves the vertices onto the limit surface.
    backend "auto" (OpenSubdiv when built in), "builtin" or "opensubdiv".
    The result's `stats` is a SubdivideStats."""
    _mesh(mesh)
    o = lib.geo_subdivide_options_default()
    o.scheme = _enum(lib.geo_subdivision_scheme_from_name, "scheme", scheme)
    o.backend = _enum(lib.geo_subdivision_backend_from_name, "backend", backend)
    o.level, o.limit, o.max_faces, o.memory_limit = int(level), bool(limit), int(max_faces), int(memory_limit)
    out, st = L.MeshP(), SubdivideStatsStruct()
    check(lib.geo_mesh_subdivide(mesh._ptr, ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = _derived(out, mesh)
    m.stats = SubdivideStats._from(st)
    return m


def pn_triangles(mesh, *, level=1, linear_normals=False, normals=True, max_vertices=0, memory_limit=0):
    """Curved PN triangles (Vlachos et al. 2001) over a triangle mesh with
    normals, `level` segments per edge: a new mesh (stats: PnStats)."""
    _mesh(mesh)
    o = lib.geo_pn_options_default()
    o.level, o.linear_normals, o.no_normals = int(level), bool(linear_normals), not normals
    o.max_vertices, o.memory_limit = int(max_vertices), int(memory_limit)
    out, st = L.MeshP(), PnStatsStruct()
    check(lib.geo_pn_tessellate(mesh._ptr, ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = _derived(out, mesh)
    m.stats = PnStats._from(st)
    return m


def _bsp_options(strategy, seed, epsilon):
    o = lib.geo_bsp_options_default()
    o.strategy = _enum(lib.geo_bsp_strategy_from_name, "strategy", strategy)
    o.seed, o.epsilon = int(seed), float(epsilon)
    return o


def bsp_order(mesh, eye, *, front_to_back=False, strategy="balanced", seed=0, epsilon=0.0):
    """Builds the BSP tree of a polygon mesh (book §12.5) and returns its
    fragments as a new mesh in drawing order for `eye` (back to front, the
    painter's order, unless front_to_back), as `geo bsp --eye -o` writes it;
    the mesh's `stats` is the tree's BspStats."""
    _mesh(mesh)
    e = np.asarray(eye, dtype=np.float64).reshape(-1)
    if e.size != 3 or not np.all(np.isfinite(e)):
        raise InvalidArgumentError(f"eye: expected 3 finite numbers, got {eye!r}")
    e = e.astype(np.float32).astype(np.float64)  # the geo tool parses the eye as floats
    o = _bsp_options(strategy, seed, epsilon)
    tree, st = c_void_p(), BspStatsStruct()
    check(lib.geo_bsp_build(mesh._ptr, ctypes.byref(o), ctypes.byref(tree), ctypes.byref(st)))
    try:
        n = lib.geo_bsp_fragment_count(tree)
        order = np.zeros(n + 1, np.uint32)
        count = ctypes.c_uint32()
        check(lib.geo_bsp_order(tree, (c_double * 3)(*e.tolist()), bool(front_to_back), None,
                                order.ctypes.data_as(L.c_u32_p), ctypes.byref(count)))
        out = L.MeshP()
        check(lib.geo_bsp_fragments_mesh(tree, order.ctypes.data_as(L.c_u32_p), count.value, ctypes.byref(out)))
    finally:
        lib.geo_bsp_destroy(tree)
    m = Mesh._adopt(out)
    m.stats = BspStats._from(st)
    return m


def csg(op, a, b, *, backend="bsp", strategy="balanced", seed=0, epsilon=0.0):
    """a op b for closed, oriented meshes: op "union", "intersection" or
    "difference"; backend "bsp" (clip and invert on solid BSP trees) or
    "cgal" (exact corefinement). A new closed polygon mesh (stats: CsgStats)."""
    _mesh(a, "a")
    _mesh(b, "b")
    k = _enum(lib.geo_csg_op_from_name, "op", op)
    o = CsgOptions()
    o.backend = _enum(lib.geo_csg_backend_from_name, "backend", backend)
    o.bsp = _bsp_options(strategy, seed, epsilon)
    out, st = L.MeshP(), CsgStatsStruct()
    check(lib.geo_csg(k, a._ptr, b._ptr, ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = Mesh._adopt(out)
    m.stats = CsgStats._from(st)
    return m


def koch(depth, *, snowflake=False):
    """The Koch curve (or snowflake) as a mesh with one polyline: its points are
    `mesh.positions`, the polyline `mesh.line_indices`."""
    out = L.MeshP()
    check(lib.geo_fractal_koch(int(depth), bool(snowflake), ctypes.byref(out)))
    return Mesh._adopt(out)


def fractal_tree(*, depth=0, seed=0, branches=0, length_ratio=0.0, radius_ratio=0.0, spread=0.0, randomness=0.0,
                 sides=0, leaves=True, leaf_size=0.0, memory_limit=0):
    """A seeded branching tree with leaves (§9.2, §9.5) as a triangle mesh; zeros mean the defaults."""
    o = TreeOptions(int(depth), int(seed), int(branches), float(length_ratio), float(radius_ratio), float(spread),
                    float(randomness), int(sides), not leaves, float(leaf_size), int(memory_limit))
    out, st = L.MeshP(), TreeStatsStruct()
    check(lib.geo_fractal_tree(ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = Mesh._adopt(out)
    m.stats = Stats._from(st)
    return m



_PIXEL_DTYPES = {0: np.uint8, 1: np.uint16, 2: np.float32}


def _image_array(ptr):
    s = ptr.contents
    dtype = np.dtype(_PIXEL_DTYPES[s.type])
    if s.stride != s.width * s.channels * dtype.itemsize:
        raise InvalidArgumentError("image rows are padded; not representable as a dense array")
    return shared_array(Owner(ptr, "geo_image_destroy"), s.data, (s.height, s.width, s.channels), dtype, True)


def escape_fractal(*, width=0, height=0, center=(0.0, 0.0), scale=0.0, max_iterations=0, radius=0.0, julia=False,
                   c=(0.0, 1.0), memory_limit=0):
    """Mandelbrot (or Julia with julia=True and constant c, default the book's (0, 1)) by smoothed escape
    count (§9.4): an (height, width, 3) uint8 RGB array over the library's image."""
    o = EscapeOptions(int(width), int(height), (c_double * 2)(*map(float, center)), float(scale),
                      int(max_iterations), float(radius), bool(julia), (c_double * 2)(*map(float, c)),
                      int(memory_limit))
    out, st = L.ImageP(), EscapeStatsStruct()
    check(lib.geo_fractal_escape(ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    return _image_array(out)


def write_image(path, image):
    """Writes an (h, w), (h, w, c) array (uint8, uint16 or float32; c = 1..4)
    as PNG, PGM/PPM, PFM or RAW by the extension, atomically."""
    import os
    a = image
    if not isinstance(a, np.ndarray):
        raise InvalidArgumentError(f"image: expected a numpy array, got {type(a).__name__}")
    if a.ndim == 2:
        a = a[:, :, None]
    types = {np.dtype(np.uint8): 0, np.dtype(np.uint16): 1, np.dtype(np.float32): 2}
    if a.dtype not in types:
        raise InvalidArgumentError(f"image: dtype {a.dtype}, expected uint8, uint16 or float32")
    if a.ndim != 3 or not 1 <= a.shape[2] <= 4 or a.shape[0] < 1 or a.shape[1] < 1:
        raise InvalidArgumentError(f"image: shape {image.shape}, expected (h, w) or (h, w, 1..4)")
    if not a.flags.c_contiguous:
        raise InvalidArgumentError("image: not C-contiguous (use np.ascontiguousarray)")
    if max(a.shape[:2]) > 65535:
        from ._errors import LimitError
        raise LimitError(f"image: {a.shape[1]} x {a.shape[0]}, over the 65535 a side may have")
    im = L.ImageP()
    check(lib.geo_image_create(None, a.shape[1], a.shape[0], a.shape[2], types[a.dtype], 0, ctypes.byref(im)))
    try:
        ctypes.memmove(im.contents.data, a.ctypes.data, a.nbytes)
        fmt = lib.geo_image_format_from_path(os.fsencode(os.fspath(path)))
        if fmt == 0:
            raise InvalidArgumentError(f"{path}: unknown image format (use .png, .pgm, .ppm, .pfm, .raw)")
        check(lib.geo_image_write(os.fsencode(os.fspath(path)), im, fmt))
    finally:
        lib.geo_image_destroy(im)


# ---- progressive meshes (lod.h) ----------------------------------------------------

class ProgressiveMeshStruct(Structure):
    _fields_ = [("mesh", L.MeshP), ("collapse_to", L.c_u32_p), ("face_level", L.c_u32_p),
                ("base_vertices", c_uint32)]


L.STRUCTS["geo_progressive_mesh"] = ProgressiveMeshStruct
_PmP = POINTER(ProgressiveMeshStruct)
for _name, (_res, _args) in {
    "geo_lod_progressive": (_S, [L.MeshP, POINTER(L.LodOptions), POINTER(_PmP), POINTER(L.LodStats)]),
    "geo_progressive_triangle_count": (c_uint32, [_PmP, c_uint32]),
    "geo_progressive_extract": (_S, [_PmP, c_uint32, POINTER(L.MeshP)]),
    "geo_progressive_destroy": (None, [_PmP]),
    "geo_pm_write": (_S, [_PmP, c_char_p]),
    "geo_pm_read": (_S, [c_char_p, c_void_p, POINTER(_PmP)]),
}.items():
    _f = getattr(lib, _name)
    _f.restype, _f.argtypes = _res, _args
    L._PROTOS[_name] = (_res, _args)



class ProgressiveMesh:
    """A progressive mesh (Hoppe 1996) in vertex-collapse form: level n keeps
    vertices [0, n); `collapse_to[v]` (< v) is where v goes when removed;
    triangles are ordered by `face_level`, the vertex count below which each
    vanishes. `stats` is the build's SimplifyStats."""

    def __init__(self, ptr, stats=None):
        self._o = Owner(ptr, "geo_progressive_destroy")
        self.stats = stats

    @classmethod
    def read(cls, path):
        """Reads a .pm file (geo_pm_read, errors naming file:line)."""
        import os
        out = _PmP()
        check(lib.geo_pm_read(os.fsencode(os.fspath(path)), None, ctypes.byref(out)))
        return cls(out)

    @property
    def vertex_count(self):
        return self._o.ptr.contents.mesh.contents.vertex_count

    @property
    def base_vertices(self):
        return self._o.ptr.contents.base_vertices

    @property
    def collapse_to(self):
        s = self._o.ptr.contents
        return shared_array(self._o, s.collapse_to, (s.mesh.contents.vertex_count,), np.uint32, False)

    @property
    def face_level(self):
        s = self._o.ptr.contents
        return shared_array(self._o, s.face_level, (s.mesh.contents.face_count,), np.uint32, False)

    @property
    def mesh(self):
        """A copy of the full mesh, vertices and triangles in progressive order."""
        out = L.MeshP()
        check(lib.geo_mesh_copy(self._o.ptr.contents.mesh, ctypes.byref(out)))
        return Mesh._adopt(out)

    def triangle_count(self, vertex_count):
        return int(lib.geo_progressive_triangle_count(self._o.ptr, int(vertex_count)))

    def extract(self, vertex_count):
        """Level `vertex_count` as a standalone mesh (rounded so no seam is half collapsed)."""
        n = int(vertex_count)
        if n < 0 or n > 2**32 - 1:
            raise InvalidArgumentError(f"vertex_count: expected an unsigned 32-bit value, got {vertex_count!r}")
        out = L.MeshP()
        check(lib.geo_progressive_extract(self._o.ptr, n, ctypes.byref(out)))
        return Mesh._adopt(out)

    def write(self, path):
        """Writes the .pm text format `geo simplify --progressive` writes."""
        import os
        check(lib.geo_pm_write(self._o.ptr, os.fsencode(os.fspath(path))))


def progressive(mesh, *, ratio=None, triangles=None, error=None, lock_border=False, border_weight=0.0,
                keep_seams_free=False, attribute_weights=None):
    """Builds the progressive mesh of `mesh` (halfedge collapses, so every
    vertex keeps its data) down to the same stopping criteria as simplify;
    the input is left as it is."""
    from ._ops import SimplifyStats, _lod_options
    _mesh(mesh)
    o = _lod_options(ratio, triangles, error, "collapse", lock_border, border_weight, keep_seams_free,
                     attribute_weights)
    out, st = _PmP(), L.LodStats()
    check(lib.geo_lod_progressive(mesh._ptr, ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    return ProgressiveMesh(out, SimplifyStats._from(st))
