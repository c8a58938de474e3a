/* Shapes: tessellated quadrics (book §8.5) and a few primitives — UV sphere,
 * icosphere, ellipsoid, torus, cone, cylinder, box and plane grid — each with
 * per-vertex normals and UVs, as triangle meshes.
 *
 * Conventions shared by every shape:
 * - Centred at the origin; Z is the axis of revolution (as in the book's
 *   parametric forms and in GLUT): poles at ±Z, cone apex at +Z, the grid in
 *   the XY plane facing +Z.
 * - The book's parameters: the sphere is x = r cos φ cos θ, y = r cos φ sin θ,
 *   z = r sin φ with φ (latitude) in [-π/2, π/2] sampled uniformly pole to
 *   pole and θ (longitude) in [-π, π) sampled uniformly, so the UV seam lies
 *   in the half-plane y = 0, x < 0. u = (θ + π) / 2π, v = (φ + π/2) / π.
 *   The torus is ((R + r cos φ) cos θ, (R + r cos φ) sin θ, r sin φ) with φ
 *   and θ in [-π, π), v = (φ + π) / 2π, so its v seam is the inner equator.
 * - Faces wind counter-clockwise seen from outside (signed volume positive)
 *   and UVs wind the same way (textures are not mirrored).
 *
 * Seams and watertightness. A closed shape is a closed surface, and by
 * default it is built as one: every position is one vertex, so
 * geo_mesh_validate reports 0 boundary and 0 non-manifold edges and Euler
 * characteristic 2 (sphere-like) or 0 (torus). The price is that a vertex
 * carries one normal and one UV:
 *   - where the surface has a crease (box edges and corners, the rims of
 *     cylinder and cone caps, the cone apex) the normal is the normalised sum
 *     of the analytic normals of the pieces meeting there, so lighting
 *     rounds the crease off;
 *   - where the UV map is discontinuous (the u = 0/1 seam, the poles, the
 *     torus v seam, box edges, cap rims) the vertex keeps the UV of the first
 *     piece that reaches it (u = 0 at the seam), so faces touching the seam
 *     interpolate across the whole texture.
 * With `seams` set, vertices are duplicated along those seams and creases so
 * every vertex has the exact analytic normal and a UV continuous within each
 * face — the GPU-ready layout. The surface is then closed only in position:
 * validate counts edges by index and reports the seams as boundary edges;
 * welding by position (geo_mesh_weld with positions_only) gives back the
 * watertight mesh. Duplicated vertices have bit-identical positions.
 *
 * Icosphere UVs: spherical mapping as for the UV sphere. With `seams`, faces
 * that straddle the u seam get copies of their low-u corners with u + 1, so
 * their u may exceed 1 by less than one face's width (sample with repeat
 * wrapping), and each face touching a pole gets its own pole vertex whose u
 * is the mean of the face's other corners.
 *
 * Box UVs: each face maps its own [0,1]^2. Cylinder and cone caps map the
 * disc to the circle inscribed in [0,1]^2; the side maps u around, v up.
 */
#ifndef GEO_SHAPES_H
#define GEO_SHAPES_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_shape_kind {
    GEO_SHAPE_SPHERE = 0, /* UV sphere: `segments` slices (θ) by `rings` stacks (φ) */
    GEO_SHAPE_ICOSPHERE,  /* icosahedron with `level` midpoint subdivisions, projected to the sphere */
    GEO_SHAPE_ELLIPSOID,  /* axis-aligned, semi-axes `radii`; sliced as the UV sphere */
    GEO_SHAPE_TORUS,      /* `segments` around Z by `rings` around the tube */
    GEO_SHAPE_CONE,       /* base radius `radius`, `height`; `segments` around, `rings` stacks */
    GEO_SHAPE_CYLINDER,   /* `radius`, `height`; `segments` around, `rings` stacks */
    GEO_SHAPE_BOX,        /* extents `size`; every face a `segments` x `segments` grid */
    GEO_SHAPE_GRID        /* open plane, `size[0]` x `size[1]`; `segments` x `rings` cells */
} geo_shape_kind;
#define GEO_SHAPE_KIND_COUNT 8

