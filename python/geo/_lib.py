"""The C side of the binding: finding libgeo.so, the structs of the public
headers as ctypes structures, and the prototypes of the functions used.

ctypes over the library's public C ABI, rather than cffi or a compiled
extension: it is in the standard library, so the package is pure Python,
needs no compiler, no generated code and no package beyond numpy on the
user's machine, and `pip install ./python` works offline. Every struct below
mirrors one in libgeo/include/geo/*.h field for field; the test
tests/test_layout.py compiles a C file from these definitions and checks
each size and offset against the compiler's, so a header change that is not
mirrored here fails the tests instead of corrupting memory.

ctypes releases the GIL for the duration of every foreign call (CDLL, not
PyDLL), so long calls (simplify, compare, terrain, tessellate) run in
parallel from several Python threads. libgeo is reentrant and its error
message is per thread, and geo_last_error() is read on the calling thread
right after the failing call.
"""
import ctypes
import ctypes.util
import os
from ctypes import (POINTER, Structure, c_bool, c_char, c_char_p, c_double, c_float, c_int, c_int64, c_size_t,
                    c_uint32, c_uint64, c_void_p)

c_enum = c_int  # C enums are int-sized on the platforms libgeo supports
c_float_p = POINTER(c_float)
c_double_p = POINTER(c_double)
c_u32_p = POINTER(c_uint32)


def _candidates():
    env = os.environ.get("GEO_LIBRARY")
    if env:
        yield env
        return
    try:
        from . import _config  # written by the CMake build / install
        if getattr(_config, "LIBRARY", None):
            yield _config.LIBRARY
    except ImportError:
        pass
    here = os.path.dirname(os.path.abspath(__file__))
    for name in ("libgeo.so.0", "libgeo.so"):
        yield os.path.join(here, name)
    found = ctypes.util.find_library("geo")
    if found:
        yield found
    yield "libgeo.so.0"


def _load():
    errors = []
    for path in _candidates():
        if os.path.isabs(path) and not os.path.exists(path):
            errors.append(f"{path}: no such file")
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            errors.append(str(e))
    raise ImportError("geo: cannot load the libgeo shared library (set GEO_LIBRARY to its path): "
                      + "; ".join(errors))


lib, LIBRARY_PATH = _load()


class Allocator(Structure):
    _fields_ = [("allocate", c_void_p), ("reallocate", c_void_p), ("deallocate", c_void_p), ("user", c_void_p)]


# ---- mesh.h ----------------------------------------------------------------

class Group(Structure):
    _fields_ = [("name", c_char_p), ("first_face", c_uint32), ("face_count", c_uint32)]


class Material(Structure):
    _fields_ = [("name", c_char_p), ("ambient", c_float * 3), ("diffuse", c_float * 3), ("specular", c_float * 3),
                ("emissive", c_float * 3), ("shininess", c_float), ("opacity", c_float), ("ior", c_float),
                ("illum", c_int), ("map_ambient", c_char_p), ("map_diffuse", c_char_p), ("map_specular", c_char_p),
                ("map_shininess", c_char_p), ("map_opacity", c_char_p), ("map_bump", c_char_p)]


class MeshStruct(Structure):
    _fields_ = [("vertex_count", c_uint32), ("positions", c_float_p), ("normals", c_float_p), ("uvs", c_float_p),
                ("colors", c_float_p), ("vertex_origin", c_u32_p),
                ("face_count", c_uint32), ("face_offsets", c_u32_p), ("indices", c_u32_p),
                ("face_materials", c_u32_p), ("face_smoothing", c_u32_p),
                ("line_count", c_uint32), ("line_offsets", c_u32_p), ("line_indices", c_u32_p),
                ("point_count", c_uint32), ("point_indices", c_u32_p),
                ("group_count", c_uint32), ("groups", POINTER(Group)),
                ("material_count", c_uint32), ("materials", POINTER(Material)), ("material_library", c_char_p),
                ("vertex_capacity", c_uint32), ("face_capacity", c_uint32), ("index_capacity", c_uint32),
                ("line_capacity", c_uint32), ("line_index_capacity", c_uint32), ("point_capacity", c_uint32),
                ("group_capacity", c_uint32), ("material_capacity", c_uint32),
                ("allocator", POINTER(Allocator))]


