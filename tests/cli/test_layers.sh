#!/bin/bash
# The library's modules depend downwards only: core at the bottom, then the
# mesh, then the file formats (meshes and images), then the algorithms (and
# the optional backends they call); among the algorithms the dependencies form
# no cycle. Checked from the #include lines of every file under libgeo/, so a
# new file or include that breaks the order fails here with the line to blame.
set -euo pipefail
: "${GEO_SOURCE_DIR:?}"
exec python3 - "$GEO_SOURCE_DIR/libgeo" <<'PY'
import os, re, sys

root = sys.argv[1]
CORE, MESH, FORMATS, ALGORITHMS = range(4)
LAYER_NAMES = ["core", "mesh", "formats", "algorithms"]

# Headers (public geo/X.h and private internal/X.h) by module; a header not
# named here is its own algorithm module.
HEADER_MODULE = {
    "core": "core", "vecmath": "core", "alloc": "core", "error": "core", "enum_names": "core",
    "float_text": "core", "int_text": "core", "closest_point": "core",
    "union_find": "core", "hash_table": "core", "forward_difference": "core", "memory_limit": "core",
    "growable": "core", "sort": "core", "thread_pool": "core",
    "mesh": "mesh", "mesh_topology": "mesh", "mesh_build": "mesh", "mesh_storage": "mesh", "raster": "raster",
    "io": "io", "formats": "io", "output": "io", "format_io": "io", "obj_text": "io", "draco_io": "io", "draco": "io", "obj": "io", "mtl": "io",
    "scene": "io", "gltf": "io", "gltf_io": "io", "texture_files": "io",
    "csg_repair": "bsp", "noise_grid": "noise",
    "lod_peer": "lod", "lod_state": "lod", "lod_options": "lod", "topology": "lod",
    "cgal": "backends", "cgal_uv": "backends", "opensubdiv": "backends",
    "geo": "umbrella",
}
MODULE_LAYER = {"core": CORE, "mesh": MESH, "raster": FORMATS, "io": FORMATS}

def source_module(rel):
    """The module a file under libgeo/ belongs to."""
    parts = rel.split("/")
    stem = os.path.splitext(parts[-1])[0]
    if parts[0] == "shim":
        return "backends"
    if "lod" in parts[:-1]:
        return "lod"
    if parts[0] == "include" or "internal" in parts:
        return HEADER_MODULE.get(stem, stem)
    if stem in ("error", "clock", "float_text", "hash_table"):
        return "core"
    if stem in ("format_io", "output"):
        return "io"
    if stem.startswith("mesh_") and stem != "mesh_order":
        return "mesh"
    if stem in ("obj", "off", "ply", "stl", "io", "draco") or stem.startswith(("obj_", "mtl", "gltf", "scene")):
        return "io"
    if stem.startswith("patch"):
        return "patch"
    return HEADER_MODULE.get(stem, stem)

def layer(module):
    return MODULE_LAYER.get(module, ALGORITHMS)

include_re = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
errors, edges = [], {}
for dirpath, _, files in os.walk(root):
    for name in sorted(files):
        if not name.endswith((".c", ".h", ".cpp")):
            continue
        path = os.path.join(dirpath, name)
        rel = os.path.relpath(path, root)
        mod = source_module(rel)
        for number, line in enumerate(open(path, encoding="utf-8"), 1):
            m = include_re.match(line)
            if not m:
                continue
            target = m.group(1)
            where = f"libgeo/{rel}:{number}"
            if target.startswith(("../", "cli/", "viewer/")) or "/cli/" in target:
                errors.append(f"{where}: the library includes {target} from above it")
                continue
            stem = os.path.splitext(os.path.basename(target))[0]
            dep = HEADER_MODULE.get(stem, stem)
            if dep == "umbrella":
                if mod != "umbrella":
                    errors.append(f"{where}: include the module headers, not the umbrella <geo/geo.h>")
                continue
            if mod in ("umbrella", dep):
                continue
            if layer(dep) > layer(mod):
                errors.append(f"{where}: {mod} ({LAYER_NAMES[layer(mod)]}) includes {target} "
                              f"of {dep} ({LAYER_NAMES[layer(dep)]}), a layer above it")
            if layer(mod) == ALGORITHMS and layer(dep) == ALGORITHMS:
                edges.setdefault(mod, {}).setdefault(dep, where)

# Among the algorithms: no cycle.
state = {}
def visit(node, trail):
    state[node] = "open"
    for nxt, where in sorted(edges.get(node, {}).items()):
        if state.get(nxt) == "open":
            cycle = trail[trail.index(nxt):] + [nxt] if nxt in trail else [node, nxt]
            errors.append(f"{where}: dependency cycle {' -> '.join(cycle)}")
        elif nxt not in state:
            visit(nxt, trail + [nxt])
    state[node] = "done"
for node in sorted(edges):
    if node not in state:
        visit(node, [node])

if errors:
    print("\n".join(errors))
    sys.exit(1)
count = sum(len(v) for v in edges.values())
print(f"layers: core < mesh < formats < algorithms hold; {count} algorithm dependencies, no cycle")
PY
