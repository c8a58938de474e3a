"""The library's functions over geo.Mesh: I/O, queries, processing, LOD,
comparison, uv, shapes, triangulation and patches."""
import ctypes
import os

import numpy as np

from . import _lib as L
from ._errors import InvalidArgumentError, InvalidDataError, LimitError, check
from ._lib import lib
from ._mesh import Mesh, Owner, shared_array


class Stats:
    """Figures a call reports (a geo_xxx_stats struct), as attributes; as_dict() gives them all."""

    def __init__(self, **fields):
        self.__dict__.update(fields)

    def as_dict(self):
        return dict(self.__dict__)

    def __repr__(self):
        inner = ", ".join(f"{k}={v!r}" for k, v in self.__dict__.items())
        return f"{type(self).__name__}({inner})"

    def __eq__(self, other):
        return type(self) is type(other) and self.__dict__ == other.__dict__

    @classmethod
    def _from(cls, struct, skip=()):
        d = {}
        for name, ctype in struct._fields_:
            if name in skip:
                continue
            v = getattr(struct, name)
            if isinstance(v, bytes):
                v = v.decode("utf-8", "replace")
            elif isinstance(v, ctypes.Array):
                v = tuple(v)
            d[name] = v
        return cls(**d)


class SimplifyStats(Stats):
    """geo_lod_stats."""


class CompareStats(Stats):
    """geo_compare_stats."""


class UvStats(Stats):
    """geo_uv_stats."""


class WeldStats(Stats):
    """geo_weld_stats."""


class ValidateReport(Stats):
    """geo_mesh_report."""


class ReadStats(Stats):
    """geo_read_stats (warnings as a list of strings)."""


class TriangulateStats(Stats):
    """geo_triangulate_stats (warnings as a list of strings)."""


class TessellateStats(Stats):
    """geo_tessellate_stats."""


class Info(Stats):
    """Counts, bounds, area and volume of a mesh."""


def _b(text):
    return os.fsencode(text) if isinstance(text, (str, os.PathLike)) else text


def _enum(fn, what, name):
    if not isinstance(name, str):
        raise InvalidArgumentError(f"{what}: expected a name, got {name!r}")
    v = L.c_enum()
    check(fn(name.encode(), ctypes.byref(v)))
    return v.value


def _format(name):
    return 0 if name is None else _enum(lib.geo_format_from_name, "format", name)


def _mesh(m, what="mesh"):
    if not isinstance(m, Mesh):
        raise InvalidArgumentError(f"{what}: expected a geo.Mesh, got {type(m).__name__}")
    return m


def _warnings(count, table):
    return [table[i].value.decode("utf-8", "replace") for i in range(min(count, len(table)))]


# ---- I/O ---------------------------------------------------------------------

