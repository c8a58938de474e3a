/* The rendering core shared by `geo render` (headless) and `geo-view`:
 * OpenGL 3.3 core, shaders embedded in the binary (book §7, §12).
 *
 * geo_renderer draws one uploaded mesh into the current GL context with a
 * camera, Blinn-Phong lighting and optional wireframe / UV checker overlays.
 * geo_render_context is a headless GL context (EGL surfaceless first, OSMesa
 * as the fallback) with an offscreen framebuffer, read back as an RGB image.
 */
#ifndef GEO_VIEWER_RENDER_H
#define GEO_VIEWER_RENDER_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"
#include "geo/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_render_view {
    GEO_VIEW_ISO = 0, /* from +X +Y +Z (front-right-top) */
    GEO_VIEW_FRONT,   /* eye on +Z looking down -Z, Y up */
    GEO_VIEW_BACK,    /* eye on -Z */
    GEO_VIEW_LEFT,    /* eye on -X */
    GEO_VIEW_RIGHT,   /* eye on +X */
    GEO_VIEW_TOP,     /* eye on +Y, -Z up */
    GEO_VIEW_BOTTOM   /* eye on -Y, +Z up */
} geo_render_view;
#define GEO_VIEW_COUNT 7
/* "iso", "front", ...; from_name returns GEO_ERR_INVALID_ARGUMENT for any
 * other name (*out unchanged; the message lists the valid names). */
const char *geo_render_view_name(geo_render_view view);
geo_status geo_render_view_from_name(const char *name, geo_render_view *out);

typedef enum geo_render_shading {
    GEO_SHADING_SMOOTH = 0, /* per-vertex normals interpolated, lit per fragment (Phong, §7.8) */
    GEO_SHADING_FLAT        /* one normal per face (§7.6) */
} geo_render_shading;
/* "smooth", "flat"; from_name: GEO_ERR_INVALID_ARGUMENT for any other. */
const char *geo_render_shading_name(geo_render_shading shading);
geo_status geo_render_shading_from_name(const char *name, geo_render_shading *out);

/* What the fragments show: the shaded image, or one input of the shading
 * unlit (base colour with texture and vertex colours; world-space normals
 * as 0.5 + 0.5 n; roughness and metallic as grey, Blinn-Phong's Ns as the
 * roughness of the GGX lobe as wide and metallic 0; UVs as (fract u,
 * fract v, 0), magenta without UVs). */
typedef enum geo_render_debug {
    GEO_RENDER_DEBUG_NONE = 0, /* "shaded" */
    GEO_RENDER_DEBUG_BASE,
    GEO_RENDER_DEBUG_NORMALS,
    GEO_RENDER_DEBUG_ROUGHNESS,
    GEO_RENDER_DEBUG_METALLIC,
    GEO_RENDER_DEBUG_UV
} geo_render_debug;
#define GEO_RENDER_DEBUG_COUNT 6
/* "shaded", "base", "normals", "roughness", "metallic", "uv"; from_name:
 * GEO_ERR_INVALID_ARGUMENT for any other. */
const char *geo_render_debug_name(geo_render_debug view);
geo_status geo_render_debug_from_name(const char *name, geo_render_debug *out);

typedef struct geo_render_options {
    geo_render_view view;
    /* When set, eye/target/up replace `view` (world coordinates). */
    bool use_camera;
    float eye[3], target[3], up[3];
    float fov_degrees;       /* vertical field of view; 0: 35 */
    geo_render_shading shading;
    bool wireframe;          /* edges over the shaded surface, fading where triangles are small on screen */
    bool normals;            /* vertex normals as short yellow segments */
    bool uv_checker;         /* 8x8 checker from the mesh's UVs (magenta where it has none) */
    bool no_cull;            /* draw back faces too (lit from behind) instead of culling them (§12.1) */
    bool no_vertex_colors;   /* ignore the mesh's vertex colours */
    bool no_textures;        /* draw materials with their colours only, without their textures */
    bool has_background;     /* else a neutral grey */
    float background[3];     /* 0..1 */
    /* Rotation of the model about the camera's up axis through the bounds'
     * centre, in degrees (turntable frames). */
    float spin_degrees;
    /* A ground grid on the plane y = lowest point of the model (world
     * units, spacing a round 1, 2 or 5 times a power of ten), fading out
     * towards its rim; the model turns on it in turntable frames. */
    bool grid;
    /* An orientation triad in the lower-left corner: X red, Y green, Z blue. */
    bool axes;
    /* Transparent (BLEND) ranges sorted back to front by their centres
     * instead of having their faces ordered by a BSP tree: the per-object
     * sort that intersecting transparent surfaces defeat (§12.7). For
     * comparison and tests; the BSP order is the default. */
    bool transparency_per_object;
    geo_render_debug debug_view;
} geo_render_options;
geo_render_options geo_render_options_default(void);

/* ---- renderer: needs a current GL 3.3 core context -------------------- */

struct geo_gl;
typedef struct geo_renderer geo_renderer;