MeshP = POINTER(MeshStruct)


class Bounds(Structure):
    _fields_ = [("min", c_float * 3), ("max", c_float * 3), ("center", c_float * 3), ("radius", c_float)]


class MeshReport(Structure):
    _fields_ = [("vertices", c_uint32), ("faces", c_uint32), ("edges", c_uint64), ("boundary_edges", c_uint64),
                ("nonmanifold_edges", c_uint64), ("inconsistent_edges", c_uint64),
                ("nonmanifold_vertices", c_uint32), ("unreferenced_vertices", c_uint32),
                ("degenerate_faces", c_uint32), ("duplicate_faces", c_uint32), ("components", c_uint32),
                ("euler", c_int64), ("closed", c_bool), ("manifold", c_bool), ("oriented", c_bool)]


class WeldOptions(Structure):
    _fields_ = [("epsilon", c_float), ("positions_only", c_bool), ("keep_degenerate", c_bool)]


class WeldStats(Structure):
    _fields_ = [("vertices_before", c_uint32), ("vertices_after", c_uint32), ("faces_dropped", c_uint32)]


class NormalOptions(Structure):
    _fields_ = [("weight", c_enum), ("crease_angle_degrees", c_float)]


# ---- io.h ------------------------------------------------------------------

class ReadOptions(Structure):
    _fields_ = [("format", c_enum), ("allocator", POINTER(Allocator)), ("skip_materials", c_bool),
                ("memory_limit", c_uint64)]


GEO_MAX_WARNINGS = 8


class ReadStats(Structure):
    _fields_ = [("format", c_enum), ("bytes", c_uint64), ("lines", c_uint64), ("positions", c_uint64),
                ("texcoords", c_uint64), ("normals", c_uint64), ("faces", c_uint64), ("lines_elements", c_uint64),
                ("points", c_uint64), ("welded_vertices", c_uint32), ("warning_count", c_uint32),
                ("warnings", (c_char * 256) * GEO_MAX_WARNINGS)]


WriteWarningHook = ctypes.CFUNCTYPE(None, c_void_p, c_char_p)


class WriteOptions(Structure):
    _fields_ = [("format", c_enum), ("binary", c_bool), ("big_endian", c_bool), ("no_normals", c_bool),
                ("no_uvs", c_bool), ("no_colors", c_bool), ("no_materials", c_bool),
                ("temp_file_hook", c_void_p), ("temp_file_user", c_void_p),
                ("warning_hook", WriteWarningHook), ("warning_user", c_void_p), ("source_path", c_char_p)]


# ---- lod.h -----------------------------------------------------------------

class LodOptions(Structure):
    _fields_ = [("mode", c_enum), ("target_triangles", c_uint64), ("target_ratio", c_double),
                ("max_error", c_double), ("lock_border", c_bool), ("border_weight", c_float),
                ("keep_seams_free", c_bool), ("attribute_weights", c_float * 3)]


class LodStats(Structure):
    _fields_ = [("triangles_in", c_uint64), ("triangles_out", c_uint64), ("triangles_target", c_uint64),
                ("vertices_in", c_uint32), ("vertices_out", c_uint32), ("collapses", c_uint32),
                ("rejected_flip", c_uint32), ("rejected_topology", c_uint32), ("repaired_folds", c_uint32),
                ("locked_vertices", c_uint32), ("error", c_double), ("error_relative", c_double),
                ("seconds", c_double)]


# ---- compare.h -------------------------------------------------------------

class CompareOptions(Structure):
    _fields_ = [("samples", c_uint32), ("seed", c_uint64)]


class CompareStats(Structure):
    _fields_ = [("hausdorff", c_double), ("hausdorff_a_to_b", c_double), ("hausdorff_b_to_a", c_double),
                ("mean", c_double), ("rms", c_double), ("diag", c_double), ("hausdorff_rel", c_double),
                ("mean_rel", c_double), ("rms_rel", c_double), ("flips", c_uint32), ("manifold_a", c_bool),
                ("manifold_b", c_bool), ("samples_a", c_uint32), ("samples_b", c_uint32), ("seconds", c_double)]