def read(path, *, format=None, skip_materials=False, memory_limit=0):
    """Reads a mesh: OBJ (+ MTL), OFF, PLY, STL, and Draco / glTF / GLB when
    the library has them; the format from the extension unless given.
    Errors raise geo.InvalidDataError ("path:line: ...") or geo.IOError."""
    o = lib.geo_read_options_default()
    o.format = _format(format)
    o.skip_materials = bool(skip_materials)
    o.memory_limit = int(memory_limit)
    st = L.ReadStats()
    out = L.MeshP()
    check(lib.geo_mesh_read(_b(os.fspath(path)), ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = Mesh._adopt(out)
    m.source_path = os.fspath(path)
    m.stats = _read_stats(st)
    return m


def _read_stats(st):
    r = ReadStats._from(st, skip=("warnings",))
    r.format = lib.geo_format_name(st.format).decode()
    r.warnings = _warnings(st.warning_count, st.warnings)
    return r


def read_bytes(data, *, format, name="<bytes>", skip_materials=True, memory_limit=0):
    """Reads a mesh from bytes; `format` is required ("obj", "ply", ...)."""
    data = bytes(data)
    o = lib.geo_read_options_default()
    o.format = _format(format)
    o.skip_materials = bool(skip_materials)
    o.memory_limit = int(memory_limit)
    st = L.ReadStats()
    out = L.MeshP()
    check(lib.geo_mesh_read_memory(data, len(data), _b(name), ctypes.byref(o), ctypes.byref(out),
                                   ctypes.byref(st)))
    m = Mesh._adopt(out)
    m.stats = _read_stats(st)
    return m


def write(mesh, path, *, format=None, binary=False, big_endian=False, normals=True, uvs=True, colors=True,
          materials=True, source_path=None):
    """Writes the mesh atomically, the format from the extension unless
    given. `source_path` (default: the file the mesh was read from) is where
    texture maps are looked up and copied beside the output, as the geo
    tool does. Returns the write's warnings (a list of strings)."""
    _mesh(mesh)
    o = lib.geo_write_options_default()
    o.format = _format(format)
    o.binary, o.big_endian = bool(binary), bool(big_endian)
    o.no_normals, o.no_uvs, o.no_colors, o.no_materials = (not normals, not uvs, not colors, not materials)
    src = source_path if source_path is not None else mesh.source_path
    o.source_path = _b(os.fspath(src)) if src else None
    warnings = []

    def hook(_user, message):
        warnings.append(message.decode("utf-8", "replace"))

    o.warning_hook = L.WriteWarningHook(hook)
    check(lib.geo_mesh_write(_b(os.fspath(path)), mesh._ptr, ctypes.byref(o)))
    return warnings


# ---- queries -----------------------------------------------------------------

def info(mesh):
    """Counts, bounds, area and volume (Info)."""
    _mesh(mesh)
    lo, hi, c, r = mesh.bounds()
    s = mesh._s
    return Info(vertices=s.vertex_count, faces=s.face_count, triangles=mesh.triangle_count,
                is_triangles=mesh.is_triangles, normals=bool(s.normals), uvs=bool(s.uvs), colors=bool(s.colors),
                materials=s.material_count, groups=s.group_count, min=tuple(lo.tolist()), max=tuple(hi.tolist()),
                center=tuple(c.tolist()), radius=r, diagonal=float(lib.geo_mesh_diagonal(mesh._ptr)),
                area=mesh.area(), volume=mesh.volume())


def validate(mesh):
    """Topology report (geo_mesh_validate): edges, boundary, manifoldness, components, Euler."""
    _mesh(mesh)
    rep = L.MeshReport()
    check(lib.geo_mesh_validate(mesh._ptr, ctypes.byref(rep)))
    return ValidateReport._from(rep)


# ---- processing (in place) ------------------------------------------------------

def weld(mesh, *, epsilon=0.0, positions_only=False, keep_degenerate=False):
    """Merges duplicate vertices in place (exact, or within epsilon); returns WeldStats."""
    _mesh(mesh)
    o = lib.geo_weld_options_default()
    o.epsilon, o.positions_only, o.keep_degenerate = float(epsilon), bool(positions_only), bool(keep_degenerate)
    st = L.WeldStats()
    check(lib.geo_mesh_weld(mesh._mutable(), ctypes.byref(o), None, ctypes.byref(st)))
    return WeldStats._from(st)


def compute_normals(mesh, *, weight="area", crease_angle=0.0):
    """Per-vertex normals in place, weighted by "area", "angle" or "uniform";
    a crease angle (degrees) splits vertices on sharper edges."""
    _mesh(mesh)
    o = lib.geo_normal_options_default()
    o.weight = _enum(lib.geo_normal_weight_from_name, "weight", weight)
    o.crease_angle_degrees = float(crease_angle)
    check(lib.geo_mesh_compute_normals(mesh._mutable(), ctypes.byref(o)))


def transform(mesh, matrix):
    """Applies a 4x4 matrix (row-major numpy convention: points are matrix @ [x, y, z, 1])
    to positions and its inverse transpose to normals; mirroring reverses winding."""
    _mesh(mesh)
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InvalidArgumentError(f"matrix: expected a finite 4x4 array, got shape {m.shape}")
    column_major = (L.c_float * 16)(*m.T.reshape(16).astype(np.float32).tolist())
    check(lib.geo_mesh_transform(mesh._mutable(), column_major))


def flip(mesh):
    """Reverses every face's winding (and negates normals)."""
    lib.geo_mesh_flip(_mesh(mesh)._mutable())


def triangulate(mesh, *, method="ear"):
    """Triangulates every polygon face in place ("ear", "cdt", "fan", "vector"); returns TriangulateStats."""
    _mesh(mesh)
    o = L.TriangulateOptions()
    o.method = _enum(lib.geo_triangulate_method_from_name, "method", method)
    st = L.TriangulateStats()
    check(lib.geo_mesh_triangulate(mesh._mutable(), ctypes.byref(o), ctypes.byref(st)))
    return _tri_stats(st)


def _tri_stats(st):
    r = TriangulateStats._from(st, skip=("warnings",))
    r.warnings = _warnings(st.warning_count, st.warnings)
    return r


# ---- shapes --------------------------------------------------------------------

def shape(kind, *, segments=0, rings=0, level=None, radius=0.0, radii=None, major_radius=0.0, minor_radius=0.0,
          height=0.0, size=None, seams=False, caps=True, max_vertices=0):
    """A new shape mesh with normals and uvs: "sphere", "icosphere",
    "ellipsoid", "torus", "cone", "cylinder", "box" or "grid". Zero means
    the default for every size and count."""
    k = _enum(lib.geo_shape_kind_from_name, "kind", kind)
    o = lib.geo_shape_options_default()
    o.segments, o.rings = int(segments), int(rings)
    if level is not None:
        o.level = 0xFFFFFFFF if int(level) == 0 else int(level)
    o.radius, o.major_radius, o.minor_radius, o.height = float(radius), float(major_radius), float(minor_radius), \
        float(height)
    if radii is not None:
        o.radii = (L.c_float * 3)(*map(float, radii))
    if size is not None:
        sz = list(map(float, size)) + [0.0] * (3 - len(size))
        o.size = (L.c_float * 3)(*sz[:3])
    o.seams, o.no_caps, o.max_vertices = bool(seams), not caps, int(max_vertices)
    out = L.MeshP()
    check(lib.geo_shape_create(k, ctypes.byref(o), ctypes.byref(out)))
    return Mesh._adopt(out)


# ---- level of detail ---------------------------------------------------------------

def _lod_options(ratio, triangles, error, mode, lock_border, border_weight, keep_seams_free, attribute_weights):
    o = lib.geo_lod_options_default()
    o.mode = _enum(lib.geo_lod_mode_from_name, "mode", mode)
    if ratio is not None:
        r = float(ratio)
        if not (0 < r <= 1):
            raise InvalidArgumentError(f"ratio: expected a number in (0, 1], got {ratio!r}")
        o.target_ratio = r
    if triangles is not None:
        t = int(triangles)
        if t < 1 or t >= 2**64:
            raise InvalidArgumentError(f"triangles: expected a positive count, got {triangles!r}")
        o.target_triangles = t
    if error is not None:
        e = float(error)
        if not (e > 0) or e == float("inf"):
            raise InvalidArgumentError(f"error: must be positive and finite, got {error!r}")
        o.max_error = e
    o.lock_border = bool(lock_border)
    o.border_weight = float(border_weight)
    o.keep_seams_free = bool(keep_seams_free)
    if attribute_weights is not None:
        if isinstance(attribute_weights, dict):
            unknown = set(attribute_weights) - {"uv", "normal", "color"}
            if unknown:
                raise InvalidArgumentError(f"attribute_weights: unknown {sorted(unknown)} "
                                           f"(expected uv, normal, color)")
            w = [attribute_weights.get(k, 0.0) for k in ("uv", "normal", "color")]
        else:
            w = list(attribute_weights)
            if len(w) != 3:
                raise InvalidArgumentError("attribute_weights: expected {uv, normal, color} or 3 numbers")
        w = [float(x) for x in w]
        if not all(0 <= x <= 1e6 for x in w):
            raise InvalidArgumentError(f"attribute_weights: expected weights in [0, 1e6], got {w}")
        o.attribute_weights = (L.c_float * 3)(*w)
    return o


def simplify(mesh, *, ratio=None, triangles=None, error=None, mode="collapse", lock_border=False,
             border_weight=0.0, keep_seams_free=False, attribute_weights=None):
    """Simplifies the mesh in place by edge collapse under the quadric error
    metric (book §13.8), stopping at `ratio` of the triangles, at
    `triangles`, or before the collapse error exceeds `error` x the
    bounding-box diagonal, whichever comes first (no criterion: ratio 0.5).
    mode "collapse" (optimal placement) or "halfedge" (vertices keep their
    data). attribute_weights {uv, normal, color} let attribute error enter
    the quadric. Returns SimplifyStats. The GIL is released during the call."""
    _mesh(mesh)
    o = _lod_options(ratio, triangles, error, mode, lock_border, border_weight, keep_seams_free,
                     attribute_weights)
    st = L.LodStats()
    check(lib.geo_lod_simplify(mesh._mutable(), ctypes.byref(o), ctypes.byref(st)))
    return SimplifyStats._from(st)


def simplify_levels(mesh, ratios, *, mode="collapse", lock_border=False, border_weight=0.0,
                    keep_seams_free=False, attribute_weights=None):
    """One pass writing several levels: a list of (Mesh, SimplifyStats), one per
    ratio (decreasing, each in (0, 1]); the input is left as it is."""
    _mesh(mesh)
    r = [float(x) for x in ratios]
    if not r or any(not (0 < x <= 1) for x in r) or any(b > a for a, b in zip(r, r[1:])):
        raise InvalidArgumentError(f"ratios: expected decreasing numbers in (0, 1], got {r}")
    o = _lod_options(None, None, None, mode, lock_border, border_weight, keep_seams_free, attribute_weights)
    outs = (L.MeshP * len(r))()
    sts = (L.LodStats * len(r))()
    check(lib.geo_lod_simplify_levels(mesh._ptr, ctypes.byref(o), (ctypes.c_double * len(r))(*r), len(r), outs,
                                      sts))
    return [(Mesh._adopt(outs[i]), SimplifyStats._from(sts[i])) for i in range(len(r))]


# ---- comparison ---------------------------------------------------------------------

def compare(a, b, *, samples=0, seed=0):
    """Symmetric Hausdorff, mean and RMS surface distance of two meshes
    (Metro), normal flips and manifoldness: CompareStats. samples 0: 1,000,000."""
    _mesh(a, "a")
    _mesh(b, "b")
    o = lib.geo_compare_options_default()
    o.samples, o.seed = int(samples), int(seed)
    st = L.CompareStats()
    check(lib.geo_mesh_compare(a._ptr, b._ptr, ctypes.byref(o), ctypes.byref(st)))
    return CompareStats._from(st)


# ---- texture coordinates -------------------------------------------------------------

def generate_uvs(mesh, map="spherical", *, axis=None, center=None, scale=None, offset=None, seams=True):
    """Texture coordinates in place (book §10.2): "planar", "cylindrical",
    "spherical" (the geo tool's default), "box" or "lscm", duplicating
    vertices along seams and at poles unless seams=False. Returns UvStats."""
    _mesh(mesh)
    o = lib.geo_uv_options_default()
    o.map = _enum(lib.geo_uv_map_from_name, "map", map)
    for name, value, n in (("axis", axis, 3), ("center", center, 3), ("scale", scale, 2), ("offset", offset, 2)):
        if value is None:
            continue
        v = np.asarray(value, dtype=np.float64).reshape(-1)
        if v.size != n or not np.all(np.isfinite(v)):
            raise InvalidArgumentError(f"{name}: expected {n} finite numbers, got {value!r}")
        setattr(o, name, (L.c_float * n)(*v.astype(np.float32).tolist()))
        if name == "center":
            o.has_center = True
    o.no_seams = not seams
    st = L.UvStats()
    check(lib.geo_mesh_generate_uvs(mesh._mutable(), ctypes.byref(o), ctypes.byref(st)))
    return UvStats._from(st)


uv = generate_uvs


def measure_uvs(mesh):
    """Span, stretch and distortion of the mesh's existing uvs (UvStats)."""
    st = L.UvStats()
    check(lib.geo_uv_measure(_mesh(mesh)._ptr, ctypes.byref(st)))
    return UvStats._from(st)


# ---- 2-D polygons with holes --------------------------------------------------------------

class Triangulation:
    """A 2-D triangulation: `points` (n, 2) float64 (the input points first,
    then any the method added), `triangles` (m, 3) uint32 counter-clockwise,
    and `stats`."""

    def __init__(self, points, triangles, stats):
        self.points, self.triangles, self.stats = points, triangles, stats

    def to_mesh(self):
        """The triangles as a flat mesh at z = 0 (float32), as `geo triangulate` writes it."""
        pos = np.zeros((self.points.shape[0], 3), np.float32)
        pos[:, :2] = self.points.astype(np.float32)
        return Mesh.from_arrays(pos, self.triangles.reshape(-1, 3))

    def __repr__(self):
        return f"<geo.Triangulation {self.points.shape[0]} points, {self.triangles.shape[0]} triangles>"


def triangulate_polygon(rings, *, method="ear", strict=False):
    """Triangulates a planar polygon with holes: `rings` is a sequence of
    (k, 2) arrays, the outline first, then the holes (any winding, open or
    closed). method "ear" (earcut), "cdt" (CGAL), "fan" or "vector". Ring
    problems are warnings in the stats, or errors with strict=True."""
    arrays = []
    for i, r in enumerate(rings):
        a = np.asarray(r, dtype=np.float64) if not isinstance(r, np.ndarray) else r
        if not np.issubdtype(a.dtype, np.floating) and not np.issubdtype(a.dtype, np.integer):
            raise InvalidArgumentError(f"rings[{i}]: dtype {a.dtype}, expected numbers")
        if a.ndim != 2 or a.shape[1] < 2:
            raise InvalidArgumentError(f"rings[{i}]: shape {a.shape}, expected (k, 2)")
        arrays.append(np.ascontiguousarray(a[:, :2], dtype=np.float64))
    if not arrays:
        raise InvalidArgumentError("rings: at least the outline is needed")
    xy = np.ascontiguousarray(np.concatenate(arrays))
    if xy.shape[0] > 2**32 - 1:
        raise LimitError("rings: more than 2^32 - 1 points")
    offsets = np.zeros(len(arrays) + 1, np.uint32)
    offsets[1:] = np.cumsum([a.shape[0] for a in arrays])
    poly = L.Polygon2d(xy.ctypes.data_as(L.c_double_p), offsets.ctypes.data_as(L.c_u32_p), len(arrays))
    o = L.TriangulateOptions()
    o.method = _enum(lib.geo_triangulate_method_from_name, "method", method)
    o.strict = bool(strict)
    t = L.Triangulation()
    st = L.TriangulateStats()
    check(lib.geo_polygon2d_triangulate(ctypes.byref(poly), ctypes.byref(o), ctypes.byref(t), ctypes.byref(st)))
    try:
        pts = np.ctypeslib.as_array(t.points, (t.point_count, 2)).copy() if t.point_count else np.zeros((0, 2))
        tris = (np.ctypeslib.as_array(t.triangles, (t.triangle_count, 3)).copy() if t.triangle_count
                else np.zeros((0, 3), np.uint32))
    finally:
        lib.geo_triangulation_free(ctypes.byref(t))
    return Triangulation(pts, tris, _tri_stats(st))


def read_polygon(path):
    """The rings of a polygon JSON file (an array of rings of [x, y], the
    earcut fixture format `geo triangulate` reads): a list of (k, 2) float64 arrays."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            text = f.read()
    except OSError as e:
        from ._errors import IOError as GeoIOError
        raise GeoIOError(f"{path}: {e.strerror}") from None
    xy, off, count = L.c_double_p(), L.c_u32_p(), ctypes.c_uint32()
    check(lib.geo_polygon2d_parse_json(text, len(text), _b(path), ctypes.byref(xy), ctypes.byref(off),
                                       ctypes.byref(count)))
    try:
        offsets = np.ctypeslib.as_array(off, (count.value + 1,)).copy()
        total = int(offsets[-1])
        pts = np.ctypeslib.as_array(xy, (total, 2)).copy() if total else np.zeros((0, 2))
    finally:
        L.libc_free(ctypes.cast(xy, ctypes.c_void_p))
        L.libc_free(ctypes.cast(off, ctypes.c_void_p))
    return [pts[offsets[i]:offsets[i + 1]] for i in range(count.value)]


# ---- bicubic patches -------------------------------------------------------------------


class PatchSet:
    """Bicubic Bézier patches (book §8.12): `control` is the (patches, 4, 4, 3)
    float64 array of control points P_ij (i along u, j along v), shared with the library."""

    def __init__(self, _ptr):
        self._o = Owner(_ptr, "geo_patch_set_destroy")

    @classmethod
    def read(cls, path):
        """Reads .bpt or Newell's teaset format."""
        out = L.PatchSetP()
        check(lib.geo_patch_set_read(_b(os.fspath(path)), None, ctypes.byref(out)))
        return cls(out)

    @classmethod
    def example(cls):
        """The built-in wavy 2x2 patch sheet."""
        out = L.PatchSetP()
        check(lib.geo_patch_set_example(None, ctypes.byref(out)))
        return cls(out)

    @classmethod
    def from_array(cls, control):
        """Copies (patches, 4, 4, 3) or (patches, 16, 3) float64 control points."""
        if not isinstance(control, np.ndarray):
            control = np.asarray(control, dtype=np.float64)
        if control.dtype != np.float64:
            raise InvalidArgumentError(f"control: dtype {control.dtype}, expected float64")
        if not control.flags.c_contiguous:
            raise InvalidArgumentError("control: not C-contiguous (use np.ascontiguousarray)")
        if control.shape[1:] not in ((4, 4, 3), (16, 3)) or control.shape[0] == 0:
            raise InvalidArgumentError(f"control: shape {control.shape}, expected (patches >= 1, 4, 4, 3)")
        if control.shape[0] > 2**32 - 1:
            raise LimitError("control: too many patches")
        if not np.all(np.isfinite(control)):
            raise InvalidDataError("control: non-finite control point")
        out = L.PatchSetP()
        check(lib.geo_patch_set_create(None, control.shape[0], ctypes.byref(out)))
        ctypes.memmove(out.contents.control, control.ctypes.data, control.nbytes)
        return cls(out)

    def __len__(self):
        return self._o.ptr.contents.patch_count

    @property
    def control(self):
        s = self._o.ptr.contents
        return shared_array(self._o, s.control, (s.patch_count, 4, 4, 3), np.float64, True)


def read_patches(path):
    """PatchSet.read(path)."""
    return PatchSet.read(path)


def tessellate(patches, *, level=None, tolerance=0.0, method="fd", flip=False, quads=False, normals=True,
               uvs=False, weld=True, max_vertices=0, memory_limit=0):
    """Tessellates patches into a new watertight mesh: uniformly at `level`
    (default 8, as `geo tessellate`) quads per side, or adaptively to a
    flatness `tolerance` (level then caps the steps). method "fd" (forward
    differencing), "casteljau", "bernstein" or "horner". The mesh's
    `stats` is a TessellateStats."""
    if not isinstance(patches, PatchSet):
        raise InvalidArgumentError(f"patches: expected a geo.PatchSet, got {type(patches).__name__}")
    o = lib.geo_tessellate_options_default()
    t = float(tolerance)
    if t < 0 or t != t:
        raise InvalidArgumentError("tolerance: must be positive (or 0 for uniform)")
    o.tolerance = t
    o.level = int(level) if level is not None else (0 if t > 0 else 8)
    o.method = _enum(lib.geo_eval_method_from_name, "method", method)
    o.flip, o.quads, o.no_normals, o.uvs, o.no_weld = bool(flip), bool(quads), not normals, bool(uvs), not weld
    o.max_vertices, o.memory_limit = int(max_vertices), int(memory_limit)
    out = L.MeshP()
    st = L.TessellateStats()
    check(lib.geo_patch_set_tessellate(patches._o.ptr, ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    m = Mesh._adopt(out)
    m.stats = TessellateStats._from(st)
    return m
