/* The rendering core: shaders, mesh upload and one draw (book §7, §12).
 *
 * One program per feature set, built from the same embedded sources with
 * #defines: the wireframe variant adds a geometry shader that gives every
 * fragment its distance in pixels to the triangle's three edges (the
 * barycentric single-pass wireframe), so edges are anti-aliased and need no
 * second pass or line primitives (which core profiles limit to 1 px).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/bsp.h"
#include "geo/core.h"
#include "geo/mesh_order.h"
#include "geo/vecmath.h"
#include "gl.h"
#include "render.h"

bool geo_gl_load(geo_gl *gl, geo_gl_get_proc get_proc, void *user, const char **missing)
{
    gl->pixel_scale = 0; /* a window: one framebuffer pixel per image pixel */
#define GEO_GL_LOAD(type, name)                                         \
    {                                                                   \
        geo_gl_proc proc = get_proc(user, "gl" #name);                  \
        if (!proc) {                                                    \
            *missing = "gl" #name;                                      \
            return false;                                               \
        }                                                               \
        gl->name = (type)proc;                                          \
    }
    GEO_GL_FUNCTIONS(GEO_GL_LOAD)
#undef GEO_GL_LOAD
    return true;
}

/* ---- shaders ------------------------------------------------------------ */

enum { ATTR_POSITION = 0, ATTR_NORMAL = 1, ATTR_UV = 2, ATTR_COLOR = 3 };

/* The built-in sky's pre-filtered specular levels: SKY_LEVELS equirectangular
 * maps of SKY_W x SKY_H texels, roughness 0 to 1, stacked in one texture. */
#define SKY_LEVELS 5
#define SKY_W 32
#define SKY_H 16
#define STRINGIFY_(x) #x
#define GEO_STRINGIFY(x) STRINGIFY_(x)

static const char *const vertex_source =
    "in vec3 a_position;\n"
    "in vec3 a_normal;\n"
    "#ifdef USE_UV\n"
    "in vec2 a_uv;\n"
    "out vec2 vs_uv;\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "in vec4 a_color;\n"
    "out vec4 vs_color;\n"
    "#endif\n"
    "uniform mat4 u_model_view;\n"
    "uniform mat4 u_projection;\n"
    /* Normals transform by the inverse transpose of the model-view's linear
     * part so they stay perpendicular under non-uniform scaling (§7.11). */
    "uniform mat3 u_normal_matrix;\n"
    "out vec3 vs_position;\n"
    "out vec3 vs_normal;\n"
    "void main() {\n"
    "    vec4 p = u_model_view * vec4(a_position, 1.0);\n"
    "    vs_position = p.xyz;\n"
    "    vs_normal = u_normal_matrix * a_normal;\n"
    "#ifdef USE_UV\n"
    "    vs_uv = a_uv;\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "    vs_color = a_color;\n"
    "#endif\n"
    "    gl_Position = u_projection * p;\n"
    "}\n";

static const char *const geometry_source =
    "layout(triangles) in;\n"
    "layout(triangle_strip, max_vertices = 3) out;\n"
    "in vec3 vs_position[];\n"
    "in vec3 vs_normal[];\n"
    "out vec3 fs_position;\n"
    "out vec3 fs_normal;\n"
    "#ifdef USE_UV\n"
    "in vec2 vs_uv[];\n"
    "out vec2 fs_uv;\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "in vec4 vs_color[];\n"
    "out vec4 fs_color;\n"
    "#endif\n"
    "noperspective out vec3 fs_edge;\n"
    "flat out float fs_wire_weight;\n"
    "uniform vec2 u_viewport;\n"
    /* Bit k set: the edge opposite corner k is an edge of the mesh's own
     * polygon, not a diagonal of its fan, one texel per triangle. */
    "uniform usamplerBuffer u_edge_mask;\n"
    "uniform int u_use_edge_mask;\n"
    "uniform int u_primitive_base;\n"
    "void main() {\n"
    "    uint mask = u_use_edge_mask != 0 ? texelFetch(u_edge_mask, u_primitive_base + gl_PrimitiveIDIn).r : 7u;\n"
    "    vec2 s[3];\n"
    "    bool behind = false;\n"
    "    for (int i = 0; i < 3; i++) {\n"
    "        behind = behind || gl_in[i].gl_Position.w <= 0.0;\n"
    "        s[i] = 0.5 * u_viewport * gl_in[i].gl_Position.xy / gl_in[i].gl_Position.w;\n"
    "    }\n"
    /* Altitudes in pixels: twice the area over each opposite edge. */
    "    float area2 = abs((s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y));\n"
    "    vec3 h = vec3(area2 / max(length(s[2] - s[1]), 1e-6), area2 / max(length(s[2] - s[0]), 1e-6),\n"
    "                  area2 / max(length(s[1] - s[0]), 1e-6));\n"
    /* Where triangles are only a few pixels tall the edges would paint the
     * whole surface: fade the wire out with the triangle's smallest altitude. */
    "    float weight = behind ? 0.0 : smoothstep(2.0, 8.0, min(h.x, min(h.y, h.z)));\n"
    "    for (int i = 0; i < 3; i++) {\n"
    "        fs_position = vs_position[i];\n"
    "        fs_normal = vs_normal[i];\n"
    "#ifdef USE_UV\n"
    "        fs_uv = vs_uv[i];\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "        fs_color = vs_color[i];\n"
    "#endif\n"
    "        for (int k = 0; k < 3; k++)\n"
    /* A diagonal gets a distance no fragment comes near, at all corners. */
    "            fs_edge[k] = (mask & (1u << uint(k))) == 0u ? 1e6 : (k == i ? h[i] : 0.0);\n"
    "        fs_wire_weight = weight;\n"
    "        gl_Position = gl_in[i].gl_Position;\n"
    "        EmitVertex();\n"
    "    }\n"
    "    EndPrimitive();\n"
    "}\n";

static const char *const fragment_declarations =
    "in vec3 fs_position;\n"
    "in vec3 fs_normal;\n"
    "#ifdef USE_UV\n"
    "in vec2 fs_uv;\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "in vec4 fs_color;\n"
    "#endif\n"
    "#ifdef WIREFRAME\n"
    "noperspective in vec3 fs_edge;\n"
    "flat in float fs_wire_weight;\n"
    "#endif\n"
    "uniform int u_flat;\n"
    "uniform int u_checker;\n"
    "uniform vec3 u_base_color;\n"
    /* Alpha (§12.7): 0 opaque, 1 cut out below the cutoff, 2 blended. */
    "uniform float u_alpha;\n"
    "uniform int u_alpha_mode;\n"
    "uniform float u_alpha_cutoff;\n"
    "uniform int u_unlit;\n"
    "#ifdef USE_UV\n"
    "uniform int u_uv_flip;\n"
    "uniform mat3 u_uv_transform;\n" /* KHR_texture_transform, identity otherwise */
    "#endif\n"
    "#ifdef TEXTURE\n"
    "uniform sampler2D u_texture;\n"
    "#endif\n"
    /* The texture unit returns linear light for sRGB textures (and linear
     * ones); the shading happens in display space, so encode again (the
     * sRGB transfer function, IEC 61966-2-1). */
    "vec3 srgb_encode(vec3 c) {\n"
    "    c = clamp(c, 0.0, 1.0);\n"
    "    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));\n"
    "}\n"
    "uniform mat3 u_view_to_world;\n"
    /* Debug views: 1 base colour, 2 world normals, 3 roughness, 4 metallic, 5 UVs. */
    "uniform int u_debug;\n"
    "uniform float u_phong_roughness;\n" /* Blinn-Phong's Ns as a roughness, for view 3 */
    "#ifdef PBR\n"
    /* glTF metallic-roughness in linear light, lit by the built-in sky:
     * diffuse from its irradiance as 9 spherical-harmonic terms (the cosine
     * lobe folded in, Ramamoorthi and Hanrahan), specular from pre-filtered
     * levels of the sky indexed by roughness and the split-sum
     * approximation of the BRDF's integral (Karis' analytic fit), then ACES
     * tone mapping (Narkowicz's fit) and sRGB encoding (§10.10). */
    "uniform float u_metallic;\n"
    "uniform float u_roughness;\n"
    "uniform vec3 u_emissive;\n"
    "uniform float u_occlusion_strength;\n"
    "uniform int u_pbr_maps;\n" /* 1: metallic-roughness, 2: occlusion, 4: emissive */
    "uniform sampler2D u_mr_texture;\n"
    "uniform sampler2D u_occlusion_texture;\n"
    "uniform sampler2D u_emissive_texture;\n"
    "uniform sampler2D u_sky;\n"
    "uniform vec3 u_sh[9];\n"
    "const float SKY_LEVELS = " GEO_STRINGIFY(SKY_LEVELS) ".0;\n"
    "vec3 srgb_decode(vec3 c) {\n"
    "    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));\n"
    "}\n"
    "vec3 irradiance(vec3 n) {\n"
    "    return max(u_sh[0] + u_sh[1] * n.y + u_sh[2] * n.z + u_sh[3] * n.x + u_sh[4] * (n.x * n.y)\n"
    "             + u_sh[5] * (n.y * n.z) + u_sh[6] * (3.0 * n.z * n.z - 1.0) + u_sh[7] * (n.x * n.z)\n"
    "             + u_sh[8] * (n.x * n.x - n.y * n.y), 0.0);\n"
    "}\n"
    "vec3 sky_level(vec3 d, float level) {\n"
    "    vec2 e = vec2(atan(d.z, d.x) * 0.15915494 + 0.5, acos(clamp(d.y, -1.0, 1.0)) * 0.31830989);\n"
    "    e.y = clamp(e.y, 0.5 / " GEO_STRINGIFY(SKY_H) ".0, 1.0 - 0.5 / " GEO_STRINGIFY(SKY_H) ".0);\n"
    "    return texture(u_sky, vec2(e.x, (level + e.y) / SKY_LEVELS)).rgb;\n"
    "}\n"
    "vec3 sky_specular(vec3 d, float rough) {\n"
    "    float l = rough * (SKY_LEVELS - 1.0), l0 = floor(l);\n"
    "    return mix(sky_level(d, l0), sky_level(d, min(l0 + 1.0, SKY_LEVELS - 1.0)), l - l0);\n"
    "}\n"
    "vec3 env_brdf(vec3 f0, float rough, float nv) {\n"
    "    vec4 r = rough * vec4(-1.0, -0.0275, -0.572, 0.022) + vec4(1.0, 0.0425, 1.04, -0.04);\n"
    "    float a004 = min(r.x * r.x, exp2(-9.28 * nv)) * r.x + r.y;\n"
    "    vec2 ab = vec2(-1.04, 1.04) * a004 + r.zw;\n"
    "    return f0 * ab.x + ab.y;\n"
    "}\n"
    "vec3 aces(vec3 x) {\n"
    "    return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);\n"
    "}\n"
    "#endif\n";

/* Normal mapping (§10.8) with the tangent frame of each triangle from the
 * screen-space derivatives of position and texture coordinates, as the
 * glTF sample viewer does for meshes without TANGENT: T = dP/du and B the
 * image's up (-dP/dt, t running down the image rows), orthogonalised
 * against the interpolated normal, all three turned for back faces. On a
 * planar triangle this is exactly the per-corner basis MikkTSpace starts
 * from; MikkTSpace then averages it over the corners that share a vertex,
 * so on curved meshes whose maps were baked against MikkTSpace tangents
 * the shading can differ slightly across triangles. */
static const char *const normal_map_source =
    "#ifdef NORMAL_MAP\n"
    "uniform sampler2D u_normal_texture;\n"
    "uniform float u_normal_scale;\n"
    "uniform int u_height_map;\n"
    "vec3 perturb_normal(vec3 n, vec2 st) {\n"
    "    vec3 dpx = dFdx(fs_position), dpy = dFdy(fs_position);\n"
    "    vec2 dx = dFdx(st), dy = dFdy(st);\n"
    "    float det = dx.x * dy.y - dy.x * dx.y;\n"
    "    if (abs(det) < 1e-20) return n;\n"
    "    vec3 t = (dy.y * dpx - dx.y * dpy) / det;\n"
    "    vec3 b = -(dx.x * dpy - dy.x * dpx) / det;\n"
    "    t = normalize(t - n * dot(n, t));\n"
    "    b = b - n * dot(n, b) - t * dot(t, b);\n"
    "    b = length(b) > 0.0 ? normalize(b) : cross(n, t);\n"
    "    if (!gl_FrontFacing && u_flat == 0) { t = -t; b = -b; }\n"
    "    vec3 m;\n"
    "    if (u_height_map != 0) {\n"
    "        vec2 texel = 1.0 / vec2(textureSize(u_normal_texture, 0));\n"
    "        float hx = texture(u_normal_texture, st + vec2(texel.x, 0.0)).r\n"
    "                 - texture(u_normal_texture, st - vec2(texel.x, 0.0)).r;\n"
    "        float hy = texture(u_normal_texture, st - vec2(0.0, texel.y)).r\n"
    "                 - texture(u_normal_texture, st + vec2(0.0, texel.y)).r;\n"
    /* The scale is the height of the map's full range in texel widths;
     * hx and hy are differences across two texels. */
    "        m = normalize(vec3(-0.5 * hx * u_normal_scale, -0.5 * hy * u_normal_scale, 1.0));\n"
    "    } else {\n"
    "        m = texture(u_normal_texture, st).xyz * 2.0 - 1.0;\n"
    "        m.xy *= u_normal_scale;\n"
    "    }\n"
    "    vec3 r = mat3(t, b, n) * m;\n"
    "    return length(r) > 0.0 ? normalize(r) : n;\n"
    "}\n"
    "#endif\n";

/* The fragment shader's main, after its declarations (two strings: C99
 * promises string literals of 4095 characters only). */
