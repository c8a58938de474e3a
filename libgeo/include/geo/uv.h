/* Texture-coordinate generation with seam and pole duplication (book §10.2).
 *
 * Each vertex is projected onto an intermediate surface — a plane, a
 * cylinder, a sphere or a box — and the surface's coordinates become (s, t)
 * in [0, 1]. Cylindrical and spherical maps are discontinuous where the angle
 * wraps from 2π to 0; faces straddling that cut get duplicated vertices on
 * their high side with s moved down by one period (§10.2.4), so the mesh still
 * draws with one index buffer. Vertices on the map's axis (the poles of a
 * sphere, the centres of cylinder caps) have no defined angle: they get one
 * duplicate per incident face with s = the mean s of that face's other
 * corners, so pole triangles are not smeared. A face the axis passes through
 * (inside, or across an edge) is split into a fan around that point, which
 * becomes such a pole; both faces of a pierced edge share the new vertex, so
 * the mesh stays watertight (its vertex_origin is UINT32_MAX: it has no
 * source position).
 */
#ifndef GEO_UV_H
#define GEO_UV_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_uv_map {
    GEO_UV_PLANAR = 0,  /* §10.2.1: project along the axis */
    GEO_UV_CYLINDRICAL, /* §10.2.2: s from the angle about the axis, t from the height */
    GEO_UV_SPHERICAL,   /* §10.2.3: s from the longitude, t from the latitude */
    GEO_UV_BOX,         /* each face along its dominant normal axis, into its own atlas cell */
    GEO_UV_LSCM         /* least-squares conformal map of a disk-like mesh (CGAL) */
} geo_uv_map;
/* "planar", "cylindrical", "spherical", "box", "lscm"; from_name returns GEO_ERR_INVALID_ARGUMENT for any other name
 * (*out unchanged; the message lists the valid names). */
const char *geo_uv_map_name(geo_uv_map map);
geo_status geo_uv_map_from_name(const char *name, geo_uv_map *out);

typedef struct geo_uv_options {
    geo_uv_map map;
    /* Projection axis (planar: the viewing direction; cylindrical/spherical:
     * the pole axis). Zero vector: +z, as the book's formulas. */
    float axis[3];
    /* Centre of the cylinder/sphere (and origin of the planar basis);
     * used only when has_center, else the bounding-box centre. */
    bool has_center;
    float center[3];
    /* Repeat scale and offset applied after normalisation to [0, 1]:
     * s' = s * scale[0] + offset[0]. A zero scale means 1. */
    float scale[2];
    float offset[2];
    /* Keep the raw coordinates: no seam or pole duplication (for inspection). */
    bool no_seams;
} geo_uv_options;
geo_uv_options geo_uv_options_default(void);

typedef struct geo_uv_stats {
    uint32_t vertices_before, vertices_after;
    uint32_t duplicated_vertices; /* copies made for seams, poles and atlas cells */
    uint32_t seam_vertices;       /* vertices that received a shifted duplicate */
    uint32_t pole_vertices;       /* vertices on the axis */
    uint32_t seam_faces;          /* faces that straddled the cut */
    uint32_t pierced_faces;       /* faces the axis passes through (inside or across an edge), split there */
    uint32_t axis_points;         /* vertices added where the axis meets those faces */
    /* Largest extent of any face's uvs along s and t, in texture units. */
    double max_u_span, max_v_span;
    /* Sander et al. 2001 texture stretch over triangles (fan-triangulated
     * faces), normalised so an isometric map up to scale gives 1. */
    double stretch_l2, stretch_linf;
    /* Area-weighted mean of |log(uv area share / surface area share)|: 0 when
     * every triangle keeps its share of the area. */
    double area_distortion;
    uint32_t flipped_faces;  /* triangles whose uv winding is reversed */
    uint32_t degenerate_uv_faces; /* triangles with zero uv area */
} geo_uv_stats;

/* Generates texture coordinates for every vertex (replacing existing ones),
 * duplicating vertices along seams and at poles. Duplicates copy every other
 * attribute and vertex_origin; faces are re-indexed in place, so groups,
 * materials, lines and points stay valid. `stats` may be NULL. */
geo_status geo_mesh_generate_uvs(geo_mesh *mesh, const geo_uv_options *options, geo_uv_stats *stats);

/* Span, stretch and distortion figures of the mesh's existing uvs. */
geo_status geo_uv_measure(const geo_mesh *mesh, geo_uv_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_UV_H */
