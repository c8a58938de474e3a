"""geo.Mesh: a geo_mesh seen through numpy arrays that share its memory."""
import ctypes
import weakref

import numpy as np

from . import _lib as L
from ._errors import InvalidArgumentError, InvalidDataError, LimitError, check
from ._lib import lib

ATTR_NORMAL, ATTR_UV, ATTR_COLOR = 1, 2, 4
_U32_MAX = 2**32 - 1


class _Handle:
    """Owns one geo_mesh*; destroyed when the last Mesh or array view using it goes."""
    __slots__ = ("ptr", "views", "__weakref__")

    def __init__(self, ptr):
        self.ptr = ptr
        self.views = weakref.WeakSet()

    def __del__(self):
        ptr, self.ptr = self.ptr, None
        if ptr and lib is not None:
            lib.geo_mesh_destroy(ptr)


class Owner:
    """Owns one library object other than a mesh (an image, a heightfield,
    a scene, a patch set, a progressive mesh) for the arrays and wrappers
    that use it; `destroy` names the library function that frees it when
    the last of them goes."""
    __slots__ = ("ptr", "destroy", "__weakref__")

    def __init__(self, ptr, destroy):
        self.ptr, self.destroy = ptr, destroy

    def __del__(self):
        ptr, self.ptr = self.ptr, None
        if ptr and lib is not None:
            getattr(lib, self.destroy)(ptr)


class _View:
    """The base object of an array over library memory: it holds the owner
    (a _Handle or a heightfield), so the memory lives as long as the array
    or any array derived from it."""
    __slots__ = ("owner", "__array_interface__", "__weakref__")

    def __init__(self, owner, address, shape, typestr, writable):
        self.owner = owner
        self.__array_interface__ = {"version": 3, "shape": shape, "typestr": typestr,
                                    "data": (address, not writable)}


def shared_array(owner, pointer, shape, dtype, writable):
    """A numpy array over `pointer` (a ctypes pointer or address) of `shape`
    whose base keeps `owner` alive; an empty or NULL one gets a fresh array."""
    address = ctypes.cast(pointer, ctypes.c_void_p).value if not isinstance(pointer, int) else pointer
    dtype = np.dtype(dtype)
    if not address or 0 in shape:
        a = np.zeros(shape, dtype)
        a.flags.writeable = writable
        return a
    view = _View(owner, address, tuple(shape), dtype.str, writable)
    if isinstance(owner, _Handle):
        owner.views.add(view)
    return np.asarray(view)


def _float_rows(name, value, width, allow_none=True):
    """A C-contiguous float32 (n, width) array from `value`, checked."""
    if value is None:
        if allow_none:
            return None
        raise InvalidArgumentError(f"{name}: required")
    if isinstance(value, np.ndarray):
        if value.dtype != np.float32:
            raise InvalidArgumentError(f"{name}: dtype {value.dtype}, expected float32 "
                                       f"(convert with .astype(np.float32))")
        if value.ndim != 2 or value.shape[1] != width:
            raise InvalidArgumentError(f"{name}: shape {value.shape}, expected (n, {width})")
        if value.shape[0] > _U32_MAX:
            raise LimitError(f"{name}: {value.shape[0]} rows, more than the 2^32 - 1 vertices a mesh holds")
        if not value.flags.c_contiguous:
            raise InvalidArgumentError(f"{name}: not C-contiguous (use np.ascontiguousarray)")
        return value
    try:
        a = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError) as e:
        raise InvalidArgumentError(f"{name}: not an array of numbers ({e})") from None
    return _float_rows(name, np.ascontiguousarray(a), width)


def _index_array(name, value, ndim):
    """A C-contiguous uint32 array of `ndim` dimensions from integer data, checked."""
    if isinstance(value, np.ndarray):
        if value.dtype == np.bool_ or not np.issubdtype(value.dtype, np.integer):
            raise InvalidArgumentError(f"{name}: dtype {value.dtype}, expected an integer type")
        if not value.flags.c_contiguous:
            raise InvalidArgumentError(f"{name}: not C-contiguous (use np.ascontiguousarray)")
        a = value
    else:
        try:
            a = np.asarray(value)
        except (TypeError, ValueError) as e:
            raise InvalidArgumentError(f"{name}: not an array of integers ({e})") from None
        if a.size == 0:
            a = a.astype(np.uint32)
        if a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer):
            raise InvalidArgumentError(f"{name}: expected integers, got {a.dtype}")
    if a.ndim != ndim:
        raise InvalidArgumentError(f"{name}: {a.ndim} dimensions, expected {ndim}")
    if a.size > _U32_MAX:
        raise LimitError(f"{name}: {a.size} entries, more than 2^32 - 1")
    if a.size and (a.min() < 0 or a.max() > _U32_MAX):
        bad = a.min() if a.min() < 0 else a.max()
        raise InvalidDataError(f"{name}: index {bad} out of range (indices are unsigned 32-bit)")
    return np.ascontiguousarray(a, dtype=np.uint32)