static const char *const fragment_main =
    "uniform float u_seam_stretch;\n"
    "uniform vec3 u_light;\n"      /* direction towards the light, eye space */
    "uniform vec3 u_ambient;\n"    /* the three components of §7.1 */
    "uniform vec3 u_diffuse;\n"
    "uniform vec3 u_specular;\n"
    "uniform float u_shininess;\n"
    "uniform vec3 u_wire_color;\n"
    "out vec4 frag_color;\n"
    "void main() {\n"
    "    vec3 n;\n"
    "    if (u_flat != 0) {\n"
    /* The face normal from screen-space derivatives of the eye position:
     * exact for planar triangles, needs no per-face vertex copies, and
     * always points at the viewer (so back faces are lit from their side). */
    "        n = normalize(cross(dFdx(fs_position), dFdy(fs_position)));\n"
    "    } else {\n"
    "        n = normalize(fs_normal);\n"
    "        if (!gl_FrontFacing) n = -n;\n"
    "    }\n"
    /* The material's colour times the vertex colour (the default material
     * is white when the mesh has colours) times the texture. */
    "    vec3 base = u_base_color;\n"
    "    float alpha = u_alpha;\n"
    "#ifdef PBR\n"
    "    vec3 linear_base = srgb_decode(u_base_color);\n"
    "#endif\n"
    "#ifdef USE_COLOR\n"
    "    base *= fs_color.rgb;\n"
    "    alpha *= fs_color.a;\n"
    "#ifdef PBR\n"
    "    linear_base *= fs_color.rgb;\n" /* glTF's COLOR_0 is linear */
    "#endif\n"
    "#endif\n"
    "#ifdef USE_UV\n"
    "    vec2 uv = (u_uv_transform * vec3(fs_uv, 1.0)).xy;\n"
    "    vec2 st = vec2(uv.x, u_uv_flip != 0 ? 1.0 - uv.y : uv.y);\n"
    "#endif\n"
    "#ifdef NORMAL_MAP\n"
    "    n = perturb_normal(n, st);\n"
    "#endif\n"
    "#ifdef TEXTURE\n"
    "    vec4 texel = texture(u_texture, st);\n"
    "    base *= srgb_encode(texel.rgb);\n"
    "    alpha *= texel.a;\n"
    "#ifdef PBR\n"
    "    linear_base *= texel.rgb;\n"
    "#endif\n"
    "#endif\n"
    "    if (u_alpha_mode == 1 && alpha < u_alpha_cutoff) discard;\n"
    "#ifdef CHECKER\n"
    "    vec2 cell = floor(fs_uv * 8.0);\n"
    "    float odd = mod(cell.x + cell.y, 2.0);\n"
    "    base = mix(vec3(0.95, 0.95, 0.95), vec3(0.2, 0.35, 0.85), odd);\n"
    /* Seams the mesh does not split: a triangle interpolating across the
     * texture changes UV far faster per unit of surface than its neighbours
     * (screen-space derivatives of both, so distance and angle cancel). */
    "    float stretch = length(fwidth(fs_uv)) / max(length(fwidth(fs_position)), 1e-20);\n"
    "    if (stretch > u_seam_stretch) base = vec3(0.9, 0.1, 0.1);\n"
    "#else\n"
    "    if (u_checker != 0) base = vec3(1.0, 0.0, 1.0);\n" /* asked for a checker, but no UVs */
    "#endif\n"
    "    vec3 l = normalize(u_light);\n"
    "    vec3 v = normalize(-fs_position);\n"
    "    vec3 hv = normalize(l + v);\n"  /* Blinn's half vector */
    "    float diffuse = max(dot(n, l), 0.0);\n"
    "    float specular = diffuse > 0.0 ? pow(max(dot(n, hv), 0.0), u_shininess) : 0.0;\n"
    "    vec3 c = u_unlit != 0 ? base : base * (u_ambient + diffuse * u_diffuse) + specular * u_specular;\n"
    "    float rough = u_phong_roughness, metal = 0.0;\n"
    "#ifdef PBR\n"
    "    float ao = 1.0;\n"
    "    vec3 emit = u_emissive;\n"
    "    rough = u_roughness;\n"
    "    metal = u_metallic;\n"
    "#ifdef USE_UV\n"
    "    if ((u_pbr_maps & 1) != 0) {\n"
    "        vec4 mr = texture(u_mr_texture, st);\n"
    "        rough *= mr.g;\n"
    "        metal *= mr.b;\n"
    "    }\n"
    "    if ((u_pbr_maps & 2) != 0) ao = 1.0 + u_occlusion_strength * (texture(u_occlusion_texture, st).r - 1.0);\n"
    "    if ((u_pbr_maps & 4) != 0) emit *= texture(u_emissive_texture, st).rgb;\n"
    "#endif\n"
    "    rough = clamp(rough, 0.03, 1.0);\n"
    "    metal = clamp(metal, 0.0, 1.0);\n"
    "    if (u_unlit == 0) {\n"
    "        vec3 nw = normalize(u_view_to_world * n), vw = normalize(u_view_to_world * v);\n"
    "        float nv = max(dot(nw, vw), 1e-4);\n"
    "        vec3 f0 = mix(vec3(0.04), linear_base, metal);\n"
    "        vec3 hdr = linear_base * (1.0 - metal) * irradiance(nw)\n"
    "                 + sky_specular(reflect(-vw, nw), rough) * env_brdf(f0, rough, nv);\n"
    "        c = srgb_encode(aces(hdr * ao + emit));\n"
    "    }\n"
    "#endif\n"
    "    if (u_debug == 1) c = base;\n"
    "    else if (u_debug == 2) c = 0.5 + 0.5 * normalize(u_view_to_world * n);\n"
    "    else if (u_debug == 3) c = vec3(rough);\n"
    "    else if (u_debug == 4) c = vec3(metal);\n"
    "    else if (u_debug == 5) {\n"
    "#ifdef USE_UV\n"
    "        c = vec3(fract(fs_uv), 0.0);\n"
    "#else\n"
    "        c = vec3(1.0, 0.0, 1.0);\n"
    "#endif\n"
    "    }\n"
    "#ifdef WIREFRAME\n"
    "    float d = min(fs_edge.x, min(fs_edge.y, fs_edge.z));\n"
    "    float line = (1.0 - smoothstep(0.5, 1.5, d)) * fs_wire_weight;\n"
    "    c = mix(c, u_wire_color, line);\n"
    "#endif\n"
    "    frag_color = vec4(clamp(c, 0.0, 1.0), u_alpha_mode == 2 ? clamp(alpha, 0.0, 1.0) : 1.0);\n"
    "}\n";

/* Vertex normals as short line segments: each vertex, drawn as a point,
 * becomes a line along its eye-space normal in the geometry stage. */
static const char *const normals_vertex_source =
    "in vec3 a_position;\n"
    "in vec3 a_normal;\n"
    "uniform mat4 u_model_view;\n"
    "uniform mat3 u_normal_matrix;\n"
    "out vec3 vs_normal;\n"
    "void main() {\n"
    "    gl_Position = u_model_view * vec4(a_position, 1.0);\n"
    "    vs_normal = normalize(u_normal_matrix * a_normal);\n"
    "}\n";
static const char *const normals_geometry_source =
    "layout(points) in;\n"
    "layout(line_strip, max_vertices = 2) out;\n"
    "in vec3 vs_normal[];\n"
    "uniform mat4 u_projection;\n"
    "uniform float u_length;\n"
    "void main() {\n"
    "    vec4 p = gl_in[0].gl_Position;\n"
    "    gl_Position = u_projection * p;\n"
    "    EmitVertex();\n"
    "    gl_Position = u_projection * vec4(p.xyz + u_length * vs_normal[0], 1.0);\n"
    "    EmitVertex();\n"
    "    EndPrimitive();\n"
    "}\n";
static const char *const normals_fragment_source =
    "out vec4 frag_color;\n"
    "void main() { frag_color = vec4(0.95, 0.75, 0.1, 1.0); }\n";

/* Grid and axes: coloured lines, blended (the grid fades towards its rim). */
static const char *const line_vertex_source =
    "in vec3 a_position;\n"
    "in vec4 a_color;\n"
    "uniform mat4 u_mvp;\n"
    "out vec4 vs_color;\n"
    "void main() {\n"
    "    vs_color = a_color;\n"
    "    gl_Position = u_mvp * vec4(a_position, 1.0);\n"
    "}\n";
static const char *const line_fragment_source =
    "in vec4 vs_color;\n"
    "out vec4 frag_color;\n"
    "void main() { frag_color = vs_color; }\n";

/* Program variants, compiled on first use: interpolating only the varyings
 * a draw needs keeps llvmpipe's per-vertex outputs and triangle setup small. */
enum { DRAW_BATCH_TRIANGLES = 16384 };

/* PROGRAM_UV: the UV checker; PROGRAM_TEXTURE: the material's texture;
 * PROGRAM_PBR: metallic-roughness shading; PROGRAM_MAPS: the UVs for its
 * metallic-roughness, occlusion and emissive textures. */
enum {
    PROGRAM_WIREFRAME = 1,
    PROGRAM_UV = 2,
    PROGRAM_COLOR = 4,
    PROGRAM_TEXTURE = 8,
    PROGRAM_PBR = 16,
    PROGRAM_MAPS = 32,
    PROGRAM_NORMAL_MAP = 64,
    PROGRAM_COUNT = 128
};

typedef struct program {
    GLuint id;
    GLint model_view, projection, normal_matrix, viewport, edge_mask, use_edge_mask, primitive_base;
    GLint flat, checker, base_color, seam_stretch, light, ambient, diffuse, specular, shininess, wire_color;
    GLint texture, uv_flip, uv_transform;
    GLint alpha, alpha_mode, alpha_cutoff, unlit, debug, phong_roughness;
    GLint metallic, roughness, emissive, occlusion_strength, pbr_maps, mr_texture, occlusion_texture,
        emissive_texture, sky, sh, view_to_world;
    GLint normal_texture, normal_scale, height_map;
} program;

/* A material on the GPU: its colour, and a texture (its own, or the shared
 * fallback checker when `fallback`). */
typedef struct gpu_material {
    float color[3];
    float alpha, alpha_cutoff;
    geo_render_alpha alpha_mode;
    bool double_sided, unlit;
    bool has_specular, pbr;
    float specular[3], shininess;
    float metallic, roughness, emissive[3], occlusion_strength;
    GLuint maps[3]; /* metallic-roughness, occlusion, emissive; 0: none */
    GLuint normal_texture; /* 0: none */
    float normal_scale;
    bool height_map;
    GLuint texture;  /* 0: none */
    bool fallback;   /* texture is the renderer's fallback checker, not owned */
    bool uv_origin_top;
    float uv_transform[9]; /* column-major mat3 */
} gpu_material;

/* One contiguous run of triangles drawn with one material. */
typedef struct draw_range {
    /* Index into materials: the face material, or the mesh's material_count
     * for faces without one; beyond the materials set, the default grey. */
    uint32_t material;
    GLsizei first, count; /* in indices */
} draw_range;

/* The faces of BLEND materials as a BSP tree (§12.5, §12.7), with its
 * fragments on the GPU as unshared vertices; each draw writes their
 * triangles' indices in the tree's back-to-front order for its eye. */
typedef struct transparent_set {
    bool built;       /* for the current upload and materials */
    bool per_object;  /* the tree could not be built: ranges sorted by centre */
    geo_bsp *bsp;
    uint32_t fragment_count;
    uint32_t *first, *corners, *material; /* per fragment: first vertex, corner count, material */
    uint32_t *order, *indices;
    size_t index_count; /* fan triangles of all fragments, times 3 */
    float *range_center; /* 3 per draw range: where the per-object sort measures from */
    GLuint vao, buffers[5]; /* positions, normals, uvs, colors, indices */
} transparent_set;

struct geo_renderer {
    const geo_gl *gl;
    transparent_set transparent;
    GLuint sky_texture; /* made at the first metallic-roughness draw */
    float sky_sh[27];
    uint32_t material_count;
    gpu_material *materials;
    GLuint fallback_texture;
    bool anisotropy_queried;
    float max_anisotropy; /* 0: no GL_EXT_texture_filter_anisotropic */
    uint32_t range_count;
    draw_range *ranges;
    program programs[PROGRAM_COUNT];
    GLuint normals_program;
    GLint normals_model_view, normals_projection, normals_matrix, normals_length;
    GLsizei vertex_count;
    GLuint vao, buffers[5]; /* positions, normals, uvs, colors, indices */
    GLsizei index_count;
    bool has_uv, has_color, has_edge_mask;
    GLuint edge_texture, edge_buffer; /* per-triangle polygon edge bits (a buffer texture) */
    geo_render_reorder reorder;
    geo_render_upload_stats upload_stats;
    GLuint line_program, line_vao, line_buffer; /* grid and axes */
    GLint line_mvp;
    float center[3], radius, box_min[3];
    float line_width;  /* last set; 0: not yet */
    bool no_wide_lines; /* LineWidth above 1 fails here */
};

static geo_status compile3(const geo_gl *gl, GLenum kind, const char *defines, const char *source,
                           const char *more, const char *last, GLuint *out)
{
    const char *parts[5] = {"#version 330 core\n", defines, source, more, last};
    GLuint shader = gl->CreateShader(kind);
    gl->ShaderSource(shader, 5, parts, NULL);
    gl->CompileShader(shader);
    GLint ok = 0;
    gl->GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024] = "";
        gl->GetShaderInfoLog(shader, sizeof log, NULL, log);
        gl->DeleteShader(shader);
        return geo_fail(GEO_ERR_UNSUPPORTED, "renderer: shader compilation failed: %s", log);
    }
    *out = shader;
    return GEO_OK;
}

static geo_status compile(const geo_gl *gl, GLenum kind, const char *defines, const char *source, GLuint *out)
{
    return compile3(gl, kind, defines, source, "", "", out);
}

static geo_status build_program(const geo_gl *gl, unsigned variant, program *out)
{
    bool wireframe = variant & PROGRAM_WIREFRAME;
    char defines[512];
    snprintf(defines, sizeof defines, "%s%s%s%s%s%s%s", wireframe ? "#define WIREFRAME 1\n" : "",
             variant & (PROGRAM_UV | PROGRAM_TEXTURE | PROGRAM_MAPS | PROGRAM_NORMAL_MAP) ? "#define USE_UV 1\n" : "",
             variant & PROGRAM_NORMAL_MAP ? "#define NORMAL_MAP 1\n" : "",
             variant & PROGRAM_PBR ? "#define PBR 1\n" : "",
             variant & PROGRAM_UV ? "#define CHECKER 1\n" : "", variant & PROGRAM_TEXTURE ? "#define TEXTURE 1\n" : "",
             variant & PROGRAM_COLOR ? "#define USE_COLOR 1\n" : "");
    /* Without the geometry stage the vertex shader feeds the fragment shader directly. */
    char vs_defines[768];
    snprintf(vs_defines, sizeof vs_defines, "%s%s", defines,
             wireframe ? "" : "#define vs_position fs_position\n#define vs_normal fs_normal\n"
                              "#define vs_uv fs_uv\n#define vs_color fs_color\n");
    const char *fs_defines = defines;
    GLuint shaders[3] = {0, 0, 0};
    int count = 0;
    geo_status s = compile(gl, GL_VERTEX_SHADER, vs_defines, vertex_source, &shaders[count]);
    if (s)
        return s;
    count++;
    if (wireframe) {
        s = compile(gl, GL_GEOMETRY_SHADER, defines, geometry_source, &shaders[count]);
        if (s)
            goto done;
        count++;
    }
    s = compile3(gl, GL_FRAGMENT_SHADER, fs_defines, fragment_declarations, normal_map_source, fragment_main,
                 &shaders[count]);
    if (s)
        goto done;
    count++;
    GLuint id = gl->CreateProgram();
    for (int i = 0; i < count; i++)
        gl->AttachShader(id, shaders[i]);
    gl->BindAttribLocation(id, ATTR_POSITION, "a_position");
    gl->BindAttribLocation(id, ATTR_NORMAL, "a_normal");
    gl->BindAttribLocation(id, ATTR_UV, "a_uv");
    gl->BindAttribLocation(id, ATTR_COLOR, "a_color");
    gl->BindFragDataLocation(id, 0, "frag_color");
    gl->LinkProgram(id);
    GLint ok = 0;
    gl->GetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[1024] = "";
        gl->GetProgramInfoLog(id, sizeof log, NULL, log);
        gl->DeleteProgram(id);
        s = geo_fail(GEO_ERR_UNSUPPORTED, "renderer: shader link failed: %s", log);
        goto done;
    }
    out->id = id;
