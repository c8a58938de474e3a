"""glTF scenes (geo/scene.h): the node tree, meshes of primitives, materials,
textures, samplers and images, read into Python objects, and flattening."""
import ctypes
import os
from ctypes import POINTER, Structure, c_bool, c_char_p, c_double, c_float, c_int32, c_size_t, c_uint32, c_void_p

import numpy as np

from . import _lib as L
from ._errors import check
from ._lib import c_enum, lib
from ._mesh import Mesh, Owner
from ._ops import _format, _read_stats

NONE = -1  # GEO_SCENE_NONE


class TextureRef(Structure):
    _fields_ = [("texture", c_int32), ("texcoord", c_uint32), ("scale", c_float), ("has_transform", c_bool),
                ("offset", c_float * 2), ("rotation", c_float), ("uv_scale", c_float * 2)]


class SceneMaterial(Structure):
    _fields_ = [("name", c_char_p), ("base_color", c_float * 4), ("base_color_texture", TextureRef),
                ("metallic", c_float), ("roughness", c_float), ("metallic_roughness_texture", TextureRef),
                ("normal_texture", TextureRef), ("occlusion_texture", TextureRef), ("emissive", c_float * 3),
                ("emissive_texture", TextureRef), ("alpha_mode", c_enum), ("alpha_cutoff", c_float),
                ("double_sided", c_bool), ("unlit", c_bool)]


class SceneSampler(Structure):
    _fields_ = [("name", c_char_p), ("mag_filter", c_int32), ("min_filter", c_int32), ("wrap_s", c_int32),
                ("wrap_t", c_int32)]


class SceneTexture(Structure):
    _fields_ = [("name", c_char_p), ("image", c_int32), ("sampler", c_int32)]


class SceneImage(Structure):
    _fields_ = [("name", c_char_p), ("uri", c_char_p), ("mime_type", c_char_p), ("data", c_void_p),
                ("size", c_size_t), ("buffer_view", c_int32)]


class ScenePrimitive(Structure):
    _fields_ = [("mesh", L.MeshP), ("material", c_int32), ("mode", c_enum), ("vertex_source", c_int32)]


class SceneMesh(Structure):
    _fields_ = [("name", c_char_p), ("primitive_count", c_uint32), ("primitives", POINTER(ScenePrimitive))]


class SceneNode(Structure):
    _fields_ = [("name", c_char_p), ("mesh", c_int32), ("child_count", c_uint32), ("children", L.c_u32_p),
                ("has_matrix", c_bool), ("matrix", c_float * 16), ("translation", c_float * 3),
                ("rotation", c_float * 4), ("scale", c_float * 3)]


class SceneRoot(Structure):
    _fields_ = [("name", c_char_p), ("node_count", c_uint32), ("nodes", L.c_u32_p)]


class SceneStruct(Structure):
    _fields_ = [("node_count", c_uint32), ("mesh_count", c_uint32), ("material_count", c_uint32),
                ("texture_count", c_uint32), ("sampler_count", c_uint32), ("image_count", c_uint32),
                ("scene_count", c_uint32), ("nodes", POINTER(SceneNode)), ("meshes", POINTER(SceneMesh)),
                ("materials", POINTER(SceneMaterial)), ("textures", POINTER(SceneTexture)),
                ("samplers", POINTER(SceneSampler)), ("images", POINTER(SceneImage)),
                ("scenes", POINTER(SceneRoot)), ("default_scene", c_int32),
                ("extensions_used_count", c_uint32), ("extensions_required_count", c_uint32),
                ("extensions_used", POINTER(c_char_p)), ("extensions_required", POINTER(c_char_p)),
                ("generator", c_char_p), ("allocator", POINTER(L.Allocator))]


L.STRUCTS.update({
    "geo_texture_ref": TextureRef, "geo_scene_material": SceneMaterial, "geo_scene_sampler": SceneSampler,
    "geo_scene_texture": SceneTexture, "geo_scene_image": SceneImage, "geo_scene_primitive": ScenePrimitive,
    "geo_scene_mesh": SceneMesh, "geo_scene_node": SceneNode, "geo_scene_root": SceneRoot, "geo_scene": SceneStruct,
})
_SceneP = POINTER(SceneStruct)
for _name, (_res, _args) in {
    "geo_scene_read": (c_enum, [c_char_p, POINTER(L.ReadOptions), POINTER(_SceneP), POINTER(L.ReadStats)]),
    "geo_scene_destroy": (None, [_SceneP]),
    "geo_scene_node_matrix": (None, [POINTER(SceneNode), c_double * 16]),
    "geo_scene_flatten": (c_enum, [_SceneP, c_int32, POINTER(L.MeshP)]),
    "geo_primitive_mode_name": (c_char_p, [c_enum]),
    "geo_alpha_mode_name": (c_char_p, [c_enum]),
}.items():
    _f = getattr(lib, _name)
    _f.restype, _f.argtypes = _res, _args
    L._PROTOS[_name] = (_res, _args)


