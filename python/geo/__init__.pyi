# Type stubs of the geo package (numpy-first bindings of libgeo).
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike]
_F32 = npt.NDArray[np.float32]
_F64 = npt.NDArray[np.float64]
_U32 = npt.NDArray[np.uint32]
_ArrayLike = npt.ArrayLike

__version__: str
LIBRARY_PATH: str

class Error(Exception):
    status: Optional[int]
    status_name: str
    message: str
class InvalidArgumentError(Error, ValueError): ...
class InvalidDataError(Error, ValueError): ...
class IOError(Error, OSError): ...
class OutOfMemoryError(Error, MemoryError): ...
class LimitError(Error): ...
class UnsupportedError(Error, NotImplementedError): ...

class Stats:
    def as_dict(self) -> Dict[str, Any]: ...
    def __getattr__(self, name: str) -> Any: ...

class SimplifyStats(Stats):
    triangles_in: int
    triangles_out: int
    triangles_target: int
    vertices_in: int
    vertices_out: int
    collapses: int
    rejected_flip: int
    rejected_topology: int
    repaired_folds: int
    locked_vertices: int
    error: float
    error_relative: float
    seconds: float

class CompareStats(Stats):
    hausdorff: float
    hausdorff_a_to_b: float
    hausdorff_b_to_a: float
    mean: float
    rms: float
    diag: float
    hausdorff_rel: float
    mean_rel: float
    rms_rel: float
    flips: int
    manifold_a: bool
    manifold_b: bool
    samples_a: int
    samples_b: int
    seconds: float

class UvStats(Stats):
    vertices_before: int
    vertices_after: int
    duplicated_vertices: int
    seam_vertices: int
    pole_vertices: int
    seam_faces: int
    pierced_faces: int
    axis_points: int
    max_u_span: float
    max_v_span: float
    stretch_l2: float
    stretch_linf: float
    area_distortion: float
    flipped_faces: int
    degenerate_uv_faces: int

class WeldStats(Stats):
    vertices_before: int
    vertices_after: int
    faces_dropped: int

class ValidateReport(Stats):
    vertices: int
    faces: int
    edges: int
    boundary_edges: int
    nonmanifold_edges: int
    inconsistent_edges: int
    nonmanifold_vertices: int
    unreferenced_vertices: int
    degenerate_faces: int
    duplicate_faces: int
    components: int
    euler: int
    closed: bool
    manifold: bool
    oriented: bool

class ReadStats(Stats):
    format: str
    bytes: int
    lines: int
    welded_vertices: int
    warning_count: int
    warnings: List[str]

class TriangulateStats(Stats):
    polygons: int
    triangles: int
    degenerate: int
    area_before: float
    area_after: float
    deviation: float
    seconds: float
    warning_count: int
    warnings: List[str]

class TessellateStats(Stats):
    points_evaluated: int
    vertices: int
    faces: int
    degenerate_faces_dropped: int
    degenerate_normals: int
    min_steps: int
    max_steps: int
    seconds: float

class Info(Stats):
    vertices: int
    faces: int
    triangles: int
    is_triangles: bool
    min: Tuple[float, float, float]
    max: Tuple[float, float, float]
    center: Tuple[float, float, float]
    radius: float
    diagonal: float
    area: float
    volume: float

class Mesh:
    source_path: Optional[str]
    stats: Optional[Stats]
    def __init__(self) -> None: ...
    @classmethod
    def from_arrays(cls, positions: _ArrayLike, faces: Optional[Union[_ArrayLike, Sequence[Sequence[int]]]] = ...,
                    *, offsets: Optional[_ArrayLike] = ..., indices: Optional[_ArrayLike] = ...,
                    normals: Optional[_ArrayLike] = ..., uvs: Optional[_ArrayLike] = ...,
                    colors: Optional[_ArrayLike] = ...) -> "Mesh": ...
    def copy(self) -> "Mesh": ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    @property
    def is_triangles(self) -> bool: ...
    positions: _F32
    normals: Optional[_F32]
    uvs: Optional[_F32]
    colors: Optional[_F32]
    @property
    def offsets(self) -> _U32: ...
    @property
    def indices(self) -> _U32: ...
    @property
    def faces(self) -> _U32: ...
    @property
    def line_offsets(self) -> _U32: ...
    @property
    def line_indices(self) -> _U32: ...
    @property
    def point_indices(self) -> _U32: ...
    @property
    def face_materials(self) -> Optional[_U32]: ...
    @property
    def materials(self) -> List[Dict[str, Any]]: ...
    @property
    def groups(self) -> List[Tuple[str, int, int]]: ...
    def bounds(self) -> Tuple[_F32, _F32, _F32, float]: ...
    def area(self) -> float: ...
    def volume(self) -> float: ...
    def check(self) -> None: ...
    def __len__(self) -> int: ...