#define UNIFORM(field, name) out->field = gl->GetUniformLocation(id, name)
    UNIFORM(model_view, "u_model_view");
    UNIFORM(projection, "u_projection");
    UNIFORM(normal_matrix, "u_normal_matrix");
    UNIFORM(viewport, "u_viewport");
    UNIFORM(edge_mask, "u_edge_mask");
    UNIFORM(use_edge_mask, "u_use_edge_mask");
    UNIFORM(primitive_base, "u_primitive_base");
    UNIFORM(flat, "u_flat");
    UNIFORM(checker, "u_checker");
    UNIFORM(base_color, "u_base_color");
    UNIFORM(seam_stretch, "u_seam_stretch");
    UNIFORM(light, "u_light");
    UNIFORM(ambient, "u_ambient");
    UNIFORM(diffuse, "u_diffuse");
    UNIFORM(specular, "u_specular");
    UNIFORM(shininess, "u_shininess");
    UNIFORM(wire_color, "u_wire_color");
    UNIFORM(texture, "u_texture");
    UNIFORM(uv_flip, "u_uv_flip");
    UNIFORM(uv_transform, "u_uv_transform");
    UNIFORM(alpha, "u_alpha");
    UNIFORM(alpha_mode, "u_alpha_mode");
    UNIFORM(alpha_cutoff, "u_alpha_cutoff");
    UNIFORM(unlit, "u_unlit");
    UNIFORM(debug, "u_debug");
    UNIFORM(phong_roughness, "u_phong_roughness");
    UNIFORM(metallic, "u_metallic");
    UNIFORM(roughness, "u_roughness");
    UNIFORM(emissive, "u_emissive");
    UNIFORM(occlusion_strength, "u_occlusion_strength");
    UNIFORM(pbr_maps, "u_pbr_maps");
    UNIFORM(mr_texture, "u_mr_texture");
    UNIFORM(occlusion_texture, "u_occlusion_texture");
    UNIFORM(emissive_texture, "u_emissive_texture");
    UNIFORM(sky, "u_sky");
    UNIFORM(sh, "u_sh");
    UNIFORM(view_to_world, "u_view_to_world");
    UNIFORM(normal_texture, "u_normal_texture");
    UNIFORM(normal_scale, "u_normal_scale");
    UNIFORM(height_map, "u_height_map");
#undef UNIFORM
done:
    for (int i = 0; i < count; i++)
        gl->DeleteShader(shaders[i]);
    return s;
}

static geo_status build_normals_program(geo_renderer *r)
{
    const geo_gl *gl = r->gl;
    GLuint shaders[3];
    geo_status s = compile(gl, GL_VERTEX_SHADER, "", normals_vertex_source, &shaders[0]);
    if (s)
        return s;
    if ((s = compile(gl, GL_GEOMETRY_SHADER, "", normals_geometry_source, &shaders[1]))) {
        gl->DeleteShader(shaders[0]);
        return s;
    }
    if ((s = compile(gl, GL_FRAGMENT_SHADER, "", normals_fragment_source, &shaders[2]))) {
        gl->DeleteShader(shaders[0]);
        gl->DeleteShader(shaders[1]);
        return s;
    }
    GLuint id = gl->CreateProgram();
    for (int i = 0; i < 3; i++)
        gl->AttachShader(id, shaders[i]);
    gl->BindAttribLocation(id, ATTR_POSITION, "a_position");
    gl->BindAttribLocation(id, ATTR_NORMAL, "a_normal");
    gl->BindFragDataLocation(id, 0, "frag_color");
    gl->LinkProgram(id);
    for (int i = 0; i < 3; i++)
        gl->DeleteShader(shaders[i]);
    GLint ok = 0;
    gl->GetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        gl->DeleteProgram(id);
        return geo_fail(GEO_ERR_UNSUPPORTED, "renderer: normals program link failed");
    }
    r->normals_program = id;
    r->normals_model_view = gl->GetUniformLocation(id, "u_model_view");
    r->normals_projection = gl->GetUniformLocation(id, "u_projection");
    r->normals_matrix = gl->GetUniformLocation(id, "u_normal_matrix");
    r->normals_length = gl->GetUniformLocation(id, "u_length");
    return GEO_OK;
}

geo_status geo_renderer_create(const geo_gl *gl, geo_renderer **out)
{
    *out = NULL;
    geo_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return geo_fail_oom();
    r->gl = gl;
    /* The plain variant now, so a context that cannot run our shaders fails here. */
    geo_status s = build_program(gl, 0, &r->programs[0]);
    if (s) {
        geo_renderer_destroy(r);
        return s;
    }
    gl->GenVertexArrays(1, &r->vao);
    gl->GenBuffers(5, r->buffers);
    *out = r;
    return GEO_OK;
}

static void release_materials(geo_renderer *r);

/* Forgets the transparent faces (a new upload or new materials); the GL
 * objects stay for the next build. */
static void transparent_reset(geo_renderer *r)
{
    transparent_set *t = &r->transparent;
    geo_bsp_destroy(t->bsp);
    free(t->first);
    free(t->corners);
    free(t->material);
    free(t->order);
    free(t->indices);
    free(t->range_center);
    GLuint vao = t->vao, buffers[5];
    memcpy(buffers, t->buffers, sizeof buffers);
    memset(t, 0, sizeof *t);
    t->vao = vao;
    memcpy(t->buffers, buffers, sizeof buffers);
}

void geo_renderer_destroy(geo_renderer *r)
{
    if (!r)
        return;
    const geo_gl *gl = r->gl;
    transparent_reset(r);
    if (r->sky_texture)
        gl->DeleteTextures(1, &r->sky_texture);
    if (r->transparent.vao) {
        gl->DeleteVertexArrays(1, &r->transparent.vao);
        gl->DeleteBuffers(5, r->transparent.buffers);
    }
    for (int p = 0; p < PROGRAM_COUNT; p++)
        if (r->programs[p].id)
            gl->DeleteProgram(r->programs[p].id);
    if (r->normals_program)
        gl->DeleteProgram(r->normals_program);
    if (r->vao) {
        gl->DeleteVertexArrays(1, &r->vao);
        gl->DeleteBuffers(5, r->buffers);
    }
    if (r->edge_texture) {
        gl->DeleteTextures(1, &r->edge_texture);
        gl->DeleteBuffers(1, &r->edge_buffer);
    }
    if (r->line_program) {
        gl->DeleteProgram(r->line_program);
        gl->DeleteVertexArrays(1, &r->line_vao);
        gl->DeleteBuffers(1, &r->line_buffer);
    }
    release_materials(r);
    if (r->fallback_texture)
        gl->DeleteTextures(1, &r->fallback_texture);
    free(r->ranges);
    free(r);
}

/* ---- materials and textures (§10) ------------------------------------- */

void geo_render_material_init(geo_render_material *m)
{
    memset(m, 0, sizeof *m);
    m->color[0] = m->color[1] = m->color[2] = m->color[3] = 1.0f;
    m->alpha_cutoff = 0.5f;
    m->metallic = m->roughness = 1.0f; /* glTF's defaults, for a material made pbr */
    m->occlusion_strength = 1.0f;
    m->normal_scale = 1.0f;
}

static void release_materials(geo_renderer *r)
{
    for (uint32_t i = 0; i < r->material_count; i++) {
        if (r->materials[i].texture && !r->materials[i].fallback)
            r->gl->DeleteTextures(1, &r->materials[i].texture);
        for (int k = 0; k < 3; k++)
            if (r->materials[i].maps[k])
                r->gl->DeleteTextures(1, &r->materials[i].maps[k]);
        if (r->materials[i].normal_texture)
            r->gl->DeleteTextures(1, &r->materials[i].normal_texture);
    }
    free(r->materials);
    r->materials = NULL;
    r->material_count = 0;
}

/* The largest anisotropy the GL allows, 0 without the extension (queried
 * once: core profiles list extensions one by one). */
static float max_anisotropy(geo_renderer *r)
{
    if (r->anisotropy_queried)
        return r->max_anisotropy;
    r->anisotropy_queried = true;
    const geo_gl *gl = r->gl;
    GLint n = 0;
    gl->GetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; i++) {
        const char *e = (const char *)gl->GetStringi(GL_EXTENSIONS, (GLuint)i);
        if (e && (strcmp(e, "GL_EXT_texture_filter_anisotropic") == 0 ||
                  strcmp(e, "GL_ARB_texture_filter_anisotropic") == 0)) {
            GLfloat v = 0.0f;
            gl->GetFloatv(0x84FF /* GL_MAX_TEXTURE_MAX_ANISOTROPY */, &v);
            r->max_anisotropy = v >= 1.0f ? v : 0.0f;
            break;
        }
    }
    gl->GetError(); /* a GL without the query has said so; not this draw's error */
    return r->max_anisotropy;
}

static GLint valid_wrap(int32_t v)
{
    return v == GL_CLAMP_TO_EDGE || v == GL_MIRRORED_REPEAT || v == GL_REPEAT ? v : GL_REPEAT;
}

/* Filters for a sampler; minification defaults to trilinear (§10.4: two
 * MIP levels, each bilinearly filtered, blended by the footprint). */
static void set_sampling(geo_renderer *r, const geo_render_material *m)
{
    const geo_gl *gl = r->gl;
    GLint mag = m && (m->mag_filter == GL_NEAREST || m->mag_filter == GL_LINEAR) ? m->mag_filter : GL_LINEAR;
    GLint min = GL_LINEAR_MIPMAP_LINEAR;
    if (m && (m->min_filter == GL_NEAREST || m->min_filter == GL_LINEAR || m->min_filter == GL_NEAREST_MIPMAP_NEAREST ||
              m->min_filter == GL_LINEAR_MIPMAP_NEAREST || m->min_filter == GL_NEAREST_MIPMAP_LINEAR ||
              m->min_filter == GL_LINEAR_MIPMAP_LINEAR))
        min = m->min_filter;
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, valid_wrap(m ? m->wrap_s : 0));
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, valid_wrap(m ? m->wrap_t : 0));
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
    float aniso = max_anisotropy(r);
    if (aniso > 0.0f && (min == GL_LINEAR_MIPMAP_LINEAR || min == GL_LINEAR_MIPMAP_NEAREST))
        gl->TexParameterf(GL_TEXTURE_2D, 0x84FE /* GL_TEXTURE_MAX_ANISOTROPY */, aniso < 16.0f ? aniso : 16.0f);
}

/* The next MIP level (§10.4): each texel the mean of the 2 x 2 it covers
 * (a last odd row or column joins the texel before it), averaged as light,
 * so sRGB texels are decoded first and encoded after. Made here rather than
 * by glGenerateMipmap, which on llvmpipe compiles blit shaders at the first
 * use: the spider's upload (five textures, the largest 768 x 768) took 0.19 CPU-s that way, 0.01 this way. */
static void next_level(const unsigned char *src, size_t src_stride, uint32_t w, uint32_t h, unsigned char *dst,
                       uint32_t nw, uint32_t nh, const float *decode, const unsigned char *encode)
{
    for (uint32_t y = 0; y < nh; y++) {
        uint32_t y0 = 2 * y, y1 = 2 * y + 1 < h ? 2 * y + 1 : 2 * y;
        uint32_t y2 = y == nh - 1 && 2 * y + 2 < h ? 2 * y + 2 : y1; /* odd height: the last row too */
        for (uint32_t x = 0; x < nw; x++) {
            uint32_t x0 = 2 * x, x1 = 2 * x + 1 < w ? 2 * x + 1 : 2 * x;
            uint32_t x2 = x == nw - 1 && 2 * x + 2 < w ? 2 * x + 2 : x1;
            const uint32_t xs[3] = {x0, x1, x2}, ys[3] = {y0, y1, y2};
            int nx = x2 != x1 ? 3 : 2, ny = y2 != y1 ? 3 : 2;
            float sum[4] = {0, 0, 0, 0};
            for (int j = 0; j < ny; j++)
                for (int i = 0; i < nx; i++) {
                    const unsigned char *p = src + (size_t)ys[j] * src_stride + 4 * (size_t)xs[i];
                    for (int k = 0; k < 3; k++)
                        sum[k] += decode[p[k]];
                    sum[3] += (float)p[3];
                }
            float inv = 1.0f / (float)(nx * ny);
            unsigned char *q = dst + 4 * ((size_t)y * nw + x);
            for (int k = 0; k < 3; k++) {
                int i = (int)(sum[k] * inv * 4095.0f + 0.5f);
                q[k] = encode[i < 0 ? 0 : i > 4095 ? 4095 : i];
            }
            q[3] = (unsigned char)(sum[3] * inv + 0.5f);
        }
    }
}

/* The whole MIP chain after level 0, level by level. */
static void upload_mip_levels(const geo_gl *gl, const unsigned char *texels, size_t stride, uint32_t w, uint32_t h,
                              bool srgb, GLint internal)
{
    float decode[256];
    unsigned char *encode = malloc(4096);
    unsigned char *a = malloc((size_t)((w + 1) / 2) * ((h + 1) / 2) * 4 + 4);
    unsigned char *b = malloc((size_t)((w + 1) / 2) * ((h + 1) / 2) * 4 + 4);
    if (!encode || !a || !b) { /* no memory for the chain: let the GL make it */
        free(encode);
        free(a);
        free(b);
        gl->GenerateMipmap(GL_TEXTURE_2D);
        return;
    }
    for (int i = 0; i < 256; i++) {
        float c = (float)i / 255.0f;
        decode[i] = srgb ? (c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f)) : c;
    }
    for (int i = 0; i < 4096; i++) {
        float c = (float)i / 4095.0f;
        float e = srgb ? (c <= 0.0031308f ? 12.92f * c : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f) : c;
        encode[i] = (unsigned char)(e * 255.0f + 0.5f);
    }
    const unsigned char *src = texels;
    size_t src_stride = stride;
    GLint level = 0;
    gl->PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    while (w > 1 || h > 1) {
        uint32_t nw = w > 1 ? w / 2 : 1, nh = h > 1 ? h / 2 : 1;
        unsigned char *dst = src == a ? b : a;
        next_level(src, src_stride, w, h, dst, nw, nh, decode, encode);
        gl->TexImage2D(GL_TEXTURE_2D, ++level, internal, (GLsizei)nw, (GLsizei)nh, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                       dst);
        src = dst;
        src_stride = (size_t)nw * 4;
        w = nw;
        h = nh;
    }
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, level);
    free(encode);
    free(a);
    free(b);
}