def _s(b):
    return b.decode("utf-8", "replace") if b is not None else None


def _plain(struct):
    d = {}
    for name, _ in struct._fields_:
        v = getattr(struct, name)
        if isinstance(v, bytes):
            v = _s(v)
        elif isinstance(v, ctypes.Array):
            v = tuple(v)
        elif isinstance(v, Structure):
            v = _plain(v)
        d[name] = v
    return d



class Scene:
    """A glTF scene as read: `nodes` (dicts with name, mesh, children, the
    local `matrix` as a 4x4 numpy array (row-major, points as matrix @ p)),
    `meshes` (lists of primitive dicts whose "mesh" is a geo.Mesh copy),
    `materials`, `textures`, `samplers`, `images` (their bytes as `data`),
    `scenes` (root node lists), `default_scene`, `extensions_used`,
    `extensions_required`, `generator`. Indices are -1 when absent."""

    def __init__(self, ptr, path=None):
        self._o = Owner(ptr, "geo_scene_destroy")
        self.source_path = path
        s = ptr.contents
        self.nodes = []
        for i in range(s.node_count):
            n = s.nodes[i]
            m = (c_double * 16)()
            lib.geo_scene_node_matrix(ctypes.byref(n), m)
            self.nodes.append({"name": _s(n.name), "mesh": n.mesh,
                               "children": [n.children[k] for k in range(n.child_count)],
                               "matrix": np.array(m, np.float64).reshape(4, 4).T})
        self.meshes = []
        for i in range(s.mesh_count):
            sm = s.meshes[i]
            prims = []
            for k in range(sm.primitive_count):
                p = sm.primitives[k]
                out = L.MeshP()
                check(lib.geo_mesh_copy(p.mesh, ctypes.byref(out)))
                prims.append({"mesh": Mesh._adopt(out), "material": p.material,
                              "mode": lib.geo_primitive_mode_name(p.mode).decode(),
                              "vertex_source": p.vertex_source})
            self.meshes.append({"name": _s(sm.name), "primitives": prims})
        self.materials = []
        for i in range(s.material_count):
            d = _plain(s.materials[i])
            d["alpha_mode"] = lib.geo_alpha_mode_name(s.materials[i].alpha_mode).decode()
            self.materials.append(d)
        self.textures = [_plain(s.textures[i]) for i in range(s.texture_count)]
        self.samplers = [_plain(s.samplers[i]) for i in range(s.sampler_count)]
        self.images = []
        for i in range(s.image_count):
            im = s.images[i]
            self.images.append({"name": _s(im.name), "uri": _s(im.uri), "mime_type": _s(im.mime_type),
                                "data": ctypes.string_at(im.data, im.size) if im.data else None,
                                "buffer_view": im.buffer_view})
        self.scenes = [{"name": _s(r.name), "nodes": [r.nodes[k] for k in range(r.node_count)]}
                       for r in (s.scenes[i] for i in range(s.scene_count))]
        self.default_scene = s.default_scene
        self.extensions_used = [_s(s.extensions_used[i]) for i in range(s.extensions_used_count)]
        self.extensions_required = [_s(s.extensions_required[i]) for i in range(s.extensions_required_count)]
        self.generator = _s(s.generator)

    def flatten(self, scene=NONE):
        """One mesh of every primitive the scene's nodes instance, world
        transforms applied (geo_scene_flatten); scene -1: the default one."""
        out = L.MeshP()
        check(lib.geo_scene_flatten(self._o.ptr, int(scene), ctypes.byref(out)))
        m = Mesh._adopt(out)
        m.source_path = self.source_path
        return m

    def __repr__(self):
        return (f"<geo.Scene {len(self.nodes)} nodes, {len(self.meshes)} meshes, {len(self.materials)} materials, "
                f"{len(self.images)} images>")


def read_scene(path, *, format=None, memory_limit=0):
    """Reads a .gltf (with its .bin) or .glb as a Scene (UnsupportedError
    when the library was built without glTF)."""
    o = lib.geo_read_options_default()
    o.format = _format(format)
    o.memory_limit = int(memory_limit)
    out, st = _SceneP(), L.ReadStats()
    check(lib.geo_scene_read(os.fsencode(os.fspath(path)), ctypes.byref(o), ctypes.byref(out), ctypes.byref(st)))
    scene = Scene(out, os.fspath(path))
    scene.stats = _read_stats(st)
    return scene