class PatchSet:
    @classmethod
    def read(cls, path: _Path) -> "PatchSet": ...
    @classmethod
    def example(cls) -> "PatchSet": ...
    @classmethod
    def from_array(cls, control: _ArrayLike) -> "PatchSet": ...
    @property
    def control(self) -> _F64: ...
    def __len__(self) -> int: ...

class Triangulation:
    points: _F64
    triangles: _U32
    stats: TriangulateStats
    def to_mesh(self) -> Mesh: ...

def read(path: _Path, *, format: Optional[str] = ..., skip_materials: bool = ..., memory_limit: int = ...) -> Mesh: ...
def read_bytes(data: bytes, *, format: str, name: str = ..., skip_materials: bool = ...,
               memory_limit: int = ...) -> Mesh: ...
def write(mesh: Mesh, path: _Path, *, format: Optional[str] = ..., binary: bool = ..., big_endian: bool = ...,
          normals: bool = ..., uvs: bool = ..., colors: bool = ..., materials: bool = ...,
          source_path: Optional[_Path] = ...) -> List[str]: ...
def info(mesh: Mesh) -> Info: ...
def validate(mesh: Mesh) -> ValidateReport: ...
def weld(mesh: Mesh, *, epsilon: float = ..., positions_only: bool = ..., keep_degenerate: bool = ...) -> WeldStats: ...
def compute_normals(mesh: Mesh, *, weight: str = ..., crease_angle: float = ...) -> None: ...
def transform(mesh: Mesh, matrix: _ArrayLike) -> None: ...
def flip(mesh: Mesh) -> None: ...
def triangulate(mesh: Mesh, *, method: str = ...) -> TriangulateStats: ...
def shape(kind: str, *, segments: int = ..., rings: int = ..., level: Optional[int] = ..., radius: float = ...,
          radii: Optional[Sequence[float]] = ..., major_radius: float = ..., minor_radius: float = ...,
          height: float = ..., size: Optional[Sequence[float]] = ..., seams: bool = ..., caps: bool = ...,
          max_vertices: int = ...) -> Mesh: ...
def simplify(mesh: Mesh, *, ratio: Optional[float] = ..., triangles: Optional[int] = ..., error: Optional[float] = ...,
             mode: str = ..., lock_border: bool = ..., border_weight: float = ..., keep_seams_free: bool = ...,
             attribute_weights: Optional[Union[Mapping[str, float], Sequence[float]]] = ...) -> SimplifyStats: ...
def simplify_levels(mesh: Mesh, ratios: Sequence[float], *, mode: str = ..., lock_border: bool = ...,
                    border_weight: float = ..., keep_seams_free: bool = ...,
                    attribute_weights: Optional[Union[Mapping[str, float], Sequence[float]]] = ...
                    ) -> List[Tuple[Mesh, SimplifyStats]]: ...
def compare(a: Mesh, b: Mesh, *, samples: int = ..., seed: int = ...) -> CompareStats: ...
def generate_uvs(mesh: Mesh, map: str = ..., *, axis: Optional[Sequence[float]] = ...,
                 center: Optional[Sequence[float]] = ..., scale: Optional[Sequence[float]] = ...,
                 offset: Optional[Sequence[float]] = ..., seams: bool = ...) -> UvStats: ...
uv = generate_uvs
def measure_uvs(mesh: Mesh) -> UvStats: ...
def triangulate_polygon(rings: Sequence[_ArrayLike], *, method: str = ..., strict: bool = ...) -> Triangulation: ...
def read_polygon(path: _Path) -> List[_F64]: ...
def read_patches(path: _Path) -> PatchSet: ...
def tessellate(patches: PatchSet, *, level: Optional[int] = ..., tolerance: float = ..., method: str = ...,
               flip: bool = ..., quads: bool = ..., normals: bool = ..., uvs: bool = ..., weld: bool = ...,
               max_vertices: int = ..., memory_limit: int = ...) -> Mesh: ...
def terrain(method: str = ..., *, size: int = ..., seed: int = ..., beta: float = ..., roughness: float = ...,
            frequency: float = ..., octaves: int = ..., lacunarity: float = ..., gain: float = ..., tile: bool = ...,
            strict_size: bool = ..., memory_limit: int = ...) -> _F32: ...
def normalize(field: _F32, lo: float = ..., hi: float = ...) -> _F32: ...
def summarize(field: _F32) -> Tuple[float, float, float]: ...
def erode_thermal(field: _F32, *, iterations: int = ..., talus: float = ..., rate: float = ...) -> _F32: ...
def erode_hydraulic(field: _F32, *, droplets: int = ..., max_steps: int = ..., inertia: float = ...,
                    capacity: float = ..., erosion: float = ..., deposition: float = ..., evaporation: float = ...,
                    min_slope: float = ..., seed: int = ...) -> _F32: ...
def spectral_slope(field: _F32, n: Optional[int] = ..., *, window: bool = ...) -> float: ...
def heightfield_to_mesh(field: _F32, *, cell_size: float = ..., height_scale: float = ...,
                        memory_limit: int = ...) -> Mesh: ...