/* RGBA8 texels (rows top first, so image row 0 is t = 0) with a full MIP chain. */
static GLuint make_texture(geo_renderer *r, const unsigned char *texels, size_t stride, uint32_t w, uint32_t h,
                           bool srgb, const geo_render_material *m)
{
    const geo_gl *gl = r->gl;
    GLuint t = 0;
    gl->GenTextures(1, &t);
    gl->ActiveTexture(GL_TEXTURE1);
    gl->BindTexture(GL_TEXTURE_2D, t);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->PixelStorei(GL_UNPACK_ROW_LENGTH, (GLint)(stride / 4));
    GLint internal = srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8;
    gl->TexImage2D(GL_TEXTURE_2D, 0, internal, (GLsizei)w, (GLsizei)h, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels);
    upload_mip_levels(gl, texels, stride, w, h, srgb, internal);
    gl->PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    set_sampling(r, m);
    gl->BindTexture(GL_TEXTURE_2D, 0);
    gl->ActiveTexture(GL_TEXTURE0);
    return t;
}

/* Magenta and near-black cells, 8 x 8 across the texture, sampled nearest
 * so the cells stay sharp: a texture that did not load is seen at once. */
static GLuint fallback_texture(geo_renderer *r)
{
    if (r->fallback_texture)
        return r->fallback_texture;
    enum { SIDE = 64, CELL = 8 };
    unsigned char *texels = malloc(SIDE * SIDE * 4);
    if (!texels)
        return 0;
    unsigned char *p = texels;
    for (int y = 0; y < SIDE; y++)
        for (int x = 0; x < SIDE; x++, p += 4) {
            bool odd = ((x / CELL) + (y / CELL)) % 2 != 0;
            p[0] = odd ? 255 : 30, p[1] = odd ? 0 : 30, p[2] = odd ? 255 : 30, p[3] = 255;
        }
    geo_render_material m;
    geo_render_material_init(&m);
    m.mag_filter = GL_NEAREST;
    r->fallback_texture = make_texture(r, texels, SIDE * 4, SIDE, SIDE, false, &m);
    free(texels);
    return r->fallback_texture;
}

geo_status geo_renderer_set_materials(geo_renderer *r, const geo_render_material *materials, uint32_t count)
{
    release_materials(r);
    transparent_reset(r);
    if (count == 0)
        return GEO_OK;
    r->materials = calloc(count, sizeof *r->materials);
    if (!r->materials)
        return geo_fail_oom();
    r->material_count = count;
    const geo_gl *gl = r->gl;
    GLint max_size = 0;
    gl->GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    geo_status result = GEO_OK;
    for (uint32_t i = 0; i < count; i++) {
        const geo_render_material *m = &materials[i];
        gpu_material *g = &r->materials[i];
        for (int k = 0; k < 3; k++)
            g->color[k] = isfinite(m->color[k]) ? m->color[k] : 1.0f;
        g->alpha = isfinite(m->color[3]) ? (m->color[3] < 0.0f ? 0.0f : m->color[3] > 1.0f ? 1.0f : m->color[3]) : 1.0f;
        g->alpha_mode = m->alpha_mode == GEO_RENDER_ALPHA_MASK || m->alpha_mode == GEO_RENDER_ALPHA_BLEND
                            ? m->alpha_mode
                            : GEO_RENDER_ALPHA_OPAQUE;
        g->alpha_cutoff = isfinite(m->alpha_cutoff) ? m->alpha_cutoff : 0.5f;
        g->double_sided = m->double_sided;
        g->unlit = m->unlit;
        g->has_specular = m->has_specular;
        for (int k = 0; k < 3; k++) {
            g->specular[k] = m->has_specular && isfinite(m->specular[k]) ? m->specular[k] : 0.0f;
            g->emissive[k] = isfinite(m->emissive[k]) && m->emissive[k] > 0.0f ? m->emissive[k] : 0.0f;
        }
        /* Ns below 1 would light the whole hemisphere; 1 is the broadest lobe. */
        g->shininess = isfinite(m->shininess) && m->shininess > 1.0f ? m->shininess : 1.0f;
        g->pbr = m->pbr && !m->unlit;
        g->metallic = isfinite(m->metallic) ? m->metallic : 1.0f;
        g->roughness = isfinite(m->roughness) ? m->roughness : 1.0f;
        g->occlusion_strength = isfinite(m->occlusion_strength) ? m->occlusion_strength : 1.0f;
        const geo_image *maps[3] = {m->metallic_roughness, m->occlusion, m->emissive_texture};
        const geo_image *nm = m->normal_map;
        if (nm && nm->channels == 4 && nm->type == GEO_PIXEL_U8 && nm->stride % 4 == 0 &&
            nm->width <= (uint32_t)max_size && nm->height <= (uint32_t)max_size) {
            g->normal_texture = make_texture(r, nm->data, nm->stride, nm->width, nm->height, false, m);
            g->normal_scale = isfinite(m->normal_scale) ? m->normal_scale : 1.0f;
            g->height_map = m->normal_is_height;
        }
        for (int k = 0; k < 3 && g->pbr; k++) {
            const geo_image *mi = maps[k];
            if (mi && mi->channels == 4 && mi->type == GEO_PIXEL_U8 && mi->stride % 4 == 0 &&
                mi->width <= (uint32_t)max_size && mi->height <= (uint32_t)max_size)
                g->maps[k] = make_texture(r, mi->data, mi->stride, mi->width, mi->height, k == 2, m);
        }
        g->uv_origin_top = m->uv_origin_top;
        static const float identity[6] = {1, 0, 0, 0, 1, 0};
        const float *t = identity;
        if (m->has_uv_transform) {
            bool finite = true;
            for (int k = 0; k < 6; k++)
                finite = finite && isfinite(m->uv_transform[k]);
            t = finite ? m->uv_transform : identity;
        }
        const float columns[9] = {t[0], t[3], 0, t[1], t[4], 0, t[2], t[5], 1};
        memcpy(g->uv_transform, columns, sizeof columns);
        const geo_image *im = m->texture;
        bool usable = im && im->channels == 4 && im->type == GEO_PIXEL_U8 && im->stride % 4 == 0;
        if (usable && (im->width > (uint32_t)max_size || im->height > (uint32_t)max_size)) {
            if (!result)
                result = geo_fail(GEO_ERR_LIMIT, "renderer: material %u: texture %ux%u exceeds the GL's %d texels a side",
                                  i, im->width, im->height, max_size);
            usable = false;
        }
        if (usable) {
            g->texture = make_texture(r, im->data, im->stride, im->width, im->height, m->texture_srgb, m);
        } else if (im || m->texture_missing) {
            g->texture = fallback_texture(r);
            g->fallback = true;
        }
    }
    GLenum err = gl->GetError();
    if (err == GL_OUT_OF_MEMORY)
        return geo_fail(GEO_ERR_OUT_OF_MEMORY, "renderer: out of GPU memory for the textures");
    return result;
}

/* ---- upload ------------------------------------------------------------- */

/* Area-weighted vertex normals (the cross product's length is twice the area). */
static float *area_weighted_normals(const geo_mesh *mesh, const uint32_t *tri, size_t triangles)
{
    float *n = calloc((size_t)mesh->vertex_count * 3 + 1, sizeof *n);
    if (!n)
        return NULL;
    const float *p = mesh->positions;
    for (size_t t = 0; t < triangles; t++) {
        const uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
        geo_vec3 pa = geo_v3_load(p + 3 * (size_t)a);
        geo_vec3 fn = geo_v3_cross(geo_v3_sub(geo_v3_load(p + 3 * (size_t)b), pa),
                                   geo_v3_sub(geo_v3_load(p + 3 * (size_t)c), pa));
        for (int k = 0; k < 3; k++) {
            float *dst = n + 3 * (size_t)tri[3 * t + k];
            dst[0] += fn.x;
            dst[1] += fn.y;
            dst[2] += fn.z;
        }
    }
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        geo_vec3 x = geo_v3_load(n + 3 * (size_t)v);
        float len = geo_v3_length(x);
        geo_v3_store(len > 0.0f ? geo_v3_scale(x, 1.0f / len) : geo_v3(0, 0, 1), n + 3 * (size_t)v);
    }
    return n;
}

void geo_renderer_set_reorder(geo_renderer *r, geo_render_reorder mode) { r->reorder = mode; }

void geo_renderer_upload_stats(const geo_renderer *r, geo_render_upload_stats *out) { *out = r->upload_stats; }

/* The order a mesh already has is kept when a 32-entry FIFO misses less than
 * this per triangle: well-ordered meshes (scanned, subdivided, or written by
 * a tool that optimised them) sit at 0.6-0.9, and on llvmpipe a reordered
 * copy of CGAL's bunny refined to 1.2 M triangles draws no faster than the
 * original, so the optimisation (0.4 CPU-s there) would not pay for itself;
 * a shuffled or badly exported mesh misses 2-3 times per triangle, and the
 * same bunny shuffled draws in half the time once reordered (bench_render). */
#define REORDER_ACMR_THRESHOLD 1.2

/* Sorts the triangles by face material, stably (counting sort: ids in
 * order, faces without a material last, as id material_count), recording one draw range per
 * material used. A mesh with one material or none keeps its order and gets
 * one range. *upload may point into the mesh; a sorted copy goes to *tri
 * (allocated here when NULL), and the edge masks follow their triangles. */
static geo_status group_by_material(geo_renderer *r, const geo_mesh *mesh, const uint32_t **upload, uint32_t **tri,
                                    unsigned char **edge_mask, size_t triangles)
{
    free(r->ranges);
    r->ranges = NULL;
    r->range_count = 0;
    const uint32_t keys = mesh->material_count + 1; /* the last: no material */
    uint32_t *key = NULL, *start = NULL, *sorted = NULL;
    unsigned char *moved = NULL;
    geo_status s = GEO_OK;
    bool mixed = false;
    if (mesh->face_materials && triangles > 0) {
        key = malloc(triangles * sizeof *key);
        start = calloc((size_t)keys + 1, sizeof *start);
        if (!key || !start) {
            s = geo_fail_oom();
            goto done;
        }
        size_t t = 0;
        for (uint32_t f = 0; f < mesh->face_count; f++) {
            uint32_t n = geo_mesh_face_size(mesh, f), m = mesh->face_materials[f];
            if (m >= mesh->material_count)
                m = keys - 1;
            for (uint32_t i = 1; i + 1 < n; i++)
                key[t++] = m;
        }
        for (t = 0; t < triangles; t++) {
            start[key[t] + 1]++;
            mixed = mixed || key[t] != key[0];
        }
    }
    if (!mixed) {
        r->ranges = malloc(sizeof *r->ranges);
        if (!r->ranges) {
            s = geo_fail_oom();
            goto done;
        }
        r->ranges[0] = (draw_range){key ? key[0] : mesh->material_count, 0, (GLsizei)(triangles * 3)};
        r->range_count = 1;
        goto done;
    }
    uint32_t used = 0;
    for (uint32_t k = 0; k < keys; k++) {
        used += start[k + 1] > 0;
        start[k + 1] += start[k];
    }
    r->ranges = malloc(used * sizeof *r->ranges);
    sorted = malloc(triangles * 3 * sizeof *sorted + 4);
    if (*edge_mask)
        moved = malloc(triangles + 1);
    if (!r->ranges || !sorted || (*edge_mask && !moved)) {
        s = geo_fail_oom();
        goto done;
    }
    for (uint32_t k = 0; k < keys; k++)
        if (start[k + 1] > start[k])
            r->ranges[r->range_count++] = (draw_range){k, (GLsizei)(start[k] * 3), (GLsizei)((start[k + 1] - start[k]) * 3)};
    for (size_t t = 0; t < triangles; t++) {
        uint32_t d = start[key[t]]++;
        memcpy(sorted + 3 * (size_t)d, *upload + 3 * t, 3 * sizeof *sorted);
        if (moved)
            moved[d] = (*edge_mask)[t];
    }
    free(*tri);
    *tri = sorted;
    *upload = sorted;
    sorted = NULL;
    if (moved) {
        free(*edge_mask);
        *edge_mask = moved;
        moved = NULL;
    }
done:
    free(key);
    free(start);
    free(sorted);
    free(moved);
    return s;
}