# ---- uv.h ------------------------------------------------------------------

class UvOptions(Structure):
    _fields_ = [("map", c_enum), ("axis", c_float * 3), ("has_center", c_bool), ("center", c_float * 3),
                ("scale", c_float * 2), ("offset", c_float * 2), ("no_seams", c_bool)]


class UvStats(Structure):
    _fields_ = [("vertices_before", c_uint32), ("vertices_after", c_uint32), ("duplicated_vertices", c_uint32),
                ("seam_vertices", c_uint32), ("pole_vertices", c_uint32), ("seam_faces", c_uint32),
                ("pierced_faces", c_uint32), ("axis_points", c_uint32), ("max_u_span", c_double),
                ("max_v_span", c_double), ("stretch_l2", c_double), ("stretch_linf", c_double),
                ("area_distortion", c_double), ("flipped_faces", c_uint32), ("degenerate_uv_faces", c_uint32)]


# ---- shapes.h --------------------------------------------------------------

class ShapeOptions(Structure):
    _fields_ = [("segments", c_uint32), ("rings", c_uint32), ("level", c_uint32), ("radius", c_float),
                ("radii", c_float * 3), ("major_radius", c_float), ("minor_radius", c_float), ("height", c_float),
                ("size", c_float * 3), ("seams", c_bool), ("no_caps", c_bool), ("max_vertices", c_uint32),
                ("allocator", POINTER(Allocator))]


# ---- noise.h / terrain.h / raster.h ---------------------------------------------

class FbmOptions(Structure):
    _fields_ = [("kind", c_enum), ("basis", c_enum), ("octaves", c_uint32), ("lacunarity", c_float),
                ("gain", c_float), ("no_octave_offsets", c_bool), ("period", c_uint32)]


class Heightfield(Structure):
    _fields_ = [("width", c_uint32), ("height", c_uint32), ("data", c_float_p), ("allocator", POINTER(Allocator)),
                ("block", c_void_p), ("block_bytes", c_size_t)]


HeightfieldP = POINTER(Heightfield)


class HeightfieldSummary(Structure):
    _fields_ = [("min", c_float), ("max", c_float), ("mean", c_double)]


class ThermalOptions(Structure):
    _fields_ = [("iterations", c_uint32), ("talus", c_float), ("rate", c_float)]


class HydraulicOptions(Structure):
    _fields_ = [("droplets", c_uint32), ("max_steps", c_uint32), ("inertia", c_float), ("capacity", c_float),
                ("erosion", c_float), ("deposition", c_float), ("evaporation", c_float), ("min_slope", c_float),
                ("seed", c_uint32)]


class TerrainOptions(Structure):
    _fields_ = [("method", c_enum), ("size", c_uint32), ("seed", c_uint32), ("beta", c_float),
                ("roughness", c_float), ("frequency", c_float), ("fbm", FbmOptions), ("tile", c_bool),
                ("reject_bad_size", c_bool), ("memory_limit", c_uint64), ("allocator", POINTER(Allocator))]


class TerrainStats(Structure):
    _fields_ = [("requested_size", c_uint32), ("width", c_uint32), ("height", c_uint32),
                ("size_rounded", c_bool), ("warning", c_char * 160), ("bytes", c_uint64)]


class TerrainMeshOptions(Structure):
    _fields_ = [("cell_size", c_float), ("height_scale", c_float), ("memory_limit", c_uint64)]


class Image(Structure):
    _fields_ = [("width", c_uint32), ("height", c_uint32), ("channels", c_uint32), ("type", c_enum),
                ("stride", c_size_t), ("data", c_void_p), ("allocator", POINTER(Allocator))]


ImageP = POINTER(Image)

# ---- polygon.h -------------------------------------------------------------

class TriangulateOptions(Structure):
    _fields_ = [("method", c_enum), ("strict", c_bool), ("allocator", POINTER(Allocator))]


