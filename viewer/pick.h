/* Picking by ray casting in model coordinates (book §6.9.1): a window point
 * is unprojected through the inverse of projection x model-view into a ray,
 * and the ray is intersected with the mesh's triangles (§4.10) through an
 * axis-aligned bounding-volume hierarchy, so a click on a multi-million
 * triangle mesh costs microseconds rather than a pass over every face. */
#ifndef GEO_VIEWER_PICK_H
#define GEO_VIEWER_PICK_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

typedef struct geo_pick_hit {
    uint32_t face;          /* the mesh face (polygon) that was hit */
    uint32_t corners[3];    /* vertex indices of the hit triangle (a fan triangle of a polygon) */
    double barycentric[3];  /* weights of corners[0..2]; they sum to 1 */
    double position[3];     /* model coordinates: the weighted sum of the corners */
    double distance;        /* ray parameter (the direction is unit length) */
} geo_pick_hit;

typedef struct geo_pick geo_pick;

/* Builds the hierarchy over the mesh's triangles (polygons fanned from their
 * first corner, as the renderer draws them). The mesh must outlive it. */
geo_status geo_pick_create(const geo_mesh *mesh, geo_pick **out);
void geo_pick_destroy(geo_pick *pick);

/* The nearest hit of origin + t dir (t >= 0, dir need not be unit). With
 * cull_back, triangles facing away from the ray are skipped, as back-face
 * culling hides them on screen (§12.1). */
bool geo_pick_ray(const geo_pick *pick, const double origin[3], const double dir[3], bool cull_back,
                  geo_pick_hit *hit);

/* The ray through window pixel (x, y) (origin top left, pixel centres at .5)
 * of a width x height viewport drawn with these column-major matrices, in
 * the coordinates the model-view matrix maps from. False when the matrices
 * are singular. */
bool geo_pick_unproject(const float model_view[16], const float projection[16], double width, double height,
                        double x, double y, double origin[3], double dir[3]);

#endif