geo_status geo_renderer_upload(geo_renderer *r, const geo_mesh *mesh)
{
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    transparent_reset(r);
    uint64_t triangles = 0;
    bool pure_triangles = true;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        if (n >= 3)
            triangles += n - 2;
        pure_triangles = pure_triangles && n == 3;
    }
    if (triangles * 3 > (uint64_t)INT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "renderer: %llu triangles exceed one draw call",
                        (unsigned long long)triangles);
    const size_t index_count = (size_t)triangles * 3;
    /* Polygons become fans from their first corner, as geo_mesh_triangulate_fan
     * does; each fan triangle records which of its edges are the polygon's
     * (bit k: the edge opposite corner k) so the wireframe skips diagonals. */
    /* A pure triangle mesh's index array goes up as it is unless reordered. */
    const uint32_t *upload = mesh->indices;
    uint32_t *tri = pure_triangles ? NULL : malloc(index_count * sizeof *tri + 4);
    unsigned char *edge_mask = pure_triangles ? NULL : malloc((size_t)triangles + 1);
    uint32_t *order = NULL;
    float *normals = NULL;
    if (!pure_triangles && (!tri || !edge_mask)) {
        s = geo_fail_oom();
        goto done;
    }
    if (!pure_triangles) {
        upload = tri;
        size_t k = 0, t = 0;
        for (uint32_t f = 0; f < mesh->face_count; f++) {
            const uint32_t *c = geo_mesh_face(mesh, f);
            uint32_t n = geo_mesh_face_size(mesh, f);
            for (uint32_t i = 1; i + 1 < n; i++) {
                tri[k++] = c[0];
                tri[k++] = c[i];
                tri[k++] = c[i + 1];
                edge_mask[t++] = (unsigned char)(1u | (i + 2 == n ? 2u : 0u) | (i == 1 ? 4u : 0u));
            }
        }
    }
    memset(&r->upload_stats, 0, sizeof r->upload_stats);
    r->upload_stats.triangles = triangles;
    /* One draw range per material, so each binds its texture once. */
    s = group_by_material(r, mesh, &upload, &tri, &edge_mask, (size_t)triangles);
    if (s)
        goto done;
    r->upload_stats.material_ranges = r->range_count;
    if (!mesh->normals) {
        normals = area_weighted_normals(mesh, upload, (size_t)triangles);
        if (!normals) {
            s = geo_fail_oom();
            goto done;
        }
    }
    /* Frame the bounding sphere: it bounds the mesh from every direction. */
    geo_bounds b;
    geo_mesh_bounds(mesh, &b);
    memcpy(r->center, b.center, sizeof r->center);
    memcpy(r->box_min, b.min, sizeof r->box_min);
    r->radius = b.radius > 0.0f ? b.radius : 1.0f;
    if (r->reorder != GEO_RENDER_REORDER_NEVER && triangles > 0) {
        geo_vertex_cache_stats before;
        s = geo_vertex_cache_analyze(upload, index_count, mesh->vertex_count, 32, &before);
        if (s)
            goto done;
        r->upload_stats.acmr_before = r->upload_stats.acmr_after = before.acmr;
        if (r->reorder == GEO_RENDER_REORDER_ALWAYS || before.acmr > REORDER_ACMR_THRESHOLD) {
            if (edge_mask && !(order = malloc((size_t)triangles * sizeof *order))) {
                s = geo_fail_oom();
                goto done;
            }
            if (!tri && !(tri = malloc(index_count * sizeof *tri + 4))) {
                s = geo_fail_oom();
                goto done;
            }
            /* Each material's range on its own, so the ranges stay contiguous. */
            for (uint32_t g = 0; g < r->range_count && !s; g++) {
                size_t first = (size_t)r->ranges[g].first, n = (size_t)r->ranges[g].count;
                s = geo_mesh_optimize_vertex_cache(tri + first, upload + first, n, mesh->vertex_count, NULL,
                                                   order ? order + first / 3 : NULL);
                for (size_t t = 0; order && t < n / 3; t++)
                    order[first / 3 + t] += (uint32_t)(first / 3);
            }
            if (s)
                goto done;
            upload = tri;
            if (edge_mask) {
                /* The masks follow their triangles. */
                unsigned char *moved = malloc((size_t)triangles + 1);
                if (!moved) {
                    s = geo_fail_oom();
                    goto done;
                }
                for (size_t t = 0; t < (size_t)triangles; t++)
                    moved[t] = edge_mask[order[t]];
                free(edge_mask);
                edge_mask = moved;
            }
            geo_vertex_cache_stats after;
            geo_vertex_cache_analyze(upload, index_count, mesh->vertex_count, 32, &after);
            r->upload_stats.acmr_after = after.acmr;
            r->upload_stats.reordered = true;
        }
    }
    const geo_gl *gl = r->gl;
    const GLsizeiptr nv = (GLsizeiptr)mesh->vertex_count;
    gl->BindVertexArray(r->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[0]);
    gl->BufferData(GL_ARRAY_BUFFER, nv * 3 * (GLsizeiptr)sizeof(float), mesh->positions, GL_STATIC_DRAW);
    gl->VertexAttribPointer(ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, 0, NULL);
    gl->EnableVertexAttribArray(ATTR_POSITION);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[1]);
    gl->BufferData(GL_ARRAY_BUFFER, nv * 3 * (GLsizeiptr)sizeof(float), mesh->normals ? mesh->normals : normals,
                   GL_STATIC_DRAW);
    gl->VertexAttribPointer(ATTR_NORMAL, 3, GL_FLOAT, GL_FALSE, 0, NULL);
    gl->EnableVertexAttribArray(ATTR_NORMAL);
    r->has_uv = mesh->uvs != NULL;
    if (r->has_uv) {
        gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[2]);
        gl->BufferData(GL_ARRAY_BUFFER, nv * 2 * (GLsizeiptr)sizeof(float), mesh->uvs, GL_STATIC_DRAW);
        gl->VertexAttribPointer(ATTR_UV, 2, GL_FLOAT, GL_FALSE, 0, NULL);
        gl->EnableVertexAttribArray(ATTR_UV);
    } else {
        gl->DisableVertexAttribArray(ATTR_UV);
    }
    r->has_color = mesh->colors != NULL;
    if (r->has_color) {
        gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[3]);
        gl->BufferData(GL_ARRAY_BUFFER, nv * 4 * (GLsizeiptr)sizeof(float), mesh->colors, GL_STATIC_DRAW);
        gl->VertexAttribPointer(ATTR_COLOR, 4, GL_FLOAT, GL_FALSE, 0, NULL);
        gl->EnableVertexAttribArray(ATTR_COLOR);
    } else {
        gl->DisableVertexAttribArray(ATTR_COLOR);
    }
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->buffers[4]);
    gl->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(index_count * sizeof(uint32_t)), upload, GL_STATIC_DRAW);
    gl->BindVertexArray(0);
    r->has_edge_mask = edge_mask != NULL;
    if (edge_mask) {
        if (!r->edge_texture) {
            gl->GenTextures(1, &r->edge_texture);
            gl->GenBuffers(1, &r->edge_buffer);
        }
        gl->BindBuffer(GL_TEXTURE_BUFFER, r->edge_buffer);
        gl->BufferData(GL_TEXTURE_BUFFER, (GLsizeiptr)triangles, edge_mask, GL_STATIC_DRAW);
        gl->BindBuffer(GL_TEXTURE_BUFFER, 0);
    }
    r->index_count = (GLsizei)index_count;
    r->vertex_count = (GLsizei)mesh->vertex_count;
    GLenum err = gl->GetError();
    if (err == GL_OUT_OF_MEMORY)
        s = geo_fail(GEO_ERR_OUT_OF_MEMORY, "renderer: out of GPU memory for %llu triangles",
                     (unsigned long long)triangles);
    else if (err != GL_NO_ERROR)
        s = geo_fail(GEO_ERR_UNSUPPORTED, "renderer: GL error 0x%04x while uploading the mesh", err);
done:
    free(tri);
    free(edge_mask);
    free(order);
    free(normals);
    return s;
}

/* ---- camera ------------------------------------------------------------- */

static const char *const view_names[GEO_VIEW_COUNT] = {"iso", "front", "back", "left", "right", "top", "bottom"};

const char *geo_render_view_name(geo_render_view view)
{
    return (unsigned)view < GEO_VIEW_COUNT ? view_names[view] : "?";
}

geo_status geo_render_view_from_name(const char *name, geo_render_view *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(view_names, GEO_VIEW_COUNT, "view", name, &value);
    if (!s)
        *out = (geo_render_view)value;
    return s;
}

static const char *const debug_names[GEO_RENDER_DEBUG_COUNT] = {"shaded", "base",     "normals",
                                                                   "roughness", "metallic", "uv"};

const char *geo_render_debug_name(geo_render_debug view)
{
    return geo_enum_name(debug_names, GEO_RENDER_DEBUG_COUNT, (int)view);
}

geo_status geo_render_debug_from_name(const char *name, geo_render_debug *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(debug_names, GEO_RENDER_DEBUG_COUNT, "debug view", name, &value);
    if (!s)
        *out = (geo_render_debug)value;
    return s;
}

static const char *const shading_names[] = {[GEO_SHADING_SMOOTH] = "smooth", [GEO_SHADING_FLAT] = "flat"};

const char *geo_render_shading_name(geo_render_shading shading)
{
    return geo_enum_name(shading_names, GEO_COUNT_OF(shading_names), (int)shading);
}

geo_status geo_render_shading_from_name(const char *name, geo_render_shading *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(shading_names, GEO_COUNT_OF(shading_names), "shading", name, &value);
    if (!s)
        *out = (geo_render_shading)value;
    return s;
}

geo_render_options geo_render_options_default(void)
{
    geo_render_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* Eye direction (from the target) and up vector of each standard view. */
static void standard_view(geo_render_view view, geo_vec3 *dir, geo_vec3 *up)
{
    *up = geo_v3(0, 1, 0);
    switch (view) {
    case GEO_VIEW_FRONT: *dir = geo_v3(0, 0, 1); break;
    case GEO_VIEW_BACK: *dir = geo_v3(0, 0, -1); break;
    case GEO_VIEW_LEFT: *dir = geo_v3(-1, 0, 0); break;
    case GEO_VIEW_RIGHT: *dir = geo_v3(1, 0, 0); break;
    case GEO_VIEW_TOP: *dir = geo_v3(0, 1, 0); *up = geo_v3(0, 0, -1); break;
    case GEO_VIEW_BOTTOM: *dir = geo_v3(0, -1, 0); *up = geo_v3(0, 0, 1); break;
    case GEO_VIEW_ISO:
    default: *dir = geo_v3_normalize(geo_v3(1, 1, 1)); break;
    }
}

/* gluLookAt: rows of the rotation are the camera's right, up and back axes (§6.6). */
static geo_mat4 look_at(geo_vec3 eye, geo_vec3 target, geo_vec3 up)
{
    geo_vec3 f = geo_v3_normalize(geo_v3_sub(target, eye));
    geo_vec3 s = geo_v3_cross(f, up);
    if (geo_v3_length(s) < 1e-6f) /* up parallel to the view direction: pick any perpendicular */
        s = geo_v3_cross(f, fabsf(f.x) < 0.9f ? geo_v3(1, 0, 0) : geo_v3(0, 1, 0));
    s = geo_v3_normalize(s);
    geo_vec3 u = geo_v3_cross(s, f);
    geo_mat4 m = geo_m4_identity();
    m.m[0] = s.x; m.m[4] = s.y; m.m[8] = s.z;
    m.m[1] = u.x; m.m[5] = u.y; m.m[9] = u.z;
    m.m[2] = -f.x; m.m[6] = -f.y; m.m[10] = -f.z;
    m.m[12] = -geo_v3_dot(s, eye);
    m.m[13] = -geo_v3_dot(u, eye);
    m.m[14] = geo_v3_dot(f, eye);
    return m;
}

static geo_mat4 perspective(float fovy, float aspect, float near, float far)
{
    float f = 1.0f / tanf(0.5f * fovy);
    geo_mat4 m;
    memset(&m, 0, sizeof m);
    m.m[0] = f / aspect;
    m.m[5] = f;
    m.m[10] = (far + near) / (near - far);
    m.m[11] = -1.0f;
    m.m[14] = 2.0f * far * near / (near - far);
    return m;
}

/* ---- grid and axes ------------------------------------------------------- */

/* A round grid spacing: 1, 2 or 5 times a power of ten, at least `x`. */
static float nice_step(float x)
{
    float p = powf(10.0f, floorf(log10f(x)));
    if (x <= p)
        return p;
    if (x <= 2.0f * p)
        return 2.0f * p;
    if (x <= 5.0f * p)
        return 5.0f * p;
    return 10.0f * p;
}

typedef struct grid_layout {
    float step, half, cx, cz, y;
    int lines; /* per direction */
} grid_layout;

/* About twelve cells across a square of twice the bounding sphere's
 * diameter, aligned to multiples of the step in world coordinates so the
 * lines mark round values. */
static grid_layout layout_grid(const geo_renderer *r)
{
    grid_layout g;
    g.step = nice_step(4.0f * r->radius / 12.0f);
    int cells = (int)ceilf(2.0f * r->radius / g.step);
    if (cells < 1)
        cells = 1;
    g.half = (float)cells * g.step;
    g.lines = 2 * cells + 1;
    g.cx = roundf(r->center[0] / g.step) * g.step;
    g.cz = roundf(r->center[2] / g.step) * g.step;
    g.y = r->box_min[1];
    return g;
}

/* Distance from the bounding sphere's centre to the grid's farthest corner. */
static float grid_reach(const geo_renderer *r)
{
    grid_layout g = layout_grid(r);
    float dx = fabsf(g.cx - r->center[0]) + g.half, dz = fabsf(g.cz - r->center[2]) + g.half;
    float dy = r->center[1] - g.y;
    float d = geo_v3_length(geo_v3(dx, dy, dz));
    return d > r->radius ? d : r->radius;
}

static geo_status build_line_program(geo_renderer *r)
{
    const geo_gl *gl = r->gl;
    GLuint vs, fs;
    geo_status s = compile(gl, GL_VERTEX_SHADER, "", line_vertex_source, &vs);
    if (s)
        return s;
    if ((s = compile(gl, GL_FRAGMENT_SHADER, "", line_fragment_source, &fs))) {
        gl->DeleteShader(vs);
        return s;
    }
    GLuint id = gl->CreateProgram();
    gl->AttachShader(id, vs);
    gl->AttachShader(id, fs);
    gl->BindAttribLocation(id, ATTR_POSITION, "a_position");
    gl->BindAttribLocation(id, ATTR_COLOR, "a_color");
    gl->BindFragDataLocation(id, 0, "frag_color");
    gl->LinkProgram(id);
    gl->DeleteShader(vs);
    gl->DeleteShader(fs);
    GLint ok = 0;
    gl->GetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        gl->DeleteProgram(id);
        return geo_fail(GEO_ERR_UNSUPPORTED, "renderer: line program link failed");
    }
    r->line_program = id;
    r->line_mvp = gl->GetUniformLocation(id, "u_mvp");
    gl->GenVertexArrays(1, &r->line_vao);
    gl->GenBuffers(1, &r->line_buffer);
    gl->BindVertexArray(r->line_vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->line_buffer);
    gl->VertexAttribPointer(ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), NULL);
    gl->EnableVertexAttribArray(ATTR_POSITION);
    gl->VertexAttribPointer(ATTR_COLOR, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), (const void *)(3 * sizeof(float)));
    gl->EnableVertexAttribArray(ATTR_COLOR);
    gl->BindVertexArray(0);
    return GEO_OK;
}

static float *put_vertex(float *v, float x, float y, float z, const float rgb[3], float alpha)
{
    v[0] = x, v[1] = y, v[2] = z, v[3] = rgb[0], v[4] = rgb[1], v[5] = rgb[2], v[6] = alpha;
    return v + 7;
}

static void draw_lines(geo_renderer *r, const float *vertices, GLsizei count, const geo_mat4 *mvp)
{
    const geo_gl *gl = r->gl;
    gl->UseProgram(r->line_program);
    gl->UniformMatrix4fv(r->line_mvp, 1, GL_FALSE, mvp->m);
    gl->BindVertexArray(r->line_vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->line_buffer);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)count * 7 * (GLsizeiptr)sizeof(float), vertices, GL_STREAM_DRAW);
    gl->DrawArrays(GL_LINES, 0, count);
    gl->BindVertexArray(0);
}