geo_status geo_renderer_create(const struct geo_gl *gl, geo_renderer **out);
void geo_renderer_destroy(geo_renderer *renderer);

/* Whether uploads reorder the triangles for the post-transform vertex cache
 * (geo_mesh_optimize_vertex_cache). AUTO does it when a simulated cache
 * says the order the mesh has is poor, so well-ordered meshes do not pay
 * for an optimisation that would not make the draw faster. */
typedef enum geo_render_reorder {
    GEO_RENDER_REORDER_AUTO = 0,
    GEO_RENDER_REORDER_ALWAYS,
    GEO_RENDER_REORDER_NEVER
} geo_render_reorder;
void geo_renderer_set_reorder(geo_renderer *renderer, geo_render_reorder mode);

/* Copies the mesh's triangles (polygons fanned; the wireframe shows the
 * polygons' own edges, not the fan's diagonals), positions, normals
 * (area-weighted when the mesh has none), UVs and colours to the GPU,
 * the triangles grouped by face material (one draw range each, in id order,
 * faces without a material last). Lines and points are not drawn. */
geo_status geo_renderer_upload(geo_renderer *renderer, const geo_mesh *mesh);

/* A material as the renderer draws it (book §7, §10): a colour times a
 * texture. The renderer shades in display (sRGB-encoded) space, as its
 * untextured look always has: `color` is an MTL Kd / d as written, or a glTF
 * baseColorFactor encoded to sRGB by the caller; texels of an sRGB image are
 * decoded by the GL (so filtering and MIP levels average light, not codes)
 * and encoded again before they multiply the colour. */
/* How a material's alpha (colour alpha x vertex alpha x texel alpha) is
 * drawn, glTF's alphaMode: ignored, a cut-out at alpha_cutoff, or blended
 * over what is behind (§12.7). */
typedef enum geo_render_alpha {
    GEO_RENDER_ALPHA_OPAQUE = 0,
    GEO_RENDER_ALPHA_MASK,
    GEO_RENDER_ALPHA_BLEND
} geo_render_alpha;

typedef struct geo_render_material {
    float color[4];            /* RGBA 0..1; alpha drawn as alpha_mode says */
    geo_render_alpha alpha_mode;
    float alpha_cutoff;        /* MASK: fragments with alpha below are discarded (non-finite: 0.5) */
    /* Back faces drawn (lit from their side) instead of culled; glTF's
     * doubleSided. Options' no_cull draws every material's back faces. */
    bool double_sided;
    bool unlit;                /* the base colour as it is, without lighting (KHR_materials_unlit) */
    /* Blinn-Phong (§7) with the material's own highlight (MTL Ks, Ns) when
     * has_specular; otherwise the renderer's neutral highlight. */
    bool has_specular;
    float specular[3], shininess;
    /* glTF metallic-roughness: shaded in linear light with the built-in
     * sky's image-based light (pre-filtered diffuse irradiance and specular
     * levels), tone mapped and encoded to sRGB. `color` stays sRGB-encoded
     * as above; the textures below use the base colour's UVs and sampler. */
    bool pbr;
    float metallic, roughness;  /* 0..1 (non-finite: 1) */
    float emissive[3];          /* linear */
    float occlusion_strength;   /* 0..1 */
    const geo_image *metallic_roughness; /* RGBA8: G roughness, B metallic (linear); NULL: none */
    const geo_image *occlusion;          /* RGBA8: R (linear); NULL: none */
    const geo_image *emissive_texture;   /* RGBA8, sRGB-encoded; NULL: none */
    /* A tangent-space normal map (glTF normalTexture, MTL map_Bump holding
     * one; RGB = 0.5 + 0.5 n, +Y up the image) or, when normal_is_height, a
     * height map (MTL bump as usual: its red channel, slopes from finite
     * differences); linear, with the base colour's UVs and sampler.
     * normal_scale: glTF's scale on the map's X and Y, or for a height map
     * the height of its full range in texel widths (non-finite: 1). */
    const geo_image *normal_map;
    bool normal_is_height;
    float normal_scale;
    const geo_image *texture;  /* RGBA8 (geo/image.h), copied at geo_renderer_set_materials; NULL: none */
    bool texture_srgb;         /* the texels are sRGB-encoded (geo_image_info.srgb) */
    /* A texture was named but could not be loaded: the material draws a
     * magenta checker through its UVs, so the gap is visible. */
    bool texture_missing;
    /* glTF's image origin is the top-left corner, OBJ's the bottom-left. */
    bool uv_origin_top;
    /* GL enums as glTF samplers give them; 0: REPEAT and trilinear (MTL's
     * defaults). Invalid values fall back to the defaults. Anisotropic
     * filtering is added to mipmapped minification where the GL has
     * GL_EXT_texture_filter_anisotropic. */
    int32_t wrap_s, wrap_t, mag_filter, min_filter;
    /* KHR_texture_transform as an affine map of the UVs: u' = m[0] u + m[1] v
     * + m[2], v' = m[3] u + m[4] v + m[5]; used when has_uv_transform. */
    bool has_uv_transform;
    float uv_transform[6];
} geo_render_material;
/* White, opaque (cutoff 0.5), single-sided, lit, no texture, default sampling. */
void geo_render_material_init(geo_render_material *material);

