/* Triangle and vertex order for the GPU: reordering an index buffer so the
 * post-transform vertex cache hits more often, and vertex buffers so vertex
 * fetches walk memory forwards.
 *
 * geo_mesh_optimize_vertex_cache is Tom Forsyth's "linear-speed vertex cache
 * optimisation" (2006): every vertex gets a score from its position in a
 * simulated LRU cache and from how many of its triangles are still to be
 * drawn; the next triangle is the best-scoring one among those touching the
 * cache, which greedily keeps the working set small. It works for any cache
 * size without knowing the real one.
 *
 * Index arrays are flat triangle lists (3 indices per triangle), 32-bit.
 */
#ifndef GEO_MESH_ORDER_H
#define GEO_MESH_ORDER_H

#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_vertex_cache_options {
    /* Size of the LRU cache the scoring simulates; 0: 32 (Forsyth's value,
     * which also does well on the 16-entry FIFO caches of real hardware).
     * 4..64. */
    uint32_t cache_size;
} geo_vertex_cache_options;
geo_vertex_cache_options geo_vertex_cache_options_default(void);

/* Writes the triangles of `indices` (index_count / 3 of them) into
 * `destination` in cache-friendly order. Each triangle keeps its corners in
 * the same cyclic order (winding and provoking vertex are preserved), so a
 * triangle's orientation never changes. `destination` may equal `indices`.
 * If `triangle_order` is not NULL it receives, for each output triangle,
 * the index of the input triangle it came from (for per-triangle data).
 * index_count must be a multiple of 3 and every index < vertex_count
 * (GEO_ERR_INVALID_DATA otherwise, destination untouched). */
geo_status geo_mesh_optimize_vertex_cache(uint32_t *destination, const uint32_t *indices, size_t index_count,
                                          size_t vertex_count, const geo_vertex_cache_options *options,
                                          uint32_t *triangle_order);

/* Vertex fetch order: numbers the vertices in the order the index buffer
 * first uses them (meshoptimizer's optimizeVertexFetch remap), rewriting
 * `indices` in place. remap[old] = new for every used vertex and
 * GEO_ORDER_UNUSED for a vertex no triangle uses; *unique_count (optional)
 * gets the number of used vertices. Move vertex data with
 * geo_vertex_buffer_remap. */
#define GEO_ORDER_UNUSED 0xffffffffu
geo_status geo_mesh_optimize_vertex_fetch_remap(uint32_t *remap, uint32_t *indices, size_t index_count,
                                                size_t vertex_count, size_t *unique_count);

/* destination[remap[i]] = source[i] for elements of `element_size` bytes;
 * unused vertices (GEO_ORDER_UNUSED) are dropped. destination must not
 * overlap source. */
void geo_vertex_buffer_remap(void *destination, const void *source, size_t vertex_count, size_t element_size,
                             const uint32_t *remap);

typedef struct geo_vertex_cache_stats {
    uint64_t vertices_transformed; /* cache misses */
    double acmr; /* average cache miss ratio: misses per triangle (0.5 is the ideal on big closed meshes) */
    double atvr; /* average transform to vertex ratio: misses per used vertex (1.0 ideal) */
} geo_vertex_cache_stats;

/* Simulates a FIFO post-transform cache of `cache_size` entries (0: 16) over
 * the index buffer, as the usual ACMR / ATVR figures are defined. */
geo_status geo_vertex_cache_analyze(const uint32_t *indices, size_t index_count, size_t vertex_count,
                                    uint32_t cache_size, geo_vertex_cache_stats *stats);

/* Reorders the faces of a triangle mesh for the vertex cache and then its
 * vertices (and every per-vertex attribute) for fetch order, in place;
 * per-face materials and smoothing groups move with their faces. Unused
 * vertices are kept, at the end. A mesh with polygons other than triangles:
 * GEO_ERR_INVALID_ARGUMENT (triangulate it first). */
geo_status geo_mesh_optimize_order(geo_mesh *mesh, const geo_vertex_cache_options *options);

#ifdef __cplusplus
}
#endif

#endif