/* Each grid line runs in two halves from transparent at the rim to its
 * full strength at the middle, and lines further out are fainter, so the
 * grid has no hard border. The lines through the world axes are tinted
 * (X red, Z blue) when they fall inside it. */
static geo_status draw_grid(geo_renderer *r, const geo_render_options *o, const geo_mat4 *view_projection)
{
    grid_layout g = layout_grid(r);
    size_t count = (size_t)g.lines * 2 * 4;
    float *v = malloc(count * 7 * sizeof *v);
    if (!v)
        return geo_fail_oom();
    float bg[3] = {0.32f, 0.34f, 0.38f};
    if (o->has_background)
        memcpy(bg, o->background, sizeof bg);
    float luminance = 0.3f * bg[0] + 0.59f * bg[1] + 0.11f * bg[2];
    const float plain[3] = {luminance > 0.5f ? 0.15f : 0.85f, luminance > 0.5f ? 0.15f : 0.85f,
                            luminance > 0.5f ? 0.17f : 0.87f};
    const float x_axis[3] = {0.85f, 0.25f, 0.25f}, z_axis[3] = {0.3f, 0.45f, 0.95f};
    float *w = v;
    for (int i = 0; i < g.lines; i++) {
        float offset = (float)(i - g.lines / 2) * g.step;
        float alpha = 0.55f * (1.0f - 0.8f * fabsf(offset) / g.half);
        float x = g.cx + offset, z = g.cz + offset;
        /* a line of constant x runs along z: it is the Z axis where x = 0 */
        const float *cz = fabsf(x) < 1e-3f * g.step ? z_axis : plain;
        const float *cx = fabsf(z) < 1e-3f * g.step ? x_axis : plain;
        w = put_vertex(w, x, g.y, g.cz - g.half, cz, 0.0f);
        w = put_vertex(w, x, g.y, g.cz, cz, alpha);
        w = put_vertex(w, x, g.y, g.cz, cz, alpha);
        w = put_vertex(w, x, g.y, g.cz + g.half, cz, 0.0f);
        w = put_vertex(w, g.cx - g.half, g.y, z, cx, 0.0f);
        w = put_vertex(w, g.cx, g.y, z, cx, alpha);
        w = put_vertex(w, g.cx, g.y, z, cx, alpha);
        w = put_vertex(w, g.cx + g.half, g.y, z, cx, 0.0f);
    }
    const geo_gl *gl = r->gl;
    gl->Enable(GL_BLEND);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl->DepthMask(GL_FALSE);
    draw_lines(r, v, (GLsizei)count, view_projection);
    gl->DepthMask(GL_TRUE);
    gl->Disable(GL_BLEND);
    free(v);
    return GEO_OK;
}

/* The world axes as seen by the camera, in a square in the lower-left
 * corner: the view's rotation only, orthographic, over everything. */
static void draw_axes(geo_renderer *r, const geo_mat4 *view, uint32_t width, uint32_t height, unsigned scale)
{
    const geo_gl *gl = r->gl;
    uint32_t side = (width < height ? width : height) / 5;
    if (side < 24)
        side = width < height ? width : height;
    side *= scale;
    geo_mat4 m = *view;
    m.m[12] = m.m[13] = m.m[14] = 0.0f;
    const float shrink = 1.0f / 1.25f;
    for (int c = 0; c < 3; c++) {
        m.m[4 * c + 0] *= shrink;
        m.m[4 * c + 1] *= shrink;
        m.m[4 * c + 2] *= -shrink; /* eye space looks down -z; clip space depth grows away */
    }
    const float red[3] = {0.95f, 0.25f, 0.2f}, green[3] = {0.3f, 0.85f, 0.3f}, blue[3] = {0.3f, 0.5f, 1.0f};
    float v[6 * 7], *w = v;
    w = put_vertex(w, 0, 0, 0, red, 1.0f);
    w = put_vertex(w, 1, 0, 0, red, 1.0f);
    w = put_vertex(w, 0, 0, 0, green, 1.0f);
    w = put_vertex(w, 0, 1, 0, green, 1.0f);
    w = put_vertex(w, 0, 0, 0, blue, 1.0f);
    put_vertex(w, 0, 0, 1, blue, 1.0f);
    gl->Disable(GL_DEPTH_TEST);
    gl->Viewport(0, 0, (GLsizei)side, (GLsizei)side);
    draw_lines(r, v, 6, &m);
    gl->Viewport(0, 0, (GLsizei)(width * scale), (GLsizei)(height * scale));
    gl->Enable(GL_DEPTH_TEST);
}

typedef struct camera {
    geo_mat4 model, view, projection;
    geo_vec3 up;
} camera;

static void make_camera(const geo_renderer *r, const geo_render_options *o, uint32_t width, uint32_t height,
                        camera *cam)
{
    const float pi = 3.14159265358979f;
    float fov = (o->fov_degrees > 0.0f && o->fov_degrees < 179.0f ? o->fov_degrees : 35.0f) * pi / 180.0f;
    float aspect = (float)width / (float)(height ? height : 1);
    geo_vec3 center = geo_v3_load(r->center), eye, target, up;
    if (o->use_camera) {
        eye = geo_v3_load(o->eye);
        target = geo_v3_load(o->target);
        up = geo_v3_load(o->up);
    } else {
        geo_vec3 dir;
        standard_view(o->view, &dir, &up);
        /* Distance at which the bounding sphere fits the narrower field of view. */
        float half = 0.5f * fov;
        if (aspect < 1.0f)
            half = atanf(tanf(half) * aspect);
        float dist = r->radius / sinf(half) * 1.02f;
        target = center;
        eye = geo_v3_add(center, geo_v3_scale(dir, dist));
    }
    float dist = geo_v3_length(geo_v3_sub(center, eye));
    /* The depth range holds the bounding sphere, and the grid when it is drawn. */
    float reach = o->grid ? grid_reach(r) : r->radius;
    float near = dist - 1.05f * reach, far = dist + 1.05f * reach;
    if (near < 1e-3f * r->radius)
        near = 1e-3f * r->radius;
    if (far <= near)
        far = near * 2.0f;
    cam->view = look_at(eye, target, up);
    cam->projection = perspective(fov, aspect, near, far);
    cam->up = geo_v3_normalize(up);
    cam->model = geo_m4_identity();
    if (o->spin_degrees != 0.0f) {
        geo_mat4 to = geo_m4_translate(-center.x, -center.y, -center.z);
        geo_mat4 rot = geo_m4_rotate(o->spin_degrees * pi / 180.0f, cam->up.x, cam->up.y, cam->up.z);
        geo_mat4 back = geo_m4_translate(center.x, center.y, center.z);
        cam->model = geo_m4_mul(back, geo_m4_mul(rot, to));
    }
}

void geo_renderer_camera(const geo_renderer *r, const geo_render_options *o, uint32_t width, uint32_t height,
                         float view[16], float projection[16])
{
    camera cam;
    make_camera(r, o, width, height, &cam);
    geo_mat4 mv = geo_m4_mul(cam.view, cam.model);
    memcpy(view, mv.m, sizeof mv.m);
    memcpy(projection, cam.projection.m, sizeof cam.projection.m);
}

/* Inverse transpose of the upper 3x3 of a column-major 4x4: the cofactor
 * matrix divided by the determinant (§7.11). */
static void normal_matrix(const geo_mat4 *a, float out[9])
{
    const float *m = a->m;
#define M(r, c) m[(c) * 4 + (r)]
    float cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = M(r1, c1) * M(r2, c2) - M(r1, c2) * M(r2, c1);
        }
    float det = M(0, 0) * cof[0][0] + M(0, 1) * cof[0][1] + M(0, 2) * cof[0][2];
#undef M
    float inv = det != 0.0f ? 1.0f / det : 1.0f;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            out[c * 3 + r] = cof[r][c] * inv;
}

/* What every program variant of one draw is given. */
typedef struct draw_state {
    const geo_mat4 *mv, *projection;
    const float *nm;
    float view_to_world[9]; /* eye to world rotation, for the sky's directions */
    uint32_t width, height;
    const geo_render_options *o;
} draw_state;

/* Builds the variant on first use, binds it and sets the draw's camera,
 * lighting and wireframe uniforms, and the vertex arrays it reads. */
static geo_status use_program(geo_renderer *r, unsigned variant, const draw_state *st, program **out)
{
    const geo_gl *gl = r->gl;
    const geo_render_options *o = st->o;
    program *p = &r->programs[variant];
    if (!p->id) {
        geo_status s = build_program(gl, variant, p);
        if (s)
            return s;
    }
    gl->UseProgram(p->id);
    gl->UniformMatrix4fv(p->model_view, 1, GL_FALSE, st->mv->m);
    gl->UniformMatrix4fv(p->projection, 1, GL_FALSE, st->projection->m);
    gl->UniformMatrix3fv(p->normal_matrix, 1, GL_FALSE, st->nm);
    gl->Uniform2f(p->viewport, (float)st->width, (float)st->height);
    if (variant & PROGRAM_WIREFRAME) {
        gl->Uniform1i(p->use_edge_mask, r->has_edge_mask);
        if (r->has_edge_mask) {
            gl->ActiveTexture(GL_TEXTURE0);
            gl->BindTexture(GL_TEXTURE_BUFFER, r->edge_texture);
            gl->TexBuffer(GL_TEXTURE_BUFFER, GL_R8UI, r->edge_buffer);
            gl->Uniform1i(p->edge_mask, 0);
        }
    }
    gl->Uniform1i(p->flat, o->shading == GEO_SHADING_FLAT);
    gl->Uniform1i(p->checker, o->uv_checker);
    /* A UV map spreading [0,1] over the model changes UV by about 1/radius
     * per unit length (about 0.35 on a UV sphere); above 1.5 / radius is a seam. */
    gl->Uniform1f(p->seam_stretch, 1.5f / r->radius);
    /* A key light above-left of the viewer, fixed in eye space. */
    const float light[3] = {-0.35f, 0.55f, 0.75f};
    const float ambient[3] = {0.18f, 0.18f, 0.2f}, diffuse[3] = {0.8f, 0.8f, 0.78f};
    const float specular[3] = {0.25f, 0.25f, 0.25f}, wire[3] = {0.05f, 0.05f, 0.08f};
    gl->Uniform3fv(p->light, 1, light);
    gl->Uniform3fv(p->ambient, 1, ambient);
    gl->Uniform3fv(p->diffuse, 1, diffuse);
    gl->Uniform3fv(p->specular, 1, specular);
    gl->Uniform1f(p->shininess, 48.0f);
    gl->Uniform3fv(p->wire_color, 1, wire);
    /* Arrays the variant does not read are switched off so they are not fetched. */
    if (variant & (PROGRAM_UV | PROGRAM_TEXTURE | PROGRAM_MAPS | PROGRAM_NORMAL_MAP))
        gl->EnableVertexAttribArray(ATTR_UV);
    else
        gl->DisableVertexAttribArray(ATTR_UV);
    if (variant & PROGRAM_COLOR)
        gl->EnableVertexAttribArray(ATTR_COLOR);
    else
        gl->DisableVertexAttribArray(ATTR_COLOR);
    *out = p;
    return GEO_OK;
}

/* Large meshes go in batches with a flush after each: a software
 * rasteriser such as llvmpipe bins a whole batch before rasterising it,
 * and a million tiny triangles binned at once take a hundred megabytes
 * of fresh memory (and its page faults) that a batch of this size
 * recycles. Measured on llvmpipe with 1.2 M triangles: 30% less CPU. The
 * image does not change: the triangles are drawn in the same order. */
static void draw_range_batches(geo_renderer *r, const program *p, unsigned variant, GLsizei first_index,
                               GLsizei count)
{
    const geo_gl *gl = r->gl;
    for (GLsizei first = first_index; first < first_index + count; first += 3 * DRAW_BATCH_TRIANGLES) {
        GLsizei n = first_index + count - first;
        if (n > 3 * DRAW_BATCH_TRIANGLES)
            n = 3 * DRAW_BATCH_TRIANGLES;
        if (variant & PROGRAM_WIREFRAME)
            gl->Uniform1i(p->primitive_base, first / 3); /* gl_PrimitiveIDIn restarts with every draw call */
        gl->DrawElements(GL_TRIANGLES, n, GL_UNSIGNED_INT, (const void *)((size_t)first * sizeof(uint32_t)));
        if (r->index_count > 3 * DRAW_BATCH_TRIANGLES)
            gl->Flush();
    }
}

/* ---- the built-in sky (§10.6, §10.10) ------------------------------------ */

/* Linear radiance of the procedural sky in world direction d (y up): a
 * blue zenith over a bright horizon, a darker warm ground, and a soft sun. */
static void sky_radiance(const double d[3], double out[3])
{
    static const double zenith[3] = {0.32, 0.5, 0.95}, horizon[3] = {1.05, 1.02, 0.98};
    static const double ground_near[3] = {0.45, 0.4, 0.36}, ground_far[3] = {0.18, 0.16, 0.14};
    static const double sun[3] = {-0.42, 0.78, 0.46};
    double y = d[1];
    for (int k = 0; k < 3; k++) {
        if (y >= 0.0) {
            double t = sqrt(y);
            out[k] = horizon[k] + (zenith[k] - horizon[k]) * t;
        } else {
            double t = sqrt(-y > 1.0 ? 1.0 : -y);
            out[k] = ground_near[k] + (ground_far[k] - ground_near[k]) * t;
        }
    }
    double sl = sqrt(sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2]);
    double c = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl;
    if (c > 0.0) {
        double g = 8.0 * pow(c, 96.0);
        out[0] += g, out[1] += 0.95 * g, out[2] += 0.85 * g;
    }
}

/* The direction of equirectangular texel (x, y) of a w x h map, matching the
 * shader's lookup: u = atan2(z, x) / 2pi + 1/2, v = acos(y) / pi. */
static void texel_direction(double x, double y, int w, int h, double d[3], double *solid_angle)
{
    const double pi = 3.14159265358979323846;
    double phi = ((x + 0.5) / w - 0.5) * 2.0 * pi, theta = (y + 0.5) / h * pi;
    d[0] = sin(theta) * cos(phi);
    d[1] = cos(theta);
    d[2] = sin(theta) * sin(phi);
    if (solid_angle)
        *solid_angle = (2.0 * pi / w) * (pi / h) * sin(theta);
}

