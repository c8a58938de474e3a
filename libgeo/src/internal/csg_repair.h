/* Turning the fragments a BSP CSG leaves into a closed mesh.
 *
 * The clip-and-invert algorithm (bsp.c) cuts each solid's polygons where
 * they cross the other solid's planes, but a fragment is only cut by the
 * planes of the subtrees it reaches: its neighbour across an edge may be
 * cut at a point of that edge and it is not. The result is a polygon soup
 * with T-junctions (a vertex of one side lying inside the edge of the
 * other) and with the corners of adjacent fragments equal only up to
 * rounding. geo_csg_repair welds corners closer than the tolerance,
 * splits every edge that has a vertex of an unmatched edge lying on it,
 * drops the spikes and zero-area polygons the weld leaves and the pairs of
 * opposite copies of one polygon (a sheet of no thickness), so that a
 * soup from closed operands becomes a closed, consistently oriented mesh.
 * It checks nothing itself: the caller validates the mesh it gets.
 */
#ifndef GEO_INTERNAL_CSG_REPAIR_H
#define GEO_INTERNAL_CSG_REPAIR_H

#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

typedef struct geo_csg_repair_stats {
    uint32_t corners;    /* corners of the soup */
    uint32_t vertices;   /* vertices after the weld */
    uint32_t dropped;    /* polygons dropped: no area after the weld, or opposite duplicates */
    uint32_t tjunctions; /* vertices inserted into edges */
} geo_csg_repair_stats;

/* corners: xyz of every corner (offsets[polygon_count] of them); polygon p
 * has corners offsets[p] .. offsets[p + 1] - 1, counter-clockwise seen from
 * outside. tolerance: the distance below which two points are one. *out: a
 * polygon mesh (positions only) made with `allocator`. */
geo_status geo_csg_repair(const geo_allocator *allocator, const double *corners, const uint32_t *offsets,
                          uint32_t polygon_count, double tolerance, geo_mesh **out, geo_csg_repair_stats *stats);

#endif