/* The materials that faces name by their mesh's face_materials ids. Faces
 * with GEO_NO_MATERIAL (or an id past the mesh's materials, or a mesh with
 * no face_materials) use material number mesh->material_count when `count`
 * reaches it (a texture given for an untextured mesh), else the default
 * grey, as do ids >= count. Textures
 * go up with MIP maps (box-filtered in linear light on the CPU). May be called before or after
 * geo_renderer_upload. Faces of BLEND materials are drawn after all the
 * others, without writing depth, back to front in the order of a BSP tree
 * of those faces (geo/bsp.h, §12.5) for each draw's eye point, so
 * transparent surfaces that cross each other blend in the right order; the
 * tree is built at the first draw after an upload or a change of materials
 * (and, when it cannot be, the ranges are sorted per object). A texture larger than the GL allows draws the
 * fallback checker and makes the call return GEO_ERR_LIMIT naming it after
 * all the others are uploaded, so a caller may warn and go on. */
geo_status geo_renderer_set_materials(geo_renderer *renderer, const geo_render_material *materials, uint32_t count);

typedef struct geo_render_upload_stats {
    uint64_t triangles;
    bool reordered;     /* the triangles went up in vertex cache order */
    double acmr_before; /* FIFO-32 cache misses per triangle of the mesh's own order */
    double acmr_after;  /* ... of the order uploaded */
    uint32_t material_ranges; /* draw ranges, one per material the faces use */
} geo_render_upload_stats;
void geo_renderer_upload_stats(const geo_renderer *renderer, geo_render_upload_stats *out);
/* Draws into the bound framebuffer of size width x height. */
geo_status geo_renderer_draw(geo_renderer *renderer, const geo_render_options *options, uint32_t width,
                             uint32_t height);

/* The camera a draw would use, for callers that project points themselves:
 * column-major view and projection matrices (OpenGL conventions). */
void geo_renderer_camera(const geo_renderer *renderer, const geo_render_options *options, uint32_t width,
                         uint32_t height, float view[16], float projection[16]);

/* The bounding sphere the default cameras frame (valid after an upload). */
void geo_renderer_bounds(const geo_renderer *renderer, float center[3], float *radius);

/* Reads the bound read framebuffer's colour (width x height from the lower
 * left) as a top-row-first RGB8 image. */
geo_status geo_gl_read_image(const struct geo_gl *gl, uint32_t width, uint32_t height, geo_image **out);

/* ---- headless context ---------------------------------------------------- */

typedef enum geo_render_backend {
    GEO_RENDER_BACKEND_AUTO = 0, /* EGL, then OSMesa */
    GEO_RENDER_BACKEND_EGL,
    GEO_RENDER_BACKEND_OSMESA
} geo_render_backend;
/* "auto", "egl", "osmesa"; from_name: GEO_ERR_INVALID_ARGUMENT for any other. */
const char *geo_render_backend_name(geo_render_backend backend);
geo_status geo_render_backend_from_name(const char *name, geo_render_backend *out);

typedef struct geo_render_context geo_render_context;

/* Starts a GL 3.3 core context with a width x height offscreen target
 * (`samples` MSAA samples, 0 or 1: none; clamped to what the driver has).
 * When no backend can start: GEO_ERR_UNSUPPORTED with the reasons in
 * geo_last_error(). The libraries are opened at run time, so a machine
 * without them still runs everything else. The environment variables
 * GEO_RENDER_LIBEGL / GEO_RENDER_LIBOSMESA name other library files.
 * The framebuffer (geo_render_framebuffer_bytes) must fit memory_limit
 * (0: GEO_MEMORY_LIMIT_DEFAULT), or GEO_ERR_LIMIT before anything starts. */
geo_status geo_render_context_create(geo_render_backend backend, uint32_t width, uint32_t height, uint32_t samples,
                                     uint64_t memory_limit, geo_render_context **out);
/* Bytes of the offscreen target: colour and depth per sample, the resolve
 * and read-back copies. */
uint64_t geo_render_framebuffer_bytes(uint32_t width, uint32_t height, uint32_t samples);
void geo_render_context_destroy(geo_render_context *context);
/* The backend that started (EGL or OSMesa) and the GL renderer string. */
geo_render_backend geo_render_context_backend(const geo_render_context *context);
const char *geo_render_context_renderer(const geo_render_context *context);
const struct geo_gl *geo_render_context_gl(const geo_render_context *context);
/* Makes the context current and binds its offscreen framebuffer (what
 * geo_renderer_draw then draws into). A geo_renderer belongs to the context
 * that was current when it was created: bind that context before using or
 * destroying it. */
void geo_render_context_bind(geo_render_context *context);
/* Resolves and reads the framebuffer as a top-row-first RGB8 image. */
geo_status geo_render_context_read(geo_render_context *context, geo_image **out);

#ifdef __cplusplus
}
#endif

#endif