/* Irradiance as 9 spherical-harmonic terms with the cosine lobe and 1/pi
 * folded in (Ramamoorthi and Hanrahan 2001), and SKY_LEVELS specular maps:
 * level l is the sky convolved with a Phong lobe of the exponent that
 * matches GGX at roughness l / (SKY_LEVELS - 1) (2 / alpha^2 - 2, alpha =
 * roughness^2), level 0 the sky itself. About 4 M lobe evaluations, once. */
static geo_status build_sky(geo_renderer *r)
{
    enum { SW = 64, SH = 32 };
    double (*src)[4] = malloc(sizeof(double[4]) * SW * SH); /* radiance rgb, solid angle */
    double (*dir)[3] = malloc(sizeof(double[3]) * SW * SH);
    float *levels = malloc(sizeof(float) * 3 * SKY_W * SKY_H * SKY_LEVELS);
    if (!src || !dir || !levels) {
        free(src);
        free(dir);
        free(levels);
        return geo_fail_oom();
    }
    const double pi = 3.14159265358979323846;
    double sh[9][3];
    memset(sh, 0, sizeof sh);
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++) {
            int i = y * SW + x;
            texel_direction(x, y, SW, SH, dir[i], &src[i][3]);
            sky_radiance(dir[i], src[i]);
            const double *d = dir[i];
            const double basis[9] = {0.282095,
                                     0.488603 * d[1],
                                     0.488603 * d[2],
                                     0.488603 * d[0],
                                     1.092548 * d[0] * d[1],
                                     1.092548 * d[1] * d[2],
                                     0.315392 * (3.0 * d[2] * d[2] - 1.0),
                                     1.092548 * d[0] * d[2],
                                     0.546274 * (d[0] * d[0] - d[1] * d[1])};
            for (int b = 0; b < 9; b++)
                for (int k = 0; k < 3; k++)
                    sh[b][k] += src[i][k] * basis[b] * src[i][3];
        }
    /* The shader's polynomial terms: A_l / pi times the basis constant. */
    const double lobe[9] = {1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25};
    const double constant[9] = {0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548, 0.315392, 1.092548, 0.546274};
    for (int b = 0; b < 9; b++)
        for (int k = 0; k < 3; k++)
            r->sky_sh[3 * b + k] = (float)(sh[b][k] * lobe[b] * constant[b]);
    for (int l = 0; l < SKY_LEVELS; l++) {
        double rough = (double)l / (SKY_LEVELS - 1), alpha = rough * rough;
        double n = l == 0 ? 0.0 : 2.0 / (alpha * alpha) - 2.0;
        if (l > 0 && n < 1.0)
            n = 1.0;
        for (int y = 0; y < SKY_H; y++)
            for (int x = 0; x < SKY_W; x++) {
                double d[3], sum[3] = {0, 0, 0}, weight = 0.0;
                texel_direction(x, y, SKY_W, SKY_H, d, NULL);
                if (l == 0) {
                    sky_radiance(d, sum);
                    weight = 1.0;
                } else {
                    for (int i = 0; i < SW * SH; i++) {
                        double c = d[0] * dir[i][0] + d[1] * dir[i][1] + d[2] * dir[i][2];
                        if (c <= 0.0)
                            continue;
                        double w = pow(c, n) * src[i][3];
                        weight += w;
                        for (int k = 0; k < 3; k++)
                            sum[k] += w * src[i][k];
                    }
                }
                float *o = levels + 3 * ((size_t)(l * SKY_H + y) * SKY_W + x);
                for (int k = 0; k < 3; k++)
                    o[k] = (float)(weight > 0.0 ? sum[k] / weight : 0.0);
            }
    }
    (void)pi;
    const geo_gl *gl = r->gl;
    gl->GenTextures(1, &r->sky_texture);
    gl->ActiveTexture(GL_TEXTURE5);
    gl->BindTexture(GL_TEXTURE_2D, r->sky_texture);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGB16F, SKY_W, SKY_H * SKY_LEVELS, 0, GL_RGB, GL_FLOAT, levels);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    gl->BindTexture(GL_TEXTURE_2D, 0);
    gl->ActiveTexture(GL_TEXTURE0);
    free(src);
    free(dir);
    free(levels);
    return GEO_OK;
}

static const gpu_material *range_material(const geo_renderer *r, uint32_t material)
{
    return material < r->material_count ? &r->materials[material] : NULL;
}

static bool is_blend(const gpu_material *m) { return m && m->alpha_mode == GEO_RENDER_ALPHA_BLEND; }

/* What a draw of one material shares: the variant, its uniforms and culling. */
typedef struct material_pass {
    const draw_state *st;
    unsigned common;
    bool textures, use_color;
    program *p;
    unsigned bound;
} material_pass;

static geo_status bind_material(geo_renderer *r, material_pass *mp, uint32_t material, bool own_edges)
{
    const geo_gl *gl = r->gl;
    const gpu_material *m = range_material(r, material);
    const geo_render_options *o = mp->st->o;
    bool pbr = m && m->pbr && !o->uv_checker;
    bool maps = (pbr && mp->textures && (m->maps[0] || m->maps[1] || m->maps[2])) ||
                (o->debug_view == GEO_RENDER_DEBUG_UV && r->has_uv);
    bool normal_map = m && m->normal_texture && r->has_uv && mp->textures;
    unsigned variant = mp->common | (mp->textures && m && m->texture ? PROGRAM_TEXTURE : 0u) |
                       (pbr ? PROGRAM_PBR : 0u) | (maps ? PROGRAM_MAPS : 0u) |
                       (normal_map ? PROGRAM_NORMAL_MAP : 0u);
    if (pbr && !r->sky_texture) {
        geo_status s = build_sky(r);
        if (s)
            return s;
    }
    if (variant != mp->bound) {
        geo_status s = use_program(r, variant, mp->st, &mp->p);
        if (s)
            return s;
        mp->bound = variant;
    }
    program *p = mp->p;
    if (variant & PROGRAM_WIREFRAME)
        gl->Uniform1i(p->use_edge_mask, own_edges && r->has_edge_mask);
    /* The default material is the neutral grey, or white under vertex colours. */
    static const float grey[3] = {0.78f, 0.8f, 0.84f}, white[3] = {1.0f, 1.0f, 1.0f};
    gl->Uniform3fv(p->base_color, 1, m ? m->color : mp->use_color ? white : grey);
    gl->Uniform1f(p->alpha, m ? m->alpha : 1.0f);
    gl->Uniform1i(p->alpha_mode, m ? (int)m->alpha_mode : 0);
    gl->Uniform1f(p->alpha_cutoff, m ? m->alpha_cutoff : 0.5f);
    gl->Uniform1i(p->unlit, m && m->unlit);
    /* The book's Blinn-Phong highlight (§7): the material's Ks and Ns under
     * the key light, or the neutral one; the UV checker keeps the neutral. */
    static const float neutral[3] = {0.25f, 0.25f, 0.25f};
    float ks[3];
    bool own = m && m->has_specular && !o->uv_checker;
    for (int k = 0; k < 3; k++)
        ks[k] = own ? 0.8f * m->specular[k] : neutral[k];
    gl->Uniform3fv(p->specular, 1, ks);
    gl->Uniform1f(p->shininess, own ? m->shininess : 48.0f);
    if (normal_map) {
        gl->ActiveTexture(GL_TEXTURE6);
        gl->BindTexture(GL_TEXTURE_2D, m->normal_texture);
        gl->ActiveTexture(GL_TEXTURE0);
        gl->Uniform1i(p->normal_texture, 6);
        gl->Uniform1f(p->normal_scale, m->normal_scale);
        gl->Uniform1i(p->height_map, m->height_map);
    }
    if (variant & (PROGRAM_TEXTURE | PROGRAM_MAPS | PROGRAM_NORMAL_MAP)) {
        static const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        gl->Uniform1i(p->uv_flip, m && !m->uv_origin_top);
        gl->UniformMatrix3fv(p->uv_transform, 1, GL_FALSE, m ? m->uv_transform : identity);
    }
    if (variant & PROGRAM_TEXTURE) {
        gl->ActiveTexture(GL_TEXTURE1);
        gl->BindTexture(GL_TEXTURE_2D, m->texture);
        gl->ActiveTexture(GL_TEXTURE0);
        gl->Uniform1i(p->texture, 1);
    }
    if (pbr) {
        gl->Uniform1f(p->metallic, m->metallic);
        gl->Uniform1f(p->roughness, m->roughness);
        gl->Uniform3fv(p->emissive, 1, m->emissive);
        gl->Uniform1f(p->occlusion_strength, m->occlusion_strength);
        int used = 0;
        for (int k = 0; k < 3; k++) {
            if (!maps || !m->maps[k])
                continue;
            used |= 1 << k;
            gl->ActiveTexture((GLenum)(GL_TEXTURE2 + k));
            gl->BindTexture(GL_TEXTURE_2D, m->maps[k]);
        }
        gl->ActiveTexture(GL_TEXTURE5);
        gl->BindTexture(GL_TEXTURE_2D, r->sky_texture);
        gl->ActiveTexture(GL_TEXTURE0);
        gl->Uniform1i(p->pbr_maps, used);
        gl->Uniform1i(p->mr_texture, 2);
        gl->Uniform1i(p->occlusion_texture, 3);
        gl->Uniform1i(p->emissive_texture, 4);
        gl->Uniform1i(p->sky, 5);
        gl->Uniform3fv(p->sh, 9, r->sky_sh);
    }
    gl->UniformMatrix3fv(p->view_to_world, 1, GL_FALSE, mp->st->view_to_world);
    gl->Uniform1i(p->debug, (int)o->debug_view);
    /* Ns as the roughness of the GGX lobe as wide (Ns = 2 / alpha^2 - 2, alpha = roughness^2). */
    float ns = own ? m->shininess : 48.0f;
    gl->Uniform1f(p->phong_roughness, sqrtf(sqrtf(2.0f / (ns + 2.0f))));
    /* Back faces are culled (§12.1) unless the material is double-sided. */
    if (mp->st->o->no_cull || (m && m->double_sided))
        gl->Disable(GL_CULL_FACE);
    else
        gl->Enable(GL_CULL_FACE);
    return GEO_OK;
}

/* A read-only view of a vertex buffer (NULL when it cannot be mapped). */
static const void *map_read(const geo_gl *gl, GLenum target, GLuint buffer, size_t bytes)
{
    gl->BindBuffer(target, buffer);
    return bytes ? gl->MapBufferRange(target, 0, (GLsizeiptr)bytes, GL_MAP_READ_BIT) : NULL;
}

/* The BLEND triangles read back from the uploaded buffers as a mesh (one
 * face per triangle, unshared corners), with each face's material. */
static geo_status transparent_mesh(geo_renderer *r, size_t triangles, geo_mesh **out, uint32_t **face_material)
{
    const geo_gl *gl = r->gl;
    transparent_set *t = &r->transparent;
    *out = NULL;
    *face_material = NULL;
    const size_t nv = (size_t)r->vertex_count;
    gl->BindVertexArray(r->vao);
    const uint32_t *idx = map_read(gl, GL_ELEMENT_ARRAY_BUFFER, r->buffers[4], (size_t)r->index_count * 4);
    const float *pos = map_read(gl, GL_ARRAY_BUFFER, r->buffers[0], nv * 12);
    const float *nor = map_read(gl, GL_ARRAY_BUFFER, r->buffers[1], nv * 12);
    const float *uv = r->has_uv ? map_read(gl, GL_ARRAY_BUFFER, r->buffers[2], nv * 8) : NULL;
    const float *col = r->has_color ? map_read(gl, GL_ARRAY_BUFFER, r->buffers[3], nv * 16) : NULL;
    geo_status s = GEO_OK;
    geo_mesh *mesh = NULL;
    uint32_t *fm = NULL;
    if (!idx || !pos || !nor || (r->has_uv && !uv) || (r->has_color && !col)) {
        s = geo_fail(GEO_ERR_UNSUPPORTED, "renderer: the mesh's buffers cannot be read back");
        goto done;
    }
    if ((s = geo_mesh_create(NULL, &mesh)))
        goto done;
    unsigned attributes = GEO_ATTR_NORMAL | (uv ? GEO_ATTR_UV : 0u) | (col ? GEO_ATTR_COLOR : 0u);
    uint32_t first = 0;
    if ((s = geo_mesh_reserve(mesh, (uint32_t)(3 * triangles), (uint32_t)triangles, (uint32_t)(3 * triangles))) ||
        (s = geo_mesh_add_vertices(mesh, (uint32_t)(3 * triangles), &first)) ||
        (s = geo_mesh_enable_attributes(mesh, attributes)))
        goto done;
    fm = malloc(triangles * sizeof *fm + 4);
    if (!fm) {
        s = geo_fail_oom();
        goto done;
    }
    uint32_t v = 0, f = 0;
    for (uint32_t g = 0; g < r->range_count && !s; g++) {
        const draw_range *range = &r->ranges[g];
        if (!is_blend(range_material(r, range->material)))
            continue;
        for (GLsizei i = 0; i < range->count && !s; i += 3) {
            uint32_t corners[3];
            for (int k = 0; k < 3; k++, v++) {
                uint32_t src = idx[range->first + i + k];
                corners[k] = v;
                memcpy(mesh->positions + 3 * (size_t)v, pos + 3 * (size_t)src, 12);
                memcpy(mesh->normals + 3 * (size_t)v, nor + 3 * (size_t)src, 12);
                if (uv)
                    memcpy(mesh->uvs + 2 * (size_t)v, uv + 2 * (size_t)src, 8);
                if (col)
                    memcpy(mesh->colors + 4 * (size_t)v, col + 4 * (size_t)src, 16);
                for (int c = 0; c < 3; c++)
                    t->range_center[3 * g + c] += pos[3 * (size_t)src + c] / (float)range->count;
            }
            s = geo_mesh_add_face(mesh, corners, 3);
            fm[f++] = range->material;
        }
    }
done:
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[0]);
    if (pos)
        gl->UnmapBuffer(GL_ARRAY_BUFFER);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[1]);
    if (nor)
        gl->UnmapBuffer(GL_ARRAY_BUFFER);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[2]);
    if (uv)
        gl->UnmapBuffer(GL_ARRAY_BUFFER);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->buffers[3]);
    if (col)
        gl->UnmapBuffer(GL_ARRAY_BUFFER);
    if (idx)
        gl->UnmapBuffer(GL_ELEMENT_ARRAY_BUFFER);
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    gl->BindVertexArray(0);
    if (s) {
        geo_mesh_destroy(mesh);
        free(fm);
        return s;
    }
    *out = mesh;
    *face_material = fm;
    return GEO_OK;
}

/* Builds the tree of the BLEND faces and uploads its fragments. Only
 * running out of memory fails; a tree that cannot be built (past its
 * limits) leaves the per-object sort. */
