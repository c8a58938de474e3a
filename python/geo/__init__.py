"""geo: numpy-first bindings of libgeo, the C geometry library.

A `Mesh` holds a geo_mesh; its `positions`, `normals`, `uvs`, `colors`,
`offsets`, `indices` and `faces` are numpy arrays over the library's own
memory (attributes writable, faces read-only). The functions below wrap the
public C API one to one and give the same bits as the `geo` tool:

    import geo
    mesh = geo.read("bunny.obj")
    original = mesh.copy()
    stats = geo.simplify(mesh, ratio=0.1)          # in place; SimplifyStats
    print(stats.triangles_out, geo.compare(original, mesh).hausdorff_rel)
    geo.write(mesh, "bunny_10.ply", binary=True)

Failures raise geo.Error subclasses carrying the library's message
(file:line where there is one): InvalidArgumentError, InvalidDataError
(both ValueError), IOError (an OSError), OutOfMemoryError, LimitError,
UnsupportedError. Foreign calls release the GIL (ctypes does for every call),
so long calls from several threads run in parallel.

The shared library is found from $GEO_LIBRARY, the path the build or
install recorded (geo/_config.py), a libgeo.so.0 beside the package, or the
system's library path.
"""
from ._errors import (Error, InvalidArgumentError, InvalidDataError, IOError, LimitError, OutOfMemoryError,
                      UnsupportedError)
from ._lib import LIBRARY_PATH, lib as _clib
from ._mesh import Mesh
from ._ops import (CompareStats, Info, PatchSet, ReadStats, SimplifyStats, Stats, TessellateStats, Triangulation,
                   TriangulateStats, UvStats, ValidateReport, WeldStats, compare, compute_normals, flip,
                   generate_uvs, info, measure_uvs, read, read_bytes, read_patches, read_polygon, shape, simplify,
                   simplify_levels, tessellate, transform, triangulate, triangulate_polygon, uv, validate, weld,
                   write)
from ._extra import (BspStats, CsgStats, PnStats, ProgressiveMesh, SubdivideStats, progressive, bsp_order, csg, escape_fractal, fractal_tree,
                     koch, pn_triangles, subdivide, write_image)
from ._scene import Scene, read_scene
from ._terrain import (erode_hydraulic, erode_thermal, fbm2, fbm_grid, heightfield_to_mesh, normalize, perlin2,
                       perlin3, simplex2, simplex3, spectral_slope, summarize, terrain, write_heightmap)

__version__ = _clib.geo_version_string().decode()

__all__ = [
    "Error", "InvalidArgumentError", "InvalidDataError", "IOError", "LimitError", "OutOfMemoryError",
    "UnsupportedError", "Mesh", "PatchSet", "Triangulation", "Stats", "Info", "ReadStats", "SimplifyStats",
    "CompareStats", "UvStats", "ValidateReport", "WeldStats", "TriangulateStats", "TessellateStats",
    "read", "read_bytes", "write", "info", "validate", "weld", "compute_normals", "transform", "flip",
    "triangulate", "shape", "simplify", "simplify_levels", "compare", "generate_uvs", "uv", "measure_uvs",
    "triangulate_polygon", "read_polygon", "read_patches", "tessellate", "terrain", "normalize", "summarize",
    "erode_thermal", "erode_hydraulic", "spectral_slope", "heightfield_to_mesh", "write_heightmap", "perlin2",
    "perlin3", "simplex2", "simplex3", "fbm2", "fbm_grid", "subdivide", "pn_triangles", "bsp_order", "csg", "koch",
    "fractal_tree", "escape_fractal", "write_image", "progressive", "ProgressiveMesh", "Scene", "read_scene", "SubdivideStats", "PnStats", "BspStats", "CsgStats",
    "LIBRARY_PATH", "__version__",
]