/* `level` value asking for the plain icosahedron, since a zero field means the default. */
#define GEO_SHAPE_LEVEL_ZERO UINT32_MAX

/* Default bound on the vertex count of one shape (16.7 M vertices, about
 * 530 MB with normals and UVs); requests above it fail with GEO_ERR_LIMIT
 * before anything is allocated. */
#define GEO_SHAPE_DEFAULT_MAX_VERTICES (1u << 24)
/* Largest `segments` / `rings` accepted (GEO_ERR_LIMIT above), and the
 * largest icosphere level. */
#define GEO_SHAPE_MAX_SEGMENTS (1u << 20)
#define GEO_SHAPE_MAX_LEVEL 15u

/* Zero in any field means that field's default, so a zeroed struct gives
 * every shape its default size and resolution. Fields a shape does not use
 * are ignored. Sizes must be finite and positive, else GEO_ERR_INVALID_ARGUMENT. */
typedef struct geo_shape_options {
    /* Divisions around the axis (sphere, ellipsoid, torus, cone, cylinder;
     * default 32, at least 3), per box edge (default 1) or along the grid's
     * X (default 10). */
    uint32_t segments;
    /* Divisions along the other parameter: sphere/ellipsoid stacks pole to
     * pole (default segments / 2, at least 2), torus tube segments (default
     * segments / 2, at least 3), cone/cylinder stacks along the height
     * (default 1), grid cells along Y (default = segments). */
    uint32_t rings;
    /* Icosphere midpoint subdivisions (default 3; GEO_SHAPE_LEVEL_ZERO for 0). */
    uint32_t level;
    float radius;       /* sphere, icosphere, cone base, cylinder (default 1) */
    float radii[3];     /* ellipsoid semi-axes along X, Y, Z (defaults 1, 0.75, 0.5) */
    float major_radius; /* torus: centre of the tube to the axis (default 1) */
    float minor_radius; /* torus: tube radius, less than major_radius (default 0.25) */
    float height;       /* cone, cylinder (default 2) */
    float size[3];      /* box extents X, Y, Z; grid X, Y (defaults 1) */
    bool seams;         /* duplicate vertices along UV seams and creases (see above) */
    bool no_caps;       /* cone, cylinder: leave the ends open (the shape is then not closed) */
    /* Bound on the vertices generated (in the seam layout, before welding);
     * 0: GEO_SHAPE_DEFAULT_MAX_VERTICES. */
    uint32_t max_vertices;
    const geo_allocator *allocator; /* for the resulting mesh; NULL: the C library */
} geo_shape_options;
geo_shape_options geo_shape_options_default(void);

/* Builds the shape as a new triangle mesh with normals and UVs.
 * `options` may be NULL (defaults). Returns GEO_ERR_INVALID_ARGUMENT for
 * out-of-range parameters and GEO_ERR_LIMIT when the result would exceed
 * max_vertices, both before allocating; GEO_ERR_INVALID_ARGUMENT also when
 * sizes are so small (denormal) that distinct sample points round to one
 * float position and the welded layout could not be watertight. */
geo_status geo_shape_create(geo_shape_kind kind, const geo_shape_options *options, geo_mesh **out);

/* True when the shape with these options is a closed surface (every shape
 * except the grid and uncapped cones and cylinders). */
bool geo_shape_is_closed(geo_shape_kind kind, const geo_shape_options *options);

/* "sphere", "icosphere", "ellipsoid", "torus", "cone", "cylinder", "box", "grid". */
const char *geo_shape_kind_name(geo_shape_kind kind);
/* The kind with that name (case-sensitive); GEO_ERR_INVALID_ARGUMENT when
 * there is none (*out unchanged; the message lists the valid names). */
geo_status geo_shape_kind_from_name(const char *name, geo_shape_kind *out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_SHAPES_H */