static geo_status transparent_build(geo_renderer *r)
{
    const geo_gl *gl = r->gl;
    transparent_set *t = &r->transparent;
    t->built = true;
    t->per_object = true;
    size_t triangles = 0;
    for (uint32_t g = 0; g < r->range_count; g++)
        if (is_blend(range_material(r, r->ranges[g].material)))
            triangles += (size_t)r->ranges[g].count / 3;
    if (triangles == 0)
        return GEO_OK;
    t->range_center = calloc((size_t)r->range_count * 3, sizeof *t->range_center);
    if (!t->range_center)
        return geo_fail_oom();
    geo_mesh *mesh;
    uint32_t *face_material;
    geo_status s = transparent_mesh(r, triangles, &mesh, &face_material);
    if (s)
        return s == GEO_ERR_OUT_OF_MEMORY ? s : GEO_OK;
    geo_bsp_options bo = geo_bsp_options_default();
    bo.memory_limit = (uint64_t)256 << 20;
    s = geo_bsp_build(mesh, &bo, &t->bsp, NULL);
    geo_mesh_destroy(mesh);
    if (s) {
        free(face_material);
        geo_bsp_destroy(t->bsp);
        t->bsp = NULL;
        return s == GEO_ERR_OUT_OF_MEMORY ? s : GEO_OK;
    }
    uint32_t n = geo_bsp_fragment_count(t->bsp);
    size_t corners = 0;
    for (uint32_t f = 0; f < n; f++) {
        uint32_t c, source;
        geo_bsp_fragment(t->bsp, f, &c, &source);
        corners += c;
    }
    t->first = malloc(n * sizeof *t->first + 4);
    t->corners = malloc(n * sizeof *t->corners + 4);
    t->material = malloc(n * sizeof *t->material + 4);
    t->order = malloc(n * sizeof *t->order + 4);
    float *data = malloc(corners * 12 * sizeof *data + 4);
    if (!t->first || !t->corners || !t->material || !t->order || !data) {
        free(face_material);
        free(data);
        return geo_fail_oom();
    }
    float *pos = data, *nor = data + corners * 3, *uv = data + corners * 6, *col = data + corners * 8;
    size_t v = 0, fan = 0;
    for (uint32_t f = 0; f < n; f++) {
        uint32_t c, source;
        const geo_poly_vertex *pv = geo_bsp_fragment(t->bsp, f, &c, &source);
        t->first[f] = (uint32_t)v;
        t->corners[f] = c;
        t->material[f] = face_material[source];
        fan += c >= 3 ? c - 2 : 0;
        for (uint32_t k = 0; k < c; k++, v++) {
            for (int j = 0; j < 3; j++) {
                pos[3 * v + j] = (float)pv[k].position[j];
                nor[3 * v + j] = pv[k].normal[j];
            }
            memcpy(uv + 2 * v, pv[k].uv, 8);
            memcpy(col + 4 * v, pv[k].color, 16);
        }
    }
    free(face_material);
    t->fragment_count = n;
    t->index_count = fan * 3;
    t->indices = malloc(t->index_count * sizeof *t->indices + 4);
    if (!t->indices) {
        free(data);
        return geo_fail_oom();
    }
    if (!t->vao) {
        gl->GenVertexArrays(1, &t->vao);
        gl->GenBuffers(5, t->buffers);
    }
    gl->BindVertexArray(t->vao);
    const struct { GLuint attr; int size; const float *p; } arrays[4] = {
        {ATTR_POSITION, 3, pos}, {ATTR_NORMAL, 3, nor}, {ATTR_UV, 2, uv}, {ATTR_COLOR, 4, col}};
    for (int a = 0; a < 4; a++) {
        gl->BindBuffer(GL_ARRAY_BUFFER, t->buffers[a]);
        gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(corners * (size_t)arrays[a].size * sizeof(float)), arrays[a].p,
                       GL_STATIC_DRAW);
        gl->VertexAttribPointer(arrays[a].attr, arrays[a].size, GL_FLOAT, GL_FALSE, 0, NULL);
        gl->EnableVertexAttribArray(arrays[a].attr);
    }
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, t->buffers[4]);
    gl->BindVertexArray(0);
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    free(data);
    t->per_object = false;
    return GEO_OK;
}

/* The eye in model coordinates: model-view is rigid (a look-at and a spin),
 * so its inverse takes the origin to -R^T t. */
static void model_eye(const geo_mat4 *mv, double eye[3])
{
    const float *m = mv->m;
    for (int k = 0; k < 3; k++)
        eye[k] = -((double)m[4 * k] * m[12] + (double)m[4 * k + 1] * m[13] + (double)m[4 * k + 2] * m[14]);
}

/* BLEND faces after everything else (§12.7): blended over what is drawn,
 * depth tested but not written, back to front. */
static geo_status draw_transparent(geo_renderer *r, material_pass *mp, const geo_mat4 *mv)
{
    const geo_gl *gl = r->gl;
    transparent_set *t = &r->transparent;
    if (!t->built) {
        geo_status s = transparent_build(r);
        if (s)
            return s;
    }
    if (!t->range_center)
        return GEO_OK; /* no BLEND faces */
    double eye[3];
    model_eye(mv, eye);
    gl->Enable(GL_BLEND);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl->DepthMask(GL_FALSE);
    geo_status s = GEO_OK;
    if (!t->per_object && !mp->st->o->transparency_per_object) {
        uint32_t count = 0;
        s = geo_bsp_order(t->bsp, eye, false, NULL, t->order, &count);
        size_t k = 0;
        for (uint32_t i = 0; !s && i < count; i++) {
            uint32_t f = t->order[i];
            for (uint32_t c = 1; c + 1 < t->corners[f]; c++) {
                t->indices[k++] = t->first[f];
                t->indices[k++] = t->first[f] + c;
                t->indices[k++] = t->first[f] + c + 1;
            }
        }
        gl->BindVertexArray(t->vao);
        gl->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(k * sizeof(uint32_t)), t->indices, GL_STREAM_DRAW);
        /* One draw per run of fragments that share a material, in the tree's order. */
        size_t run = 0, at = 0;
        for (uint32_t i = 0; !s && i < count; i++) {
            uint32_t f = t->order[i];
            size_t n = t->corners[f] >= 3 ? 3 * (size_t)(t->corners[f] - 2) : 0;
            bool last = i + 1 == count || t->material[t->order[i + 1]] != t->material[f];
            at += n;
            if (!last)
                continue;
            s = bind_material(r, mp, t->material[f], false);
            if (!s && at > run) {
                if (mp->bound & PROGRAM_WIREFRAME)
                    gl->Uniform1i(mp->p->primitive_base, 0);
                gl->DrawElements(GL_TRIANGLES, (GLsizei)(at - run), GL_UNSIGNED_INT,
                                 (const void *)(run * sizeof(uint32_t)));
            }
            run = at;
        }
    } else {
        /* Per object: the ranges by the distance of their centres, farthest first. */
        uint32_t order[64], n = 0;
        for (uint32_t g = 0; g < r->range_count && n < 64; g++)
            if (is_blend(range_material(r, r->ranges[g].material)))
                order[n++] = g;
        double d[64];
        for (uint32_t i = 0; i < n; i++) {
            const float *c = t->range_center + 3 * order[i];
            d[i] = (c[0] - eye[0]) * (c[0] - eye[0]) + (c[1] - eye[1]) * (c[1] - eye[1]) +
                   (c[2] - eye[2]) * (c[2] - eye[2]);
        }
        for (uint32_t i = 1; i < n; i++) /* insertion sort, stable: few ranges */
            for (uint32_t j = i; j > 0 && d[j] > d[j - 1]; j--) {
                double td = d[j];
                d[j] = d[j - 1];
                d[j - 1] = td;
                uint32_t to = order[j];
                order[j] = order[j - 1];
                order[j - 1] = to;
            }
        gl->BindVertexArray(r->vao);
        for (uint32_t i = 0; i < n && !s; i++) {
            const draw_range *range = &r->ranges[order[i]];
            s = bind_material(r, mp, range->material, true);
            if (!s)
                draw_range_batches(r, mp->p, mp->bound, range->first, range->count);
        }
    }
    gl->DepthMask(GL_TRUE);
    gl->Disable(GL_BLEND);
    gl->BindVertexArray(r->vao);
    return s;
}

geo_status geo_renderer_draw(geo_renderer *r, const geo_render_options *o, uint32_t width, uint32_t height)
{
    const geo_gl *gl = r->gl;
    geo_render_options defaults = geo_render_options_default();
    if (!o)
        o = &defaults;
    camera cam;
    make_camera(r, o, width, height, &cam);
    geo_mat4 mv = geo_m4_mul(cam.view, cam.model);
    float nm[9];
    normal_matrix(&mv, nm);

    const unsigned scale = gl->pixel_scale ? gl->pixel_scale : 1;
    gl->Viewport(0, 0, (GLsizei)(width * scale), (GLsizei)(height * scale));
    /* Lines one image pixel wide in a supersampled target. A forward-compatible
     * context (geo-view's) refuses widths above 1: its lines stay thinner. */
    if (r->line_width != (float)scale && !(scale > 1 && r->no_wide_lines)) {
        gl->GetError(); /* earlier errors are not this call's */
        gl->LineWidth((float)scale);
        if (gl->GetError() == GL_NO_ERROR)
            r->line_width = (float)scale;
        else
            r->no_wide_lines = true;
    }
    if (o->has_background)
        gl->ClearColor(o->background[0], o->background[1], o->background[2], 1.0f);
    else
        gl->ClearColor(0.32f, 0.34f, 0.38f, 1.0f);
    gl->ClearDepth(1.0);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    /* Hidden surfaces (§12.1–12.3): back faces culled as the cheap first
     * step, the z-buffer for the rest. */
    gl->Enable(GL_DEPTH_TEST);
    gl->DepthFunc(GL_LESS);
    gl->FrontFace(GL_CCW);
    if (o->no_cull) {
        gl->Disable(GL_CULL_FACE);
    } else {
        gl->Enable(GL_CULL_FACE);
        gl->CullFace(GL_BACK);
    }
    if (r->index_count == 0)
        return GEO_OK;

    bool use_color = r->has_color && !o->no_vertex_colors;
    unsigned common = (o->wireframe ? PROGRAM_WIREFRAME : 0u) | (o->uv_checker && r->has_uv ? PROGRAM_UV : 0u) |
                      (use_color ? PROGRAM_COLOR : 0u);
    bool textures = r->has_uv && !o->uv_checker && !o->no_textures;
    draw_state st = {.mv = &mv, .projection = &cam.projection, .nm = nm, .width = width, .height = height, .o = o};
    for (int row = 0; row < 3; row++)
        for (int col = 0; col < 3; col++)
            st.view_to_world[col * 3 + row] = cam.view.m[row * 4 + col];
    gl->BindVertexArray(r->vao);
    material_pass mp = {.st = &st, .common = common, .textures = textures, .use_color = use_color, .bound = ~0u};
    bool any_blend = false;
    for (uint32_t g = 0; g < r->range_count; g++) {
        const draw_range *range = &r->ranges[g];
        if (is_blend(range_material(r, range->material))) {
            any_blend = true;
            continue;
        }
        geo_status s = bind_material(r, &mp, range->material, true);
        if (s) {
            gl->BindVertexArray(0);
            return s;
        }
        draw_range_batches(r, mp.p, mp.bound, range->first, range->count);
    }
    if (any_blend) {
        geo_status s = draw_transparent(r, &mp, &mv);
        if (s) {
            gl->BindVertexArray(0);
            return s;
        }
    }
    gl->ActiveTexture(GL_TEXTURE1);
    gl->BindTexture(GL_TEXTURE_2D, 0);
    gl->ActiveTexture(GL_TEXTURE0);
    if (o->normals) {
        if (!r->normals_program) {
            geo_status s = build_normals_program(r);
            if (s) {
                gl->BindVertexArray(0);
                return s;
            }
        }
        gl->DisableVertexAttribArray(ATTR_UV);
        gl->DisableVertexAttribArray(ATTR_COLOR);
        gl->UseProgram(r->normals_program);
        gl->UniformMatrix4fv(r->normals_model_view, 1, GL_FALSE, mv.m);
        gl->UniformMatrix4fv(r->normals_projection, 1, GL_FALSE, cam.projection.m);
        gl->UniformMatrix3fv(r->normals_matrix, 1, GL_FALSE, nm);
        gl->Uniform1f(r->normals_length, 0.05f * r->radius);
        gl->DrawArrays(GL_POINTS, 0, r->vertex_count);
    }
    gl->BindVertexArray(0);
    if (o->grid || o->axes) {
        if (!r->line_program) {
            geo_status s = build_line_program(r);
            if (s)
                return s;
        }
        if (o->grid) {
            geo_mat4 vp = geo_m4_mul(cam.projection, cam.view); /* world space: the model turns, the floor does not */
            geo_status s = draw_grid(r, o, &vp);
            if (s)
                return s;
        }
        if (o->axes)
            draw_axes(r, &cam.view, width, height, scale);
    }
    gl->UseProgram(0);
    GLenum err = gl->GetError();
    if (err != GL_NO_ERROR)
        return geo_fail(GEO_ERR_UNSUPPORTED, "renderer: GL error 0x%04x while drawing", err);
    return GEO_OK;
}

void geo_renderer_bounds(const geo_renderer *r, float center[3], float *radius)
{
    memcpy(center, r->center, sizeof r->center);
    *radius = r->radius;
}

geo_status geo_gl_read_image(const geo_gl *gl, uint32_t width, uint32_t height, geo_image **out)
{
    *out = NULL;
    size_t row = (size_t)width * 4;
    unsigned char *rgba = malloc(row * height);
    if (!rgba)
        return geo_fail_oom();
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->ReadPixels(0, 0, (GLsizei)width, (GLsizei)height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    GLenum err = gl->GetError();
    if (err != GL_NO_ERROR) {
        free(rgba);
        return geo_fail(GEO_ERR_UNSUPPORTED, "GL error 0x%04x reading pixels", err);
    }
    geo_image *img;
    geo_status s = geo_image_create(NULL, width, height, 3, GEO_PIXEL_U8, 0, &img);
    if (s) {
        free(rgba);
        return s;
    }
    /* GL rows run bottom-up; images top-down. */
    for (uint32_t y = 0; y < height; y++) {
        const unsigned char *src = rgba + (size_t)(height - 1 - y) * row;
        unsigned char *dst = geo_image_row(img, y);
        for (uint32_t x = 0; x < width; x++) {
            dst[3 * x] = src[4 * x];
            dst[3 * x + 1] = src[4 * x + 1];
            dst[3 * x + 2] = src[4 * x + 2];
        }
    }
    free(rgba);
    *out = img;
    return GEO_OK;
}