def _u32p(a):
    return a.ctypes.data_as(L.c_u32_p)


class Mesh:
    """An indexed polygon mesh (geo_mesh, book §8.1).

    The attribute arrays are numpy views of the library's own memory:
    `positions` (n x 3 float32), `normals` (n x 3, or None), `uvs` (n x 2,
    or None) and `colors` (n x 4 rgba, or None) are writable, and what is
    written into them is what `write` saves and every algorithm reads.
    Faces are CSR: `offsets` (face_count + 1) and `indices`, read-only (an
    index out of range would break the mesh's invariants); `faces` is the
    face_count x 3 view of a triangle mesh.

    A view keeps the mesh's memory alive, so it may outlive its Mesh. An
    operation that changes the mesh (simplify, weld, uv, normals, transform,
    ...) works on a copy when views of the mesh are alive: the mesh moves to
    the new memory and the old views keep the old contents, detached. Take
    views again after such a call. A Mesh is not to be changed from two
    threads at once; different meshes may be processed in parallel.
    """

    def __init__(self):
        ptr = L.MeshP()
        check(lib.geo_mesh_create(None, ctypes.byref(ptr)))
        self._h = _Handle(ptr)
        self.source_path = None
        self.stats = None

    @classmethod
    def _adopt(cls, ptr):
        m = cls.__new__(cls)
        m._h = _Handle(ptr)
        m.source_path = None
        m.stats = None
        return m

    # ---- construction ----------------------------------------------------

    @classmethod
    def from_arrays(cls, positions, faces=None, *, offsets=None, indices=None, normals=None, uvs=None,
                    colors=None):
        """A new mesh copied from arrays.

        positions: (n, 3) float32; normals (n, 3), uvs (n, 2), colors (n, 4)
        likewise. Faces either as `faces`, an (f, k) integer array (k >= 3
        corners each) or a list of index sequences of any lengths, or as CSR
        `offsets` (f + 1, from 0) and `indices`. numpy arrays must already
        have the dtype (float32; any integer type for indices) and be
        C-contiguous; other array-likes are converted. NaN or infinite
        coordinates and indices out of range raise geo.InvalidDataError with
        the library's message; wrong types and shapes geo.InvalidArgumentError.
        """
        pos = _float_rows("positions", positions, 3, allow_none=False)
        n = pos.shape[0]
        attrs = []
        for name, value, width, bit in (("normals", normals, 3, ATTR_NORMAL), ("uvs", uvs, 2, ATTR_UV),
                                        ("colors", colors, 4, ATTR_COLOR)):
            a = _float_rows(name, value, width)
            if a is not None:
                if a.shape[0] != n:
                    raise InvalidArgumentError(f"{name}: {a.shape[0]} rows for {n} positions")
                attrs.append((name, a, bit))
        flat, per_face, csr = None, 0, None
        if faces is not None and (offsets is not None or indices is not None):
            raise InvalidArgumentError("give faces or offsets + indices, not both")
        if faces is not None:
            if isinstance(faces, np.ndarray) or _rectangular(faces):
                f = _index_array("faces", faces, 2)
                flat, per_face = f, f.shape[1]
                if f.shape[0] and per_face < 3:
                    raise InvalidDataError(f"faces: {per_face} corners per face, at least 3 needed")
            else:
                rows = [_index_array(f"faces[{i}]", r, 1) for i, r in enumerate(faces)]
                off = np.zeros(len(rows) + 1, np.uint32)
                np.cumsum([len(r) for r in rows], out=off[1:]) if rows else None
                csr = (off, np.concatenate(rows).astype(np.uint32) if rows else np.zeros(0, np.uint32))
        elif offsets is not None or indices is not None:
            if offsets is None or indices is None:
                raise InvalidArgumentError("offsets and indices go together")
            off = _index_array("offsets", offsets, 1)
            idx = _index_array("indices", indices, 1)
            if off.size == 0 or off[0] != 0 or np.any(np.diff(off.astype(np.int64)) < 0) or off[-1] != idx.size:
                raise InvalidDataError("offsets: must start at 0, not decrease and end at len(indices)")
            csr = (off, idx)
        face_count = flat.shape[0] if flat is not None else (csr[0].size - 1 if csr else 0)
        index_count = flat.size if flat is not None else (csr[1].size if csr else 0)
        if face_count > _U32_MAX or index_count > _U32_MAX:
            raise LimitError("faces: more than 2^32 - 1 faces or corners")

        m = cls()
        p = m._h.ptr
        check(lib.geo_mesh_reserve(p, n, face_count, index_count))
        if n:
            first = ctypes.c_uint32()
            check(lib.geo_mesh_add_vertices(p, n, ctypes.byref(first)))
            ctypes.memmove(p.contents.positions, pos.ctypes.data, pos.nbytes)
        for name, a, bit in attrs:
            check(lib.geo_mesh_enable_attributes(p, bit))
            if n:
                ctypes.memmove(getattr(p.contents, name), a.ctypes.data, a.nbytes)
        if flat is not None and face_count:
            check(lib.geo_mesh_add_faces(p, _u32p(flat), face_count, per_face))
        elif csr is not None:
            off, idx = csr
            if face_count and np.all(np.diff(off) == off[1]) and off[1] >= 3:
                check(lib.geo_mesh_add_faces(p, _u32p(idx), face_count, int(off[1])))
            else:
                base = idx.ctypes.data
                for f in range(face_count):
                    a, b = int(off[f]), int(off[f + 1])
                    corners = ctypes.cast(base + 4 * a, L.c_u32_p)
                    check(lib.geo_mesh_add_face(p, corners, b - a))
        check(lib.geo_mesh_check(p))
        return m

    def copy(self):
        """A deep copy (geo_mesh_copy)."""
        out = L.MeshP()
        check(lib.geo_mesh_copy(self._h.ptr, ctypes.byref(out)))
        m = Mesh._adopt(out)
        m.source_path = self.source_path
        return m

    # ---- the C side ------------------------------------------------------

    @property
    def _ptr(self):
        return self._h.ptr

    def _mutable(self):
        """The pointer for a call that may reallocate: a fresh copy when views are alive."""
        if len(self._h.views):
            out = L.MeshP()
            check(lib.geo_mesh_copy(self._h.ptr, ctypes.byref(out)))
            self._h = _Handle(out)
        return self._h.ptr

    @property
    def _s(self):
        return self._h.ptr.contents

    # ---- counts and arrays -------------------------------------------------

    @property
    def vertex_count(self):
        return self._s.vertex_count

    @property
    def face_count(self):
        return self._s.face_count

    def __len__(self):
        return self._s.vertex_count

    @property
    def is_triangles(self):
        return bool(lib.geo_mesh_is_triangles(self._h.ptr))

    @property
    def triangle_count(self):
        """Triangles of a fan triangulation of every face."""
        return int(lib.geo_mesh_triangle_count(self._h.ptr))

    def _attr(self, name, width):
        s = self._s
        ptr = getattr(s, name)
        if not ptr:
            return None
        return shared_array(self._h, ptr, (s.vertex_count, width), np.float32, True)

    @property
    def positions(self):
        """(n, 3) float32, shared with the mesh."""
        s = self._s
        return shared_array(self._h, s.positions, (s.vertex_count, 3), np.float32, True)

    @positions.setter
    def positions(self, value):
        self._set_attr("positions", value, 3, 0)

    @property
    def normals(self):
        """(n, 3) float32 shared with the mesh, or None."""
        return self._attr("normals", 3)

    @normals.setter
    def normals(self, value):
        self._set_attr("normals", value, 3, ATTR_NORMAL)

    @property
    def uvs(self):
        """(n, 2) float32 shared with the mesh, or None."""
        return self._attr("uvs", 2)

    @uvs.setter
    def uvs(self, value):
        self._set_attr("uvs", value, 2, ATTR_UV)

    @property
    def colors(self):
        """(n, 4) float32 rgba shared with the mesh, or None."""
        return self._attr("colors", 4)

    @colors.setter
    def colors(self, value):
        self._set_attr("colors", value, 4, ATTR_COLOR)

    def _set_attr(self, name, value, width, bit):
        if value is None:
            if not bit:
                raise InvalidArgumentError("positions cannot be removed")
            lib.geo_mesh_drop_attributes(self._mutable(), bit)
            return
        a = _float_rows(name, value, width, allow_none=False)
        if a.shape[0] != self.vertex_count:
            raise InvalidArgumentError(f"{name}: {a.shape[0]} rows for {self.vertex_count} vertices")
        p = self._h.ptr
        if bit and not getattr(p.contents, name):
            p = self._mutable()
            check(lib.geo_mesh_enable_attributes(p, bit))
        if a.size:
            ctypes.memmove(getattr(p.contents, name), a.ctypes.data, a.nbytes)

    @property
    def offsets(self):
        """CSR face offsets, face_count + 1 uint32 (read-only view)."""
        s = self._s
        return shared_array(self._h, s.face_offsets, (s.face_count + 1,), np.uint32, False)

    @property
    def indices(self):
        """CSR corner indices, offsets[-1] uint32 (read-only view)."""
        s = self._s
        count = s.face_offsets[s.face_count] if s.face_offsets else 0
        return shared_array(self._h, s.indices, (count,), np.uint32, False)

    @property
    def faces(self):
        """The (face_count, 3) uint32 read-only view of a triangle mesh; a
        mesh with polygons raises geo.InvalidArgumentError (use offsets and
        indices, or triangulate first)."""
        if not self.is_triangles:
            raise InvalidArgumentError("the mesh has faces of more than 3 corners: use offsets and indices, "
                                       "or geo.triangulate(mesh) first")
        s = self._s
        return shared_array(self._h, s.indices, (s.face_count, 3), np.uint32, False)

    @property
    def line_offsets(self):
        """CSR offsets of the polylines (OBJ `l`), line_count + 1 uint32 (read-only view)."""
        s = self._s
        return shared_array(self._h, s.line_offsets, (s.line_count + 1 if s.line_offsets else 0,), np.uint32,
                            False)

    @property
    def line_indices(self):
        """The polylines' vertex indices (read-only view)."""
        s = self._s
        count = s.line_offsets[s.line_count] if s.line_offsets else 0
        return shared_array(self._h, s.line_indices, (count,), np.uint32, False)

    @property
    def point_indices(self):
        """The point primitives' vertex indices (OBJ `p`, read-only view)."""
        s = self._s
        return shared_array(self._h, s.point_indices, (s.point_count,), np.uint32, False)

    @property
    def face_materials(self):
        """Per-face material ids (uint32, GEO_NO_MATERIAL = 2^32 - 1 for none; read-only view), or None."""
        s = self._s
        if not s.face_materials:
            return None
        return shared_array(self._h, s.face_materials, (s.face_count,), np.uint32, False)

    @property
    def materials(self):
        """The materials (OBJ MTL subset) as a list of dicts, copied."""
        s = self._s
        out = []
        for i in range(s.material_count):
            m = s.materials[i]
            d = {}
            for name, _ in L.Material._fields_:
                v = getattr(m, name)
                d[name] = v.decode("utf-8", "replace") if isinstance(v, bytes) else (
                    tuple(v) if isinstance(v, ctypes.Array) else v)
            out.append(d)
        return out

    @property
    def groups(self):
        """The named face ranges (OBJ g / o) as (name, first_face, face_count) tuples."""
        s = self._s
        return [((s.groups[i].name or b"").decode("utf-8", "replace"), s.groups[i].first_face,
                 s.groups[i].face_count) for i in range(s.group_count)]

    # ---- queries ---------------------------------------------------------

    def bounds(self):
        """(min, max, center, radius): the box and the bounding sphere."""
        b = L.Bounds()
        lib.geo_mesh_bounds(self._h.ptr, ctypes.byref(b))
        return (np.array(b.min, np.float32), np.array(b.max, np.float32), np.array(b.center, np.float32),
                float(b.radius))

    def area(self):
        return float(lib.geo_mesh_area(self._h.ptr))

    def volume(self):
        return float(lib.geo_mesh_volume(self._h.ptr))

    def check(self):
        """Raises geo.InvalidDataError naming the first bad index or non-finite position."""
        check(lib.geo_mesh_check(self._h.ptr))

    def __repr__(self):
        s = self._s
        attrs = [n for n in ("normals", "uvs", "colors") if getattr(s, n)]
        return (f"<geo.Mesh {s.vertex_count} vertices, {s.face_count} faces"
                f"{' (' + ', '.join(attrs) + ')' if attrs else ''}>")


def _rectangular(faces):
    try:
        lengths = {len(f) for f in faces}
    except TypeError:
        return True  # let numpy say what is wrong
    return len(lengths) <= 1