def write_heightmap(path: _Path, field: _F32, lo: Optional[float] = ..., hi: Optional[float] = ...) -> None: ...
def perlin2(x: _ArrayLike, y: _ArrayLike, seed: int = ...) -> Union[float, _F32]: ...
def perlin3(x: _ArrayLike, y: _ArrayLike, z: _ArrayLike, seed: int = ...) -> Union[float, _F32]: ...
def simplex2(x: _ArrayLike, y: _ArrayLike, seed: int = ...) -> Union[float, _F32]: ...
def simplex3(x: _ArrayLike, y: _ArrayLike, z: _ArrayLike, seed: int = ...) -> Union[float, _F32]: ...
def fbm2(x: _ArrayLike, y: _ArrayLike, seed: int = ..., **options: Any) -> Union[float, _F32]: ...
def fbm_grid(width: int, height: int, *, x0: float = ..., dx: float = ..., y0: float = ..., dy: float = ...,
             seed: int = ..., kind: str = ..., basis: str = ..., octaves: int = ..., lacunarity: float = ...,
             gain: float = ..., octave_offsets: bool = ..., period: int = ...,
             out: Optional[_F32] = ...) -> _F32: ...

class SubdivideStats(Stats):
    vertices: int
    faces: int
    estimated_faces: int
    backend: str
    seconds: float

class PnStats(Stats):
    triangles_in: int
    points_evaluated: int
    vertices: int
    faces: int
    seconds: float

class BspStats(Stats):
    input_polygons: int
    fragments: int
    splits: int
    nodes: int
    growth: float
    max_depth: int
    seconds: float

class CsgStats(Stats):
    polygons_a: int
    polygons_b: int
    polygons_out: int
    volume_a: float
    volume_b: float
    volume_out: float
    seconds: float

def subdivide(mesh: Mesh, *, scheme: str = ..., level: int = ..., limit: bool = ..., backend: str = ...,
              max_faces: int = ..., memory_limit: int = ...) -> Mesh: ...
def pn_triangles(mesh: Mesh, *, level: int = ..., linear_normals: bool = ..., normals: bool = ...,
                 max_vertices: int = ..., memory_limit: int = ...) -> Mesh: ...
def bsp_order(mesh: Mesh, eye: Sequence[float], *, front_to_back: bool = ..., strategy: str = ..., seed: int = ...,
              epsilon: float = ...) -> Mesh: ...
def csg(op: str, a: Mesh, b: Mesh, *, backend: str = ..., strategy: str = ..., seed: int = ...,
        epsilon: float = ...) -> Mesh: ...
def koch(depth: int, *, snowflake: bool = ...) -> Mesh: ...
def fractal_tree(*, depth: int = ..., seed: int = ..., branches: int = ..., length_ratio: float = ...,
                 radius_ratio: float = ..., spread: float = ..., randomness: float = ..., sides: int = ...,
                 leaves: bool = ..., leaf_size: float = ..., memory_limit: int = ...) -> Mesh: ...
def escape_fractal(*, width: int = ..., height: int = ..., center: Sequence[float] = ..., scale: float = ...,
                   max_iterations: int = ..., radius: float = ..., julia: bool = ..., c: Sequence[float] = ...,
                   memory_limit: int = ...) -> npt.NDArray[np.uint8]: ...
def write_image(path: _Path, image: npt.NDArray[Any]) -> None: ...

class ProgressiveMesh:
    stats: Optional[SimplifyStats]
    @classmethod
    def read(cls, path: _Path) -> "ProgressiveMesh": ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def base_vertices(self) -> int: ...
    @property
    def collapse_to(self) -> _U32: ...
    @property
    def face_level(self) -> _U32: ...
    @property
    def mesh(self) -> Mesh: ...
    def triangle_count(self, vertex_count: int) -> int: ...
    def extract(self, vertex_count: int) -> Mesh: ...
    def write(self, path: _Path) -> None: ...

def progressive(mesh: Mesh, *, ratio: Optional[float] = ..., triangles: Optional[int] = ...,
                error: Optional[float] = ..., lock_border: bool = ..., border_weight: float = ...,
                keep_seams_free: bool = ...,
                attribute_weights: Optional[Union[Mapping[str, float], Sequence[float]]] = ...) -> ProgressiveMesh: ...

class Scene:
    nodes: List[Dict[str, Any]]
    meshes: List[Dict[str, Any]]
    materials: List[Dict[str, Any]]
    textures: List[Dict[str, Any]]
    samplers: List[Dict[str, Any]]
    images: List[Dict[str, Any]]
    scenes: List[Dict[str, Any]]
    default_scene: int
    extensions_used: List[str]
    extensions_required: List[str]
    generator: Optional[str]
    source_path: Optional[str]
    stats: ReadStats
    def flatten(self, scene: int = ...) -> Mesh: ...

def read_scene(path: _Path, *, format: Optional[str] = ..., memory_limit: int = ...) -> Scene: ...