class TriangulateStats(Structure):
    _fields_ = [("polygons", c_uint64), ("triangles", c_uint64), ("degenerate", c_uint64), ("nonplanar", c_uint64),
                ("steiner_points", c_uint64), ("fallbacks", c_uint64), ("area_before", c_double),
                ("area_after", c_double), ("deviation", c_double), ("seconds", c_double),
                ("surface_area_after", c_double), ("nonplanar_area", c_double),
                ("nonplanar_surface_area", c_double), ("budget_fallbacks", c_uint64), ("fallback_method", c_enum),
                ("crossing_fallbacks", c_uint64), ("warning_count", c_uint32),
                ("warnings", (c_char * 160) * 8)]


class Polygon2d(Structure):
    _fields_ = [("xy", c_double_p), ("ring_offsets", c_u32_p), ("ring_count", c_uint32)]


class Triangulation(Structure):
    _fields_ = [("triangle_count", c_uint32), ("triangles", c_u32_p), ("point_count", c_uint32),
                ("points", c_double_p), ("allocator", POINTER(Allocator)), ("triangles_bytes", c_size_t),
                ("points_bytes", c_size_t)]


# ---- patch.h ---------------------------------------------------------------

class PatchSetStruct(Structure):
    _fields_ = [("patch_count", c_uint32), ("control", c_double_p), ("allocator", POINTER(Allocator))]


PatchSetP = POINTER(PatchSetStruct)


class TessellateOptions(Structure):
    _fields_ = [("level", c_uint32), ("tolerance", c_double), ("method", c_enum), ("no_normals", c_bool),
                ("uvs", c_bool), ("no_weld", c_bool), ("quads", c_bool), ("flip", c_bool),
                ("max_vertices", c_uint64), ("memory_limit", c_uint64)]


class TessellateStats(Structure):
    _fields_ = [("points_evaluated", c_uint64), ("vertices", c_uint32), ("faces", c_uint32),
                ("degenerate_faces_dropped", c_uint32), ("degenerate_normals", c_uint32), ("min_steps", c_uint32),
                ("max_steps", c_uint32), ("seconds", c_double)]


# Every struct mirrored above, by its C name (for tests/test_layout.py).
STRUCTS = {
    "geo_allocator": Allocator, "geo_group": Group, "geo_material": Material, "geo_mesh": MeshStruct,
    "geo_bounds": Bounds, "geo_mesh_report": MeshReport, "geo_weld_options": WeldOptions,
    "geo_weld_stats": WeldStats, "geo_normal_options": NormalOptions, "geo_read_options": ReadOptions,
    "geo_read_stats": ReadStats, "geo_write_options": WriteOptions, "geo_lod_options": LodOptions,
    "geo_lod_stats": LodStats, "geo_compare_options": CompareOptions, "geo_compare_stats": CompareStats,
    "geo_uv_options": UvOptions, "geo_uv_stats": UvStats, "geo_shape_options": ShapeOptions,
    "geo_fbm_options": FbmOptions, "geo_heightfield": Heightfield, "geo_heightfield_summary": HeightfieldSummary,
    "geo_thermal_options": ThermalOptions, "geo_hydraulic_options": HydraulicOptions,
    "geo_terrain_options": TerrainOptions, "geo_terrain_stats": TerrainStats,
    "geo_terrain_mesh_options": TerrainMeshOptions, "geo_image": Image,
    "geo_triangulate_options": TriangulateOptions, "geo_triangulate_stats": TriangulateStats,
    "geo_polygon2d": Polygon2d, "geo_triangulation": Triangulation, "geo_patch_set": PatchSetStruct,
    "geo_tessellate_options": TessellateOptions, "geo_tessellate_stats": TessellateStats,
}

# ---- prototypes ------------------------------------------------------------

S = c_enum  # geo_status
_PROTOS = {
    "geo_last_error": (c_char_p, []),
    "geo_status_name": (c_char_p, [S]),
    "geo_version_string": (c_char_p, []),
    "geo_cpu_seconds": (c_double, []),
    # mesh.h
    "geo_mesh_create": (S, [c_void_p, POINTER(MeshP)]),
    "geo_mesh_destroy": (None, [MeshP]),
    "geo_mesh_copy": (S, [MeshP, POINTER(MeshP)]),
    "geo_mesh_reserve": (S, [MeshP, c_uint32, c_uint32, c_uint32]),
    "geo_mesh_enable_attributes": (S, [MeshP, c_uint32]),
    "geo_mesh_drop_attributes": (None, [MeshP, c_uint32]),
    "geo_mesh_add_vertices": (S, [MeshP, c_uint32, c_u32_p]),
    "geo_mesh_add_faces": (S, [MeshP, c_u32_p, c_uint32, c_uint32]),
    "geo_mesh_add_face": (S, [MeshP, c_u32_p, c_uint32]),
    "geo_mesh_append": (S, [MeshP, MeshP]),
    "geo_mesh_is_triangles": (c_bool, [MeshP]),
    "geo_mesh_triangle_count": (c_uint64, [MeshP]),
    "geo_mesh_bounds": (None, [MeshP, POINTER(Bounds)]),
    "geo_mesh_diagonal": (c_double, [MeshP]),
    "geo_mesh_area": (c_double, [MeshP]),
    "geo_mesh_volume": (c_double, [MeshP]),
    "geo_mesh_check": (S, [MeshP]),
    "geo_mesh_validate": (S, [MeshP, POINTER(MeshReport)]),
    "geo_mesh_triangulate_fan": (S, [MeshP]),
    "geo_weld_options_default": (WeldOptions, []),
    "geo_mesh_weld": (S, [MeshP, POINTER(WeldOptions), c_u32_p, POINTER(WeldStats)]),
    "geo_mesh_remove_unreferenced": (S, [MeshP, c_u32_p]),
    "geo_normal_options_default": (NormalOptions, []),
    "geo_normal_weight_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_mesh_compute_normals": (S, [MeshP, POINTER(NormalOptions)]),
    "geo_mesh_transform": (S, [MeshP, c_float * 16]),
    "geo_mesh_flip": (None, [MeshP]),
    # io.h
    "geo_format_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_format_name": (c_char_p, [c_enum]),
    "geo_read_options_default": (ReadOptions, []),
    "geo_mesh_read": (S, [c_char_p, POINTER(ReadOptions), POINTER(MeshP), POINTER(ReadStats)]),
    "geo_mesh_read_memory": (S, [c_void_p, c_size_t, c_char_p, POINTER(ReadOptions), POINTER(MeshP),
                                 POINTER(ReadStats)]),
    "geo_write_options_default": (WriteOptions, []),
    "geo_mesh_write": (S, [c_char_p, MeshP, POINTER(WriteOptions)]),
    # lod.h
    "geo_lod_options_default": (LodOptions, []),
    "geo_lod_mode_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_lod_simplify": (S, [MeshP, POINTER(LodOptions), POINTER(LodStats)]),
    "geo_lod_simplify_levels": (S, [MeshP, POINTER(LodOptions), c_double_p, c_uint32, POINTER(MeshP),
                                    POINTER(LodStats)]),
    # compare.h
    "geo_compare_options_default": (CompareOptions, []),
    "geo_mesh_compare": (S, [MeshP, MeshP, POINTER(CompareOptions), POINTER(CompareStats)]),
    # uv.h
    "geo_uv_options_default": (UvOptions, []),
    "geo_uv_map_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_mesh_generate_uvs": (S, [MeshP, POINTER(UvOptions), POINTER(UvStats)]),
    "geo_uv_measure": (S, [MeshP, POINTER(UvStats)]),
    # shapes.h
    "geo_shape_options_default": (ShapeOptions, []),
    "geo_shape_kind_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_shape_create": (S, [c_enum, POINTER(ShapeOptions), POINTER(MeshP)]),
    # noise.h
    "geo_perlin2": (c_float, [c_float, c_float, c_uint32]),
    "geo_perlin3": (c_float, [c_float, c_float, c_float, c_uint32]),
    "geo_simplex2": (c_float, [c_float, c_float, c_uint32]),
    "geo_simplex3": (c_float, [c_float, c_float, c_float, c_uint32]),
    "geo_fbm_options_default": (FbmOptions, []),
    "geo_fbm_options_resolve": (S, [POINTER(FbmOptions), POINTER(FbmOptions)]),
    "geo_fbm2": (c_float, [c_float, c_float, POINTER(FbmOptions), c_uint32]),
    "geo_fbm2_grid": (S, [c_void_p, c_float, c_float, c_float, c_float, c_uint32, c_uint32, POINTER(FbmOptions),
                          c_uint32, c_float_p, c_size_t]),
    # terrain.h
    "geo_heightfield_create": (S, [c_void_p, c_uint32, c_uint32, c_uint64, POINTER(HeightfieldP)]),
    "geo_heightfield_destroy": (None, [HeightfieldP]),
    "geo_heightfield_summarize": (None, [HeightfieldP, POINTER(HeightfieldSummary)]),
    "geo_heightfield_normalize": (None, [HeightfieldP, c_float, c_float]),
    "geo_terrain_options_default": (TerrainOptions, []),
    "geo_terrain_method_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_terrain_generate": (S, [POINTER(TerrainOptions), POINTER(HeightfieldP), POINTER(TerrainStats)]),
    "geo_terrain_erode_thermal": (S, [HeightfieldP, POINTER(ThermalOptions)]),
    "geo_terrain_erode_hydraulic": (S, [HeightfieldP, POINTER(HydraulicOptions)]),
    "geo_heightfield_to_mesh": (S, [HeightfieldP, POINTER(TerrainMeshOptions), POINTER(MeshP)]),
    "geo_heightfield_spectral_slope": (S, [HeightfieldP, c_uint32, c_bool, c_double_p]),
    # raster.h
    "geo_image_from_floats": (S, [c_float_p, c_uint32, c_uint32, c_float, c_float, c_enum, POINTER(ImageP)]),
    "geo_image_format_from_path": (c_enum, [c_char_p]),
    "geo_image_write": (S, [c_char_p, ImageP, c_enum]),
    "geo_image_destroy": (None, [ImageP]),
    # polygon.h
    "geo_triangulate_method_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_polygon2d_triangulate": (S, [POINTER(Polygon2d), POINTER(TriangulateOptions), POINTER(Triangulation),
                                      POINTER(TriangulateStats)]),
    "geo_triangulation_free": (None, [POINTER(Triangulation)]),
    "geo_polygon2d_parse_json": (S, [c_char_p, c_size_t, c_char_p, POINTER(c_double_p), POINTER(c_u32_p),
                                     c_u32_p]),
    "geo_mesh_triangulate": (S, [MeshP, POINTER(TriangulateOptions), POINTER(TriangulateStats)]),
    # patch.h / curve.h
    "geo_eval_method_from_name": (S, [c_char_p, POINTER(c_enum)]),
    "geo_patch_set_create": (S, [c_void_p, c_uint32, POINTER(PatchSetP)]),
    "geo_patch_set_destroy": (None, [PatchSetP]),
    "geo_patch_set_read": (S, [c_char_p, c_void_p, POINTER(PatchSetP)]),
    "geo_patch_set_read_memory": (S, [c_void_p, c_size_t, c_char_p, c_void_p, POINTER(PatchSetP)]),
    "geo_patch_set_example": (S, [c_void_p, POINTER(PatchSetP)]),
    "geo_tessellate_options_default": (TessellateOptions, []),
    "geo_patch_set_tessellate": (S, [PatchSetP, POINTER(TessellateOptions), POINTER(MeshP),
                                     POINTER(TessellateStats)]),
}

for _name, (_res, _args) in _PROTOS.items():
    _f = getattr(lib, _name)
    _f.restype = _res
    _f.argtypes = _args

# The C library's free(), for the arrays geo_polygon2d_parse_json allocates with malloc.
_libc = ctypes.CDLL(None)
libc_free = _libc.free
libc_free.restype = None
libc_free.argtypes = [c_void_p]
