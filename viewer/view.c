/* geo-view FILE: interactive viewer (GLFW, OpenGL 3.3 core, double
 * buffered as in §14.1) on the shared renderer. Trackball (§6.10) or
 * turntable orbiting, pan, zoom, fit-to-view and standard views; picking by
 * ray casting in model coordinates (§6.9.1); a stats overlay in a built-in
 * bitmap font (§11.5); watch mode, drag-and-drop, a level-of-detail slider
 * for progressive meshes and a reduced mesh while the camera moves on large
 * ones. `--script FILE` replays commands (key and mouse events,
 * screenshots), so tests can drive it under Xvfb.
 *
 * Frames come in two qualities. While the camera moves: one sample per
 * pixel straight into the window, and a reduced mesh on large models (first
 * vertex-clustered, then simplified).
 * Once it stops: the full mesh, antialiased, into an offscreen target that
 * is then copied to the window; that image is kept, so a frame whose scene
 * has not changed (the overlay, a pick, the pointer passing over the window)
 * costs a copy instead of a redraw. */
#define _POSIX_C_SOURCE 200809L
/* Our own GL 3.3 core declarations (gl.h), not the compatibility GL/gl.h. */
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <getopt.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "geo/core.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#include "geo/scene.h"
#include "geo/vecmath.h"
#include "../cli/exit_codes.h" /* the same status-to-exit-code table as geo */
#include "cluster.h"
#include "gl.h"
#include "materials.h"
#include "overlay.h"
#include "pick.h"
#include "progressive.h"
#include "render.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo-view FILE [--size WxH] [--view V] [--watch] [--reduce-above N] [--samples N]\n"
            "                [--script FILE]\n\n"
            "FILE is a mesh (obj, off, ply, stl, ...) or a progressive mesh (.pm from\n"
            "geo simplify --progressive), whose level of detail the LOD slider chooses.\n\n"
            "Mouse: left drag rotates (virtual trackball, or turntable in orbit mode)\n"
            "       left click picks: face id, position and barycentrics (overlay + stdout)\n"
            "       right or middle drag, or shift + left drag, pans; wheel zooms\n"
            "       click or drag on the LOD slider (bottom edge) chooses the level\n"
            "       drop a file on the window to open it\n"
            "Keys:  1 front  2 back  3 left  4 right  5 top  6 bottom  0 iso  (standard views)\n"
            "       R reset view (iso)   Z fit to view (keeps the direction)\n"
            "       O trackball / turntable orbit mode   Space turntable spin on/off\n"
            "       arrows pan   + / - zoom\n"
            "       F flat/smooth shading   W wireframe   N normals   U UV checker   C culling\n"
            "       T textures on/off (materials keep their colours)\n"
            "       D debug view: shaded, base colour, normals, roughness, metallic, UVs (cycles)\n"
            "       S stats overlay (vertices, triangles, frame ms, fps)\n"
            "       [ / ] coarser / finer level of detail   Home / End coarsest / finest\n"
            "       P screenshot (geo-view-NNN.png)   Q / Esc quit\n\n"
            "Materials are drawn as geo render draws them (see geo render --help): MTL\n"
            "Blinn-Phong, glTF metallic-roughness under a built-in sky, alpha modes with\n"
            "transparent faces in BSP order, double-sided; a texture that cannot be loaded\n"
            "is a warning and a magenta checker. A mesh without normals gets them split at\n"
            "edges sharper than the crease angle.\n\n"
            "--texture FILE     a PNG or JPEG for the faces without a material (Spot)\n"
            "--crease DEG       crease angle for normals a mesh lacks (default 40; 0 smooth)\n"
            "--watch            reload FILE when it changes (the camera stays)\n"
            "--reduce-above N   above N triangles (default 300000) draw a simplified mesh\n"
            "                   (N/4 triangles, at most 250000) while the camera moves: at\n"
            "                   once a vertex-clustered one, replaced by a quadric\n"
            "                   simplification made in the background when it is ready\n"
            "                   (with --script only after the command simplified)\n"
            "--samples N        antialiasing of the still frame: 0 or 1 none; 2 or more:\n"
            "                   2x2 supersampling on a software rasteriser (as geo render),\n"
            "                   N-sample MSAA elsewhere; default 4, 0 with --script. Frames\n"
            "                   drawn while the camera moves have one sample per pixel.\n"
            "--script FILE runs one command a line, then exits (the overlay starts off):\n"
            "       view NAME | key K | drag X0 Y0 X1 Y1 | pan DX DY | zoom FACTOR |\n"
            "       press X Y [left|right|middle] | move X Y | release X Y | click X Y |\n"
            "       lod FRACTION | stats | timing | drop PATH | wait-reload SECONDS |\n"
            "       simplified (waits for the simplified moving mesh) | screenshot PATH\n"
            "       (coordinates in window pixels; # starts a comment; key takes a letter,\n"
            "       digit, [ ] + - or space, left, right, up, down, home, end). click, lod\n"
            "       and stats print one line on stdout; timing prints the median CPU ms\n"
            "       (user+sys of the process) and wall ms of the moving, still and reused\n"
            "       frames since the last timing (draw, overlay and swap) and starts anew.\n"
            "Exit codes: 0 ok, 1 bad data, 2 usage, 3 I/O, 4 no display or GL 3.3.\n");
}

/* On llvmpipe (2 cores, 800x600) a moving frame of 1.2 M triangles costs
 * about 130 CPU-ms at one sample per pixel, and 15 with the 75 000-triangle
 * simplification this threshold gives it (bench_render); below 300 000
 * triangles the full mesh stays under about 40 ms. */
enum { DEFAULT_REDUCE_ABOVE = 300000, REDUCED_TRIANGLES = 250000, DEFAULT_SAMPLES = 4 };

/* The reduced mesh is simplified on its own thread so a large file shows
 * at once instead of after seconds of edge collapses; until it is ready the
 * camera turns a vertex-clustered mesh of the same budget (cluster.h). The
 * thread owns `mesh` until it sets state to DONE; a job the viewer no
 * longer wants is ABANDONED, and whichever side comes last frees it. */
enum { JOB_RUNNING = 0, JOB_DONE = 1, JOB_ABANDONED = 2 };
typedef struct reduce_job {
    pthread_t thread;
    geo_mesh *mesh; /* a copy of the full mesh, simplified in place */
    geo_lod_options options;
    geo_lod_stats stats;
    geo_status status;
    char error[512];
    uint64_t source_triangles;
    double started;
    bool threaded; /* else it ran on the main thread */
    atomic_int state;
} reduce_job;

/* Where still frames are drawn: `fbo` at scale x the window's size with
 * `samples` (0: one), resolved into `resolve_fbo` when either is above one;
 * the resolved image is kept with the key it was drawn for. */
typedef struct scene_key {
    geo_render_options options;
    int width, height;
    uint64_t generation;
} scene_key;
typedef struct scene_target {
    GLuint fbo, color, depth, resolve_fbo, resolve_color;
    int width, height, scale, samples;
    bool failed; /* could not be made: still frames go to the window */
    bool valid;
    scene_key key;
} scene_target;

/* Per-frame times for the script's `timing` command. */
enum { FRAME_MOVING = 0, FRAME_STILL, FRAME_REUSED, FRAME_KINDS, TIMING_CAPACITY = 4096 };
typedef struct frame_times {
    double cpu_ms[FRAME_KINDS][TIMING_CAPACITY], wall_ms[FRAME_KINDS][TIMING_CAPACITY];
    unsigned count[FRAME_KINDS];
} frame_times;

typedef struct file_stamp {
    long long mtime_sec, mtime_nsec, size, inode;
    bool exists;
} file_stamp;

typedef struct viewer {
    GLFWwindow *window;
    geo_gl gl;
    geo_renderer *renderer, *reduced_renderer;
    geo_overlay *overlay;
    geo_render_options options;
    bool scripted;

    /* The model: a mesh, or a progressive mesh and its current level. */
    char *path;
    geo_mesh *mesh;               /* what is drawn and picked */
    geo_progressive_mesh *pm;     /* NULL for a plain mesh */
    uint32_t level;               /* pm: vertices of the current level */
    uint64_t reduce_above;        /* draw the reduced mesh while moving above this many triangles */
    uint64_t reduced_triangles;   /* 0: no reduced mesh */
    reduce_job *job;              /* the reduced mesh being made, or NULL */
    uint64_t simplify_target;     /* --script: the simplification `simplified` makes (0: none) */
    uint64_t generation;          /* counts the meshes shown (keys the kept still frame) */
    geo_pick *pick;               /* built on the first click after a change */

    /* Materials: a texture for faces without one, and the crease angle of
     * normals made for meshes without them. */
    const char *texture;
    float crease;
    /* The shown model's materials, kept (textures decoded) for the reduced
     * mesh's renderer, which may be made later. */
    geo_render_material_set materials;

    /* Watch mode. */
    bool watch;
    file_stamp loaded, pending;

    /* Orbit camera: orientation (columns right, up, back), distance, target. */
    geo_vec3 axis[3];
    float distance;
    geo_vec3 target;
    float center[3], radius;
    bool turntable, spinning;
    double spin_clock;

    /* Mouse state. */
    bool rotating, panning, slider_drag, pressed_left, moved;
    double press_x, press_y, last_x, last_y;
    double wheel_clock; /* last wheel event: the camera counts as moving shortly after */

    /* Overlay. */
    bool show_stats;
    double frame_ms;      /* smoothed time of the scene draw */
    double last_frame_ms; /* the last frame's */
    bool has_hit;
    geo_pick_hit hit;
    int screenshots;

    /* Still frames. */
    unsigned samples;
    bool software; /* a CPU rasteriser: antialias by supersampling */
    scene_target scene;
    int last_kind; /* FRAME_* of the last draw */
    frame_times *times; /* scripts only */
} viewer;

static geo_gl_proc glfw_proc(void *user, const char *name)
{
    (void)user;
    return (geo_gl_proc)glfwGetProcAddress(name);
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* ---- camera --------------------------------------------------------------- */

static float fit_distance(const viewer *v)
{
    int w, h;
    glfwGetFramebufferSize(v->window, &w, &h);
    /* The same framing as geo render: the bounding sphere in the narrower field of view. */
    float half = 0.5f * 35.0f * 3.14159265f / 180.0f, aspect = (float)w / (float)(h ? h : 1);
    if (aspect < 1.0f)
        half = atanf(tanf(half) * aspect);
    return v->radius / sinf(half) * 1.02f;
}

static void update_camera(viewer *v)
{
    geo_vec3 eye = geo_v3_add(v->target, geo_v3_scale(v->axis[2], v->distance));
    geo_v3_store(eye, v->options.eye);
    geo_v3_store(v->target, v->options.target);
    geo_v3_store(v->axis[1], v->options.up);
    v->options.use_camera = true;
}

/* A standard view as the orbit camera (the same framing geo render uses). */
static void set_view(viewer *v, geo_render_view view)
{
    geo_vec3 dir, up;
    switch (view) {
    case GEO_VIEW_FRONT: dir = geo_v3(0, 0, 1); up = geo_v3(0, 1, 0); break;
    case GEO_VIEW_BACK: dir = geo_v3(0, 0, -1); up = geo_v3(0, 1, 0); break;
    case GEO_VIEW_LEFT: dir = geo_v3(-1, 0, 0); up = geo_v3(0, 1, 0); break;
    case GEO_VIEW_RIGHT: dir = geo_v3(1, 0, 0); up = geo_v3(0, 1, 0); break;
    case GEO_VIEW_TOP: dir = geo_v3(0, 1, 0); up = geo_v3(0, 0, -1); break;
    case GEO_VIEW_BOTTOM: dir = geo_v3(0, -1, 0); up = geo_v3(0, 0, 1); break;
    case GEO_VIEW_ISO:
    default: dir = geo_v3_normalize(geo_v3(1, 1, 1)); up = geo_v3(0, 1, 0); break;
    }
    v->axis[2] = dir;
    v->axis[0] = geo_v3_normalize(geo_v3_cross(up, dir));
    v->axis[1] = geo_v3_cross(dir, v->axis[0]);
    v->target = geo_v3_load(v->center);
    v->distance = fit_distance(v);
    /* Until the camera moves, draw exactly what `geo render --view` draws. */
    v->options.use_camera = false;
    v->options.view = view;
}

/* Fit to view: the model's bounding sphere centred and framed, looking
 * from where the camera looks now. */
static void fit_view(viewer *v)
{
    v->target = geo_v3_load(v->center);
    v->distance = fit_distance(v);
    update_camera(v);
}

/* Virtual trackball (§6.10): window points lifted onto a unit sphere
 * (a hyperbolic sheet outside it so the map is continuous), rotated by the
 * arc between them. The scene turns with the mouse, so the camera turns the
 * opposite way. */
static geo_vec3 trackball_point(viewer *v, double x, double y)
{
    int w, h;
    glfwGetWindowSize(v->window, &w, &h);
    float s = (float)(w < h ? w : h) * 0.5f;
    float px = (float)(x - 0.5 * w) / s, py = (float)(0.5 * h - y) / s;
    float d2 = px * px + py * py;
    float pz = d2 <= 0.5f ? sqrtf(1.0f - d2) : 0.5f / sqrtf(d2);
    return geo_v3_normalize(geo_v3(px, py, pz));
}

static void rotate_camera(viewer *v, float angle, geo_vec3 axis)
{
    geo_mat4 r = geo_m4_rotate(angle, axis.x, axis.y, axis.z);
    for (int k = 0; k < 3; k++)
        v->axis[k] = geo_v3_normalize(geo_m4_transform_direction(r, v->axis[k]));
    v->axis[0] = geo_v3_normalize(geo_v3_cross(v->axis[1], v->axis[2])); /* keep it orthonormal */
    v->axis[1] = geo_v3_cross(v->axis[2], v->axis[0]);
}

/* Turntable: horizontal motion turns about the world's up axis (Y), vertical
 * motion tilts about the camera's right axis, stopping short of the poles so
 * the horizon never rolls. */
static void turntable_by_drag(viewer *v, double dx, double dy)
{
    int w, h;
    glfwGetWindowSize(v->window, &w, &h);
    float per_pixel = 3.14159265f / (float)(h > 0 ? h : 1);
    const geo_vec3 world_up = geo_v3(0, 1, 0);
    rotate_camera(v, -(float)dx * per_pixel, world_up);
    float tilt = -(float)dy * per_pixel;
    float elevation = asinf(fmaxf(-1.0f, fminf(1.0f, geo_v3_dot(v->axis[2], world_up))));
    const float limit = 0.5f * 3.14159265f - 0.01f;
    if (elevation - tilt > limit)
        tilt = elevation - limit;
    if (elevation - tilt < -limit)
        tilt = elevation + limit;
    /* Rebuild the frame from the view direction so the right axis stays horizontal. */
    geo_vec3 back = geo_v3_normalize(geo_m4_transform_direction(
        geo_m4_rotate(tilt, v->axis[0].x, v->axis[0].y, v->axis[0].z), v->axis[2]));
    geo_vec3 right = geo_v3_cross(world_up, back);
    if (geo_v3_length(right) > 1e-6f) {
        v->axis[2] = back;
        v->axis[0] = geo_v3_normalize(right);
        v->axis[1] = geo_v3_cross(back, v->axis[0]);
    }
    update_camera(v);
}

static void rotate_by_drag(viewer *v, double x0, double y0, double x1, double y1)
{
    if (v->turntable) {
        turntable_by_drag(v, x1 - x0, y1 - y0);
        return;
    }
    geo_vec3 a = trackball_point(v, x0, y0), b = trackball_point(v, x1, y1);
    geo_vec3 axis_eye = geo_v3_cross(a, b);
    float len = geo_v3_length(axis_eye);
    if (len < 1e-7f)
        return;
    float angle = atan2f(len, geo_v3_dot(a, b));
    /* The axis from eye space into world space, then the camera rotates by -angle. */
    geo_vec3 axis = geo_v3_normalize(geo_v3_add(geo_v3_add(geo_v3_scale(v->axis[0], axis_eye.x),
                                                           geo_v3_scale(v->axis[1], axis_eye.y)),
                                                geo_v3_scale(v->axis[2], axis_eye.z)));
    rotate_camera(v, -angle, axis);
    update_camera(v);
}

static void pan(viewer *v, double dx, double dy)
{
    int w, h;
    glfwGetWindowSize(v->window, &w, &h);
    /* Pixels to world units at the target's depth. */
    float scale = 2.0f * v->distance * tanf(0.5f * 35.0f * 3.14159265f / 180.0f) / (float)(h ? h : 1);
    v->target = geo_v3_add(v->target, geo_v3_add(geo_v3_scale(v->axis[0], (float)-dx * scale),
                                                 geo_v3_scale(v->axis[1], (float)dy * scale)));
    update_camera(v);
}

static void zoom(viewer *v, float factor)
{
    if (!(factor > 0.0f) || !isfinite(factor))
        return;
    v->distance /= factor;
    if (v->distance < 1e-3f * v->radius)
        v->distance = 1e-3f * v->radius;
    if (v->distance > 1e3f * v->radius)
        v->distance = 1e3f * v->radius;
    update_camera(v);
}

/* ---- model ---------------------------------------------------------------- */

static file_stamp stamp_of(const char *path)
{
    file_stamp s;
    memset(&s, 0, sizeof s);
    struct stat st;
    if (stat(path, &st) == 0) {
        s.exists = true;
        s.mtime_sec = (long long)st.st_mtim.tv_sec;
        s.mtime_nsec = (long long)st.st_mtim.tv_nsec;
        s.size = (long long)st.st_size;
        s.inode = (long long)st.st_ino;
    }
    return s;
}

static bool same_stamp(const file_stamp *a, const file_stamp *b)
{
    return a->exists == b->exists && a->mtime_sec == b->mtime_sec && a->mtime_nsec == b->mtime_nsec &&
           a->size == b->size && a->inode == b->inode;
}

/* The reduced meshes draw the model's materials too (a simplified mesh keeps
 * its face materials and UVs; the clustered preview has neither, and shows
 * the default material's colour). */
static void set_reduced_materials(viewer *v)
{
    /* a texture too large for the GL was reported for the full mesh already */
    if (v->reduced_renderer)
        (void)geo_renderer_set_materials(v->reduced_renderer, v->materials.materials, v->materials.count);
}

/* The reduced mesh drawn while the camera moves: a real simplification
 * (quadric edge collapse, §13.8) computed once per file rather than every
 * k-th triangle, so the silhouette holds while dragging. */
static void *reduce_thread(void *arg)
{
    reduce_job *job = arg;
    job->status = geo_lod_simplify(job->mesh, &job->options, &job->stats);
    if (job->status)
        snprintf(job->error, sizeof job->error, "%s", geo_last_error());
    if (atomic_exchange(&job->state, JOB_DONE) == JOB_ABANDONED) {
        geo_mesh_destroy(job->mesh);
        free(job);
    }
    return NULL;
}

/* Forgets the job without waiting for it. */
static void reduce_abandon(viewer *v)
{
    reduce_job *job = v->job;
    if (!job)
        return;
    v->job = NULL;
    if (atomic_exchange(&job->state, JOB_ABANDONED) == JOB_DONE) {
        if (job->threaded)
            pthread_join(job->thread, NULL);
        geo_mesh_destroy(job->mesh);
        free(job);
    } else {
        pthread_detach(job->thread);
    }
}

/* Takes over a finished job's mesh (waiting for it with `wait`); whether
 * the reduced mesh changed. Needs the GL context. */
static bool reduce_collect(viewer *v, bool wait)
{
    reduce_job *job = v->job;
    if (!job || (!wait && atomic_load(&job->state) != JOB_DONE))
        return false;
    if (job->threaded)
        pthread_join(job->thread, NULL);
    v->job = NULL;
    geo_status s = job->status;
    if (s)
        geo_fail(s, "%s", job->error);
    if (!s && !v->reduced_renderer && !(s = geo_renderer_create(&v->gl, &v->reduced_renderer)))
        set_reduced_materials(v);
    if (!s)
        s = geo_renderer_upload(v->reduced_renderer, job->mesh);
    if (s) {
        fprintf(stderr, "geo-view: no reduced mesh: %s\n", geo_last_error());
    } else {
        v->reduced_triangles = job->stats.triangles_out;
        fprintf(stderr, "geo-view: %llu triangles: drawing %llu while the camera moves (simplified in %.2f s)\n",
                (unsigned long long)job->source_triangles, (unsigned long long)job->stats.triangles_out,
                geo_wall_seconds() - job->started);
    }
    geo_mesh_destroy(job->mesh);
    free(job);
    return true;
}

/* The clustered preview (cluster.h), shown until the simplification is in:
 * a tenth of a second where the edge collapses take seconds. */
static void show_clustered(viewer *v, const geo_mesh *mesh, uint64_t source_triangles, uint64_t target)
{
    double t0 = geo_wall_seconds();
    geo_mesh *clustered = NULL;
    geo_status s = geo_view_cluster(mesh, target, &clustered);
    double clustered_at = geo_wall_seconds();
    if (!s && !v->reduced_renderer && !(s = geo_renderer_create(&v->gl, &v->reduced_renderer)))
        set_reduced_materials(v);
    if (!s)
        s = geo_renderer_upload(v->reduced_renderer, clustered);
    if (s) {
        fprintf(stderr, "geo-view: no clustered preview: %s\n", geo_last_error());
    } else {
        v->reduced_triangles = geo_mesh_triangle_count(clustered);
        fprintf(stderr,
                "geo-view: %llu triangles: drawing %llu while the camera moves (clustered in %.3f s, uploaded in "
                "%.3f s)\n",
                (unsigned long long)source_triangles, (unsigned long long)v->reduced_triangles, clustered_at - t0,
                geo_wall_seconds() - clustered_at);
    }
    geo_mesh_destroy(clustered);
}

static geo_status start_simplify(viewer *v, const geo_mesh *mesh, uint64_t triangles, uint64_t target)
{
    reduce_job *job = calloc(1, sizeof *job);
    if (!job)
        return geo_fail_oom();
    geo_status s = geo_mesh_copy(mesh, &job->mesh);
    if (s) {
        free(job);
        return s;
    }
    job->options = geo_lod_options_default();
    job->options.target_triangles = target;
    job->source_triangles = triangles;
    job->started = geo_wall_seconds();
    atomic_init(&job->state, JOB_RUNNING);
    job->threaded = pthread_create(&job->thread, NULL, reduce_thread, job) == 0;
    v->job = job;
    if (!job->threaded) /* no thread to be had: simplify here, at load */
        reduce_thread(job);
    return GEO_OK;
}

static geo_status make_reduced(viewer *v, const geo_mesh *mesh, uint64_t triangles)
{
    reduce_abandon(v);
    v->reduced_triangles = 0;
    v->simplify_target = 0;
    if (triangles <= v->reduce_above)
        return GEO_OK;
    uint64_t target = v->reduce_above / 4 < REDUCED_TRIANGLES ? v->reduce_above / 4 : REDUCED_TRIANGLES;
    if (target < 4)
        target = 4;
    show_clustered(v, mesh, triangles, target);
    /* Scripts see the same frames every run: the clustered mesh until the
     * script asks for the simplified one, which is then made in the
     * foreground (and no thread competes with the frames it times). */
    if (v->scripted) {
        v->simplify_target = target;
        return GEO_OK;
    }
    if (start_simplify(v, mesh, triangles, target)) /* the clustered mesh stays */
        fprintf(stderr, "geo-view: no simplified mesh: %s\n", geo_last_error());
    return GEO_OK;
}

/* The script's `simplified`: the quadric simplification replaces the clustered mesh. */
static void script_simplify(viewer *v)
{
    if (!v->simplify_target)
        return;
    uint64_t target = v->simplify_target;
    v->simplify_target = 0;
    const geo_mesh *full = v->pm ? v->pm->mesh : v->mesh;
    geo_status s = start_simplify(v, v->mesh, geo_mesh_triangle_count(full), target);
    if (s)
        fprintf(stderr, "geo-view: no simplified mesh: %s\n", geo_last_error());
    else
        reduce_collect(v, true);
}

/* Replaces the drawn mesh; on failure everything stays as it was. */
static geo_status show_mesh(viewer *v, geo_mesh *mesh)
{
    geo_status s = GEO_OK;
    if (!mesh->normals) {
        /* Normals split at creases, as geo render makes them, so both draw
         * the same; on a copy, since splitting adds vertices and the stats
         * and picking speak of the file's own. */
        geo_mesh *lit = NULL;
        s = geo_mesh_copy(mesh, &lit);
        if (!s) {
            geo_normal_options no = geo_normal_options_default();
            no.crease_angle_degrees = v->crease;
            s = geo_mesh_compute_normals(lit, &no);
            if (!s)
                s = geo_renderer_upload(v->renderer, lit);
            geo_mesh_destroy(lit);
        }
    } else {
        s = geo_renderer_upload(v->renderer, mesh);
    }
    if (s)
        return s;
    geo_mesh_destroy(v->mesh);
    v->mesh = mesh;
    v->generation++;
    geo_pick_destroy(v->pick);
    v->pick = NULL;
    v->has_hit = false;
    return GEO_OK;
}

static void print_lod(const viewer *v)
{
    if (v->pm)
        printf("lod vertices %u triangles %u\n", v->level, geo_progressive_triangle_count(v->pm, v->level));
    else
        printf("lod none\n");
    fflush(stdout);
}

static geo_status set_level(viewer *v, uint32_t level)
{
    if (!v->pm)
        return GEO_OK;
    uint32_t lo = v->pm->base_vertices, hi = v->pm->mesh->vertex_count;
    level = level < lo ? lo : level > hi ? hi : level;
    if (level == v->level)
        return GEO_OK;
    geo_mesh *m;
    geo_status s = geo_progressive_extract(v->pm, level, &m);
    if (!s && (s = show_mesh(v, m)))
        geo_mesh_destroy(m);
    if (s)
        return s;
    v->level = level;
    if (!v->options.use_camera)
        update_camera(v); /* the level's bounds must not move a standard view */
    return GEO_OK;
}

static void set_level_fraction(viewer *v, double f)
{
    if (!v->pm)
        return;
    f = f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f;
    uint32_t lo = v->pm->base_vertices, hi = v->pm->mesh->vertex_count;
    if (set_level(v, lo + (uint32_t)floor(f * (double)(hi - lo) + 0.5)))
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
}

static void step_level(viewer *v, int direction)
{
    if (!v->pm)
        return;
    uint32_t lo = v->pm->base_vertices, hi = v->pm->mesh->vertex_count;
    uint32_t step = (hi - lo) / 20 > 0 ? (hi - lo) / 20 : 1;
    uint32_t level = direction < 0 ? (v->level - lo > step ? v->level - step : lo)
                                   : (hi - v->level > step ? v->level + step : hi);
    if (set_level(v, level))
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
}

/* A model read from a file, not yet shown. */
typedef struct model_file {
    geo_mesh *mesh;           /* the full mesh (a progressive mesh's finest level) */
    geo_progressive_mesh *pm; /* NULL for a plain mesh */
    file_stamp stamp;
    geo_render_material_set materials; /* decoded; uploaded when the model is shown */
} model_file;

static void print_warning(void *user, const char *message)
{
    (void)user;
    fprintf(stderr, "geo-view: warning: %s\n", message);
}

/* The model's materials and textures (warnings on stderr); a glTF file's
 * scene is read again for its materials, images and samplers. */
static geo_status read_materials(const char *path, const char *texture, model_file *out)
{
    const geo_mesh *mesh = out->pm ? out->pm->mesh : out->mesh;
    geo_format format = geo_format_from_path(path);
    geo_scene *scene = NULL;
    if ((format == GEO_FORMAT_GLTF || format == GEO_FORMAT_GLB) && (mesh->material_count > 0 || texture)) {
        geo_status s = geo_scene_read(path, NULL, &scene, NULL);
        if (s)
            return s;
    }
    geo_status s = geo_render_materials_load(mesh, path, scene, texture, 0, print_warning, NULL, &out->materials);
    geo_scene_destroy(scene);
    return s;
}

static void drop_model(model_file *file)
{
    geo_mesh_destroy(file->mesh);
    geo_progressive_destroy(file->pm);
    geo_render_materials_free(&file->materials);
    memset(file, 0, sizeof *file);
}

static geo_status read_model(const char *path, const char *texture, model_file *out)
{
    memset(out, 0, sizeof *out);
    /* Stamped before reading: a change during the read is seen at the next poll. */
    out->stamp = stamp_of(path);
    geo_status s;
    if (geo_view_is_progressive(path)) {
        s = geo_pm_read(path, NULL, &out->pm);
        if (!s)
            s = geo_progressive_extract(out->pm, out->pm->mesh->vertex_count, &out->mesh);
    } else {
        s = geo_mesh_read(path, NULL, &out->mesh, NULL);
    }
    if (!s)
        s = geo_mesh_check(out->mesh);
    if (!s)
        s = read_materials(path, texture, out);
    if (s)
        drop_model(out);
    return s;
}

/* Shows a model read by read_model (taking it over, also on failure).
 * keep_camera: a reload in watch mode; otherwise the camera is fitted to
 * the new model. On failure the current model stays. */
static geo_status install_model(viewer *v, const char *path, model_file *file, bool keep_camera,
                                geo_render_view initial)
{
    char *copy = malloc(strlen(path) + 1);
    geo_status s = copy ? show_mesh(v, file->mesh) : geo_fail_oom();
    if (s) {
        free(copy);
        drop_model(file);
        return s;
    }
    /* The GPU takes the texels; a texture too large for it draws the fallback. */
    geo_render_materials_free(&v->materials);
    v->materials = file->materials;
    memset(&file->materials, 0, sizeof file->materials);
    geo_status ms = geo_renderer_set_materials(v->renderer, v->materials.materials, v->materials.count);
    if (ms)
        fprintf(stderr, "geo-view: warning: %s\n", geo_last_error());
    set_reduced_materials(v);
    strcpy(copy, path);
    const geo_mesh *full = file->pm ? file->pm->mesh : file->mesh;
    uint64_t triangles = geo_mesh_triangle_count(full);
    if ((s = make_reduced(v, v->mesh, triangles))) {
        /* The model shows; only the interaction aid is missing. */
        fprintf(stderr, "geo-view: no reduced mesh: %s\n", geo_last_error());
        v->reduced_triangles = 0;
    }
    geo_progressive_destroy(v->pm);
    v->pm = file->pm;
    v->level = file->pm ? file->pm->mesh->vertex_count : 0;
    free(v->path);
    v->path = copy;
    v->loaded = v->pending = file->stamp;
    geo_bounds b;
    geo_mesh_bounds(full, &b);
    memcpy(v->center, b.center, sizeof v->center);
    v->radius = b.radius > 0.0f ? b.radius : 1.0f;
    if (keep_camera) {
        if (!v->options.use_camera)
            update_camera(v);
    } else if (v->options.use_camera) {
        fit_view(v);
    } else {
        set_view(v, initial);
    }
    char title[512];
    snprintf(title, sizeof title, "geo-view %s (%u vertices, %llu triangles)", base_name(path),
             full->vertex_count, (unsigned long long)triangles);
    glfwSetWindowTitle(v->window, title);
    return GEO_OK;
}

static geo_status load_model(viewer *v, const char *path, bool keep_camera, geo_render_view initial)
{
    model_file file;
    geo_status s = read_model(path, v->texture, &file);
    return s ? s : install_model(v, path, &file, keep_camera, initial);
}

/* Watch mode: reload once the file has changed and then held still for one
 * poll, so a writer that is not atomic is not read half-way. */
static bool poll_watch(viewer *v)
{
    if (!v->watch || !v->path)
        return false;
    file_stamp now = stamp_of(v->path);
    if (!now.exists || same_stamp(&now, &v->loaded))
        return false;
    if (!same_stamp(&now, &v->pending)) {
        v->pending = now;
        return false;
    }
    char *path = malloc(strlen(v->path) + 1);
    if (!path)
        return false;
    strcpy(path, v->path);
    geo_status s = load_model(v, path, true, GEO_VIEW_ISO);
    if (s) {
        fprintf(stderr, "geo-view: reload failed, keeping the last good model: %s\n", geo_last_error());
        v->loaded = now; /* retried at the next change */
    } else {
        fprintf(stderr, "geo-view: reloaded %s\n", path);
    }
    free(path);
    return s == GEO_OK;
}

/* ---- picking -------------------------------------------------------------- */

static bool pick_at(viewer *v, double x, double y)
{
    v->has_hit = false;
    if (!v->pick) {
        geo_status s = geo_pick_create(v->mesh, &v->pick);
        if (s) {
            fprintf(stderr, "geo-view: picking: %s\n", geo_last_error());
            return false;
        }
    }
    int fw, fh, ww, wh;
    glfwGetFramebufferSize(v->window, &fw, &fh);
    glfwGetWindowSize(v->window, &ww, &wh);
    float model_view[16], projection[16];
    geo_renderer_camera(v->renderer, &v->options, (uint32_t)fw, (uint32_t)fh, model_view, projection);
    double origin[3], dir[3];
    if (geo_pick_unproject(model_view, projection, ww, wh, x, y, origin, dir))
        v->has_hit = geo_pick_ray(v->pick, origin, dir, !v->options.no_cull, &v->hit);
    const geo_pick_hit *h = &v->hit;
    if (v->has_hit)
        printf("pick face %u triangle %u %u %u position %.9g %.9g %.9g barycentric %.9f %.9f %.9f\n", h->face,
               h->corners[0], h->corners[1], h->corners[2], h->position[0], h->position[1], h->position[2],
               h->barycentric[0], h->barycentric[1], h->barycentric[2]);
    else
        printf("pick none\n");
    fflush(stdout);
    return v->has_hit;
}

/* ---- drawing -------------------------------------------------------------- */

static bool camera_moving(const viewer *v)
{
    return v->rotating || v->panning || v->spinning || geo_wall_seconds() - v->wheel_clock < 0.3;
}

static uint64_t drawn_triangles(const viewer *v, bool *reduced)
{
    uint64_t full = v->pm ? geo_progressive_triangle_count(v->pm, v->level) : geo_mesh_triangle_count(v->mesh);
    *reduced = v->reduced_triangles > 0 && full > v->reduce_above && camera_moving(v);
    return *reduced ? v->reduced_triangles : full;
}

static int text_scale(int height)
{
    return height >= 480 ? 2 : 1;
}

typedef struct slider_box {
    float x, y, w, h;
} slider_box;

/* The LOD slider's track, in window pixels (the overlay draws in framebuffer
 * pixels; with HiDPI scaling the two differ by the content scale). */
static slider_box slider_track(int width, int height, int scale)
{
    slider_box b;
    b.x = 12.0f * (float)scale;
    b.w = (float)width - 24.0f * (float)scale;
    b.h = 4.0f * (float)scale;
    b.y = (float)height - 12.0f * (float)scale - b.h;
    return b;
}

static void draw_overlay(viewer *v, int w, int h)
{
    geo_overlay *o = v->overlay;
    geo_overlay_begin(o, (uint32_t)w, (uint32_t)h);
    const int scale = text_scale(h);
    const float line = (float)(10 * scale), pad = (float)(4 * scale);
    const float panel[4] = {0.0f, 0.0f, 0.0f, 0.55f}, text[4] = {1.0f, 0.85f, 0.2f, 1.0f};
    const float dim[4] = {0.75f, 0.75f, 0.75f, 1.0f};
    char lines[6][160];
    int n = 0;
    if (v->show_stats) {
        bool reduced;
        uint64_t drawn = drawn_triangles(v, &reduced);
        snprintf(lines[n++], sizeof lines[0], "%.60s", base_name(v->path));
        snprintf(lines[n++], sizeof lines[0], "vertices %u  triangles %llu", v->mesh->vertex_count,
                 (unsigned long long)geo_mesh_triangle_count(v->mesh));
        snprintf(lines[n++], sizeof lines[0], "frame %.2f ms  %.1f fps", v->frame_ms,
                 v->frame_ms > 0.0 ? 1000.0 / v->frame_ms : 0.0);
        if (reduced)
            snprintf(lines[n++], sizeof lines[0], "moving: %llu triangles", (unsigned long long)drawn);
        if (v->pm)
            snprintf(lines[n++], sizeof lines[0], "LOD %u / %u vertices", v->level, v->pm->mesh->vertex_count);
        snprintf(lines[n++], sizeof lines[0], "%s%s", v->turntable ? "turntable" : "trackball",
                 v->watch ? "  watching" : "");
        float width = 0.0f;
        for (int i = 0; i < n; i++)
            width = fmaxf(width, geo_overlay_text_width(lines[i], scale));
        geo_overlay_rect(o, 0.0f, 0.0f, width + 2.0f * pad, (float)n * line + 2.0f * pad, panel);
        for (int i = 0; i < n; i++)
            geo_overlay_text(o, pad, pad + (float)i * line, scale, i == 0 ? dim : text, lines[i]);
    }
    float bottom = (float)h;
    if (v->pm) {
        slider_box b = slider_track(w, h, scale);
        uint32_t lo = v->pm->base_vertices, hi = v->pm->mesh->vertex_count;
        float f = hi > lo ? (float)(v->level - lo) / (float)(hi - lo) : 1.0f;
        const float track[4] = {0.1f, 0.1f, 0.12f, 0.7f}, fill[4] = {1.0f, 0.85f, 0.2f, 0.9f};
        geo_overlay_rect(o, b.x, b.y, b.w, b.h, track);
        geo_overlay_rect(o, b.x, b.y, b.w * f, b.h, fill);
        geo_overlay_rect(o, b.x + b.w * f - 2.0f * (float)scale, b.y - 3.0f * (float)scale, 4.0f * (float)scale,
                         b.h + 6.0f * (float)scale, fill);
        bottom = b.y - 6.0f * (float)scale;
    }
    if (v->has_hit) {
        const geo_pick_hit *p = &v->hit;
        char info[2][160];
        snprintf(info[0], sizeof info[0], "face %u  at %.4g %.4g %.4g", p->face, p->position[0], p->position[1],
                 p->position[2]);
        snprintf(info[1], sizeof info[1], "barycentric %.3f %.3f %.3f", p->barycentric[0], p->barycentric[1],
                 p->barycentric[2]);
        float width = fmaxf(geo_overlay_text_width(info[0], scale), geo_overlay_text_width(info[1], scale));
        float top = bottom - 2.0f * line - 2.0f * pad;
        geo_overlay_rect(o, 0.0f, top, width + 2.0f * pad, 2.0f * line + 2.0f * pad, panel);
        geo_overlay_text(o, pad, top + pad, scale, text, info[0]);
        geo_overlay_text(o, pad, top + pad + line, scale, text, info[1]);
        /* A marker on the picked point, projected with the drawn camera. */
        float mv[16], pr[16];
        geo_renderer_camera(v->renderer, &v->options, (uint32_t)w, (uint32_t)h, mv, pr);
        double e[4] = {0, 0, 0, 0}, c[4] = {0, 0, 0, 0};
        const double x[4] = {p->position[0], p->position[1], p->position[2], 1.0};
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 4; k++)
                e[r] += (double)mv[k * 4 + r] * x[k];
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 4; k++)
                c[r] += (double)pr[k * 4 + r] * e[k];
        if (c[3] > 0.0) {
            float sx = (float)((c[0] / c[3] * 0.5 + 0.5) * w), sy = (float)((0.5 - c[1] / c[3] * 0.5) * h);
            const float marker[4] = {1.0f, 0.2f, 0.6f, 1.0f};
            float s = (float)scale;
            geo_overlay_rect(o, sx - 5.0f * s, sy - 0.5f * s, 10.0f * s, s, marker);
            geo_overlay_rect(o, sx - 0.5f * s, sy - 5.0f * s, s, 10.0f * s, marker);
        }
    }
}

static void scene_target_release(viewer *v)
{
    scene_target *t = &v->scene;
    const geo_gl *gl = &v->gl;
    if (t->fbo) {
        gl->DeleteFramebuffers(1, &t->fbo);
        gl->DeleteRenderbuffers(1, &t->color);
        gl->DeleteRenderbuffers(1, &t->depth);
    }
    if (t->resolve_fbo) {
        gl->DeleteFramebuffers(1, &t->resolve_fbo);
        gl->DeleteRenderbuffers(1, &t->resolve_color);
    }
    bool failed = t->failed;
    memset(t, 0, sizeof *t);
    t->failed = failed;
}

/* The offscreen target for still frames at the window's size. As in geo
 * render: four samples per pixel are 2x2 supersampling on a CPU rasteriser
 * (llvmpipe's MSAA costs more than shading four times the pixels, and its
 * box-filtered resolve is the same), MSAA elsewhere. */
static bool scene_target_ready(viewer *v, int w, int h)
{
    scene_target *t = &v->scene;
    if (t->failed)
        return false;
    if (t->fbo && t->width == w && t->height == h)
        return true;
    scene_target_release(v);
    const geo_gl *gl = &v->gl;
    GLint max_samples = 0, max_size = 0;
    gl->GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    gl->GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    t->scale = 1;
    t->samples = v->samples >= 2 ? (int)v->samples : 0;
    if (t->samples && v->software && 2 * w <= max_size && 2 * h <= max_size) {
        t->scale = 2;
        t->samples = 0;
    }
    if (t->samples > max_samples)
        t->samples = max_samples >= 2 ? max_samples : 0;
    t->width = w;
    t->height = h;
    GLsizei sw = (GLsizei)(w * t->scale), sh = (GLsizei)(h * t->scale);
    gl->GenFramebuffers(1, &t->fbo);
    gl->GenRenderbuffers(1, &t->color);
    gl->GenRenderbuffers(1, &t->depth);
    gl->BindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    gl->BindRenderbuffer(GL_RENDERBUFFER, t->color);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, t->samples, GL_RGBA8, sw, sh);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->color);
    gl->BindRenderbuffer(GL_RENDERBUFFER, t->depth);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, t->samples, GL_DEPTH_COMPONENT24, sw, sh);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth);
    bool ok = gl->CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (ok && (t->scale > 1 || t->samples)) {
        gl->GenFramebuffers(1, &t->resolve_fbo);
        gl->GenRenderbuffers(1, &t->resolve_color);
        gl->BindFramebuffer(GL_FRAMEBUFFER, t->resolve_fbo);
        gl->BindRenderbuffer(GL_RENDERBUFFER, t->resolve_color);
        gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->resolve_color);
        ok = gl->CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    }
    gl->BindRenderbuffer(GL_RENDERBUFFER, 0);
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (gl->GetError() != GL_NO_ERROR || !ok) {
        fprintf(stderr, "geo-view: no %dx%d offscreen target: still frames are not antialiased\n", w, h);
        scene_target_release(v);
        t->failed = true;
        return false;
    }
    return true;
}

/* The still frame for the current scene into the offscreen target, unless
 * the one kept there is already it; whether it was drawn. */
static geo_status draw_still(viewer *v, int w, int h, bool *drew)
{
    scene_target *t = &v->scene;
    scene_key key;
    memset(&key, 0, sizeof key);
    memcpy(&key.options, &v->options, sizeof key.options);
    key.width = w;
    key.height = h;
    key.generation = v->generation;
    *drew = false;
    if (t->valid && memcmp(&key, &t->key, sizeof key) == 0)
        return GEO_OK;
    const geo_gl *gl = &v->gl;
    t->valid = false;
    gl->BindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    v->gl.pixel_scale = (unsigned)t->scale;
    geo_status s = geo_renderer_draw(v->renderer, &v->options, (uint32_t)w, (uint32_t)h);
    v->gl.pixel_scale = 0;
    if (s)
        return s;
    if (t->resolve_fbo) {
        /* A 2:1 linear blit averages each 2x2 block (every destination
         * pixel centre falls on the corner the four share). */
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, t->fbo);
        gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, t->resolve_fbo);
        gl->BlitFramebuffer(0, 0, w * t->scale, h * t->scale, 0, 0, w, h, GL_COLOR_BUFFER_BIT,
                            t->scale > 1 ? GL_LINEAR : GL_NEAREST);
    }
    t->key = key;
    t->valid = true;
    *drew = true;
    return GEO_OK;
}

static int draw(viewer *v)
{
    int w, h;
    glfwGetFramebufferSize(v->window, &w, &h);
    if (w < 1 || h < 1)
        return 0;
    reduce_collect(v, false);
    bool reduced;
    drawn_triangles(v, &reduced);
    double t0 = geo_wall_seconds();
    geo_status s = GEO_OK;
    if (camera_moving(v) || !scene_target_ready(v, w, h)) {
        /* Moving: one sample per pixel, the reduced mesh on large models,
         * straight into the window. */
        v->gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        s = geo_renderer_draw(reduced ? v->reduced_renderer : v->renderer, &v->options, (uint32_t)w, (uint32_t)h);
        v->last_kind = camera_moving(v) ? FRAME_MOVING : FRAME_STILL;
    } else {
        bool drew;
        s = draw_still(v, w, h, &drew);
        v->last_kind = drew ? FRAME_STILL : FRAME_REUSED;
        if (!s) {
            const geo_gl *gl = &v->gl;
            gl->BindFramebuffer(GL_READ_FRAMEBUFFER, v->scene.resolve_fbo ? v->scene.resolve_fbo : v->scene.fbo);
            gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
            gl->BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
        }
    }
    if (!s && v->last_kind != FRAME_REUSED && (v->show_stats || v->scripted)) {
        /* Only when the figure is shown: waiting for the GPU costs the overlap of CPU and GPU. */
        v->gl.Finish();
        double ms = 1000.0 * (geo_wall_seconds() - t0);
        v->frame_ms = v->frame_ms > 0.0 ? 0.8 * v->frame_ms + 0.2 * ms : ms;
        v->last_frame_ms = ms;
    }
    if (!s) {
        draw_overlay(v, w, h);
        s = geo_overlay_draw(v->overlay);
    }
    if (s) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        return CLI_EXIT_UNSUPPORTED;
    }
    return 0;
}

/* Draws a fresh frame into the back buffer and reads it before the swap. */
static int screenshot(viewer *v, const char *path)
{
    int w, h;
    glfwGetFramebufferSize(v->window, &w, &h);
    int rc = draw(v);
    if (rc)
        return rc;
    v->gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    v->gl.ReadBuffer(GL_BACK);
    geo_image *img;
    geo_status s = geo_gl_read_image(&v->gl, (uint32_t)w, (uint32_t)h, &img);
    if (!s) {
        s = geo_image_write(path, img, GEO_IMAGE_AUTO);
        geo_image_destroy(img);
    }
    if (s) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        return s == GEO_ERR_IO ? CLI_EXIT_IO : CLI_EXIT_UNSUPPORTED;
    }
    return 0;
}

/* ---- input ---------------------------------------------------------------- */

static void key(viewer *v, int k, int mods)
{
    int w, h;
    glfwGetWindowSize(v->window, &w, &h);
    switch (k) {
    case GLFW_KEY_1: set_view(v, GEO_VIEW_FRONT); break;
    case GLFW_KEY_2: set_view(v, GEO_VIEW_BACK); break;
    case GLFW_KEY_3: set_view(v, GEO_VIEW_LEFT); break;
    case GLFW_KEY_4: set_view(v, GEO_VIEW_RIGHT); break;
    case GLFW_KEY_5: set_view(v, GEO_VIEW_TOP); break;
    case GLFW_KEY_6: set_view(v, GEO_VIEW_BOTTOM); break;
    case GLFW_KEY_0: case GLFW_KEY_R: set_view(v, GEO_VIEW_ISO); break;
    case GLFW_KEY_Z: fit_view(v); break;
    case GLFW_KEY_O: v->turntable = !v->turntable; break;
    case GLFW_KEY_SPACE:
        v->spinning = !v->spinning;
        v->spin_clock = geo_wall_seconds();
        break;
    case GLFW_KEY_LEFT: pan(v, -0.05 * w, 0); break;
    case GLFW_KEY_RIGHT: pan(v, 0.05 * w, 0); break;
    case GLFW_KEY_UP: pan(v, 0, -0.05 * h); break;
    case GLFW_KEY_DOWN: pan(v, 0, 0.05 * h); break;
    case GLFW_KEY_EQUAL: case GLFW_KEY_KP_ADD: zoom(v, 1.25f); break;
    case GLFW_KEY_MINUS: case GLFW_KEY_KP_SUBTRACT: zoom(v, 0.8f); break;
    case GLFW_KEY_F:
        v->options.shading = v->options.shading == GEO_SHADING_FLAT ? GEO_SHADING_SMOOTH : GEO_SHADING_FLAT;
        break;
    case GLFW_KEY_W: v->options.wireframe = !v->options.wireframe; break;
    case GLFW_KEY_N: v->options.normals = !v->options.normals; break;
    case GLFW_KEY_U: v->options.uv_checker = !v->options.uv_checker; break;
    case GLFW_KEY_T: v->options.no_textures = !v->options.no_textures; break;
    case GLFW_KEY_D:
        v->options.debug_view = (geo_render_debug)((v->options.debug_view + 1) % GEO_RENDER_DEBUG_COUNT);
        if (v->scripted)
            printf("debug view %s\n", geo_render_debug_name(v->options.debug_view));
        break;
    case GLFW_KEY_C: v->options.no_cull = !v->options.no_cull; break;
    case GLFW_KEY_S: v->show_stats = !v->show_stats; break;
    case GLFW_KEY_LEFT_BRACKET: case GLFW_KEY_RIGHT_BRACKET: case GLFW_KEY_HOME: case GLFW_KEY_END:
        if (k == GLFW_KEY_HOME || k == GLFW_KEY_END)
            set_level_fraction(v, k == GLFW_KEY_HOME ? 0.0 : 1.0);
        else
            step_level(v, k == GLFW_KEY_LEFT_BRACKET ? -1 : +1);
        if (v->scripted)
            print_lod(v);
        break;
    case GLFW_KEY_P: {
        char path[64];
        snprintf(path, sizeof path, "geo-view-%03d.png", v->screenshots++);
        if (screenshot(v, path) == 0)
            fprintf(stderr, "geo-view: wrote %s\n", path);
        break;
    }
    case GLFW_KEY_Q: case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(v->window, GLFW_TRUE); break;
    default: break;
    }
    (void)mods;
}

/* Whether window point (x, y) is on the LOD slider, and its fraction there. */
static bool on_slider(viewer *v, double x, double y, double *fraction)
{
    if (!v->pm)
        return false;
    int fw, fh, ww, wh;
    glfwGetFramebufferSize(v->window, &fw, &fh);
    glfwGetWindowSize(v->window, &ww, &wh);
    double sx = ww > 0 ? (double)fw / ww : 1.0, sy = wh > 0 ? (double)fh / wh : 1.0;
    int scale = text_scale(fh);
    slider_box b = slider_track(fw, fh, scale);
    double px = x * sx, py = y * sy;
    *fraction = b.w > 0 ? (px - b.x) / b.w : 1.0;
    return py >= b.y - 8.0 * scale && py <= b.y + b.h + 8.0 * scale && px >= b.x - 8.0 * scale &&
           px <= b.x + b.w + 8.0 * scale;
}

static void mouse_button(viewer *v, int button, bool down, double x, double y, int mods)
{
    double fraction;
    if (!down) {
        if (button == GLFW_MOUSE_BUTTON_LEFT && v->pressed_left && !v->moved && !v->slider_drag)
            pick_at(v, x, y);
        if (button == GLFW_MOUSE_BUTTON_LEFT)
            v->pressed_left = false;
        v->rotating = v->panning = v->slider_drag = false;
        v->last_x = x;
        v->last_y = y;
        return;
    }
    v->press_x = v->last_x = x;
    v->press_y = v->last_y = y;
    v->moved = false;
    if (button == GLFW_MOUSE_BUTTON_LEFT) {
        v->pressed_left = true;
        if (on_slider(v, x, y, &fraction)) {
            v->slider_drag = true;
            set_level_fraction(v, fraction);
            if (v->scripted)
                print_lod(v);
        } else if (mods & GLFW_MOD_SHIFT) {
            v->panning = true;
        } else {
            v->rotating = true;
        }
    } else {
        v->panning = true;
    }
}

static void mouse_move(viewer *v, double x, double y)
{
    /* A click that wanders a few pixels is still a click. */
    if (fabs(x - v->press_x) + fabs(y - v->press_y) > 3.0)
        v->moved = true;
    double fraction;
    if (v->slider_drag) {
        on_slider(v, x, y, &fraction);
        set_level_fraction(v, fraction);
    } else if (v->rotating && v->moved) {
        rotate_by_drag(v, v->last_x, v->last_y, x, y);
    } else if (v->panning) {
        pan(v, x - v->last_x, y - v->last_y);
    }
    if (!v->rotating || v->moved) {
        v->last_x = x;
        v->last_y = y;
    }
}

static void on_key(GLFWwindow *window, int k, int scancode, int action, int mods)
{
    (void)scancode;
    if (action == GLFW_PRESS || action == GLFW_REPEAT)
        key(glfwGetWindowUserPointer(window), k, mods);
}

static void on_button(GLFWwindow *window, int button, int action, int mods)
{
    viewer *v = glfwGetWindowUserPointer(window);
    double x, y;
    glfwGetCursorPos(window, &x, &y);
    mouse_button(v, button, action == GLFW_PRESS, x, y, mods);
}

static void on_cursor(GLFWwindow *window, double x, double y)
{
    mouse_move(glfwGetWindowUserPointer(window), x, y);
}

static void on_scroll(GLFWwindow *window, double dx, double dy)
{
    (void)dx;
    viewer *v = glfwGetWindowUserPointer(window);
    v->wheel_clock = geo_wall_seconds();
    zoom(v, powf(1.1f, (float)dy));
}

static geo_render_view view_from_camera(const viewer *v);

static void drop_file(viewer *v, const char *path)
{
    geo_status s = load_model(v, path, false, view_from_camera(v));
    if (s)
        fprintf(stderr, "geo-view: cannot open the dropped file: %s\n", geo_last_error());
    else
        fprintf(stderr, "geo-view: opened %s\n", path);
}

static void on_drop(GLFWwindow *window, int count, const char **paths)
{
    /* One model at a time: the first file dropped. */
    if (count > 0)
        drop_file(glfwGetWindowUserPointer(window), paths[0]);
}

static geo_render_view view_from_camera(const viewer *v)
{
    return v->options.use_camera ? GEO_VIEW_ISO : v->options.view;
}

/* ---- scripts -------------------------------------------------------------- */

static int key_from_name(const char *name)
{
    if (strlen(name) == 1) {
        char c = name[0];
        if (c >= 'a' && c <= 'z')
            return GLFW_KEY_A + (c - 'a');
        if (c >= 'A' && c <= 'Z')
            return GLFW_KEY_A + (c - 'A');
        if (c >= '0' && c <= '9')
            return GLFW_KEY_0 + (c - '0');
        switch (c) {
        case '[': return GLFW_KEY_LEFT_BRACKET;
        case ']': return GLFW_KEY_RIGHT_BRACKET;
        case '+': case '=': return GLFW_KEY_EQUAL;
        case '-': return GLFW_KEY_MINUS;
        default: return -1;
        }
    }
    static const struct {
        const char *name;
        int key;
    } named[] = {{"space", GLFW_KEY_SPACE}, {"left", GLFW_KEY_LEFT}, {"right", GLFW_KEY_RIGHT},
                 {"up", GLFW_KEY_UP},       {"down", GLFW_KEY_DOWN}, {"home", GLFW_KEY_HOME},
                 {"end", GLFW_KEY_END}};
    for (size_t i = 0; i < sizeof named / sizeof named[0]; i++)
        if (strcmp(name, named[i].name) == 0)
            return named[i].key;
    return -1;
}

static int button_from_name(const char *name)
{
    if (strcmp(name, "left") == 0)
        return GLFW_MOUSE_BUTTON_LEFT;
    if (strcmp(name, "right") == 0)
        return GLFW_MOUSE_BUTTON_RIGHT;
    if (strcmp(name, "middle") == 0)
        return GLFW_MOUSE_BUTTON_MIDDLE;
    return -1;
}

static void print_stats(viewer *v)
{
    bool reduced;
    uint64_t drawn = drawn_triangles(v, &reduced);
    printf("stats vertices %u triangles %llu drawn %llu%s frame_ms %.3f last_frame_ms %.3f\n", v->mesh->vertex_count,
           (unsigned long long)geo_mesh_triangle_count(v->mesh), (unsigned long long)drawn,
           reduced ? " reduced" : "", v->frame_ms, v->last_frame_ms);
    fflush(stdout);
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *values, unsigned count)
{
    if (count == 0)
        return 0.0;
    qsort(values, count, sizeof *values, compare_doubles);
    return count % 2 ? values[count / 2] : 0.5 * (values[count / 2 - 1] + values[count / 2]);
}

static void print_timing(viewer *v)
{
    static const char *const names[FRAME_KINDS] = {"moving", "still", "reused"};
    frame_times *t = v->times;
    printf("timing");
    for (int k = 0; k < FRAME_KINDS; k++) {
        unsigned n = t->count[k];
        double cpu = median(t->cpu_ms[k], n), wall = median(t->wall_ms[k], n);
        printf(" %s %u cpu_ms %.3f wall_ms %.3f", names[k], n, cpu, wall);
        t->count[k] = 0;
    }
    printf("\n");
    fflush(stdout);
}

/* One frame of a script: drawn, swapped and waited for, timed by its kind. */
static int script_frame(viewer *v)
{
    double c0 = geo_cpu_seconds(), w0 = geo_wall_seconds();
    int rc = draw(v);
    if (rc)
        return rc;
    glfwSwapBuffers(v->window);
    v->gl.Finish();
    frame_times *t = v->times;
    unsigned *n = &t->count[v->last_kind];
    if (*n < TIMING_CAPACITY) {
        t->cpu_ms[v->last_kind][*n] = 1000.0 * (geo_cpu_seconds() - c0);
        t->wall_ms[v->last_kind][*n] = 1000.0 * (geo_wall_seconds() - w0);
        ++*n;
    }
    return 0;
}

static int run_script(viewer *v, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "geo-view: %s: cannot open script\n", path);
        return CLI_EXIT_IO;
    }
    char line[4096];
    int rc = 0;
    unsigned number = 0;
    while (!rc && fgets(line, sizeof line, f)) {
        number++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        char cmd[32], arg[4000];
        double a[4];
        int n = sscanf(line, "%31s", cmd);
        if (n < 1)
            continue;
        glfwPollEvents();
        poll_watch(v);
        if (strcmp(cmd, "view") == 0 && sscanf(line, "%*s %31s", arg) == 1) {
            geo_render_view view;
            if (geo_render_view_from_name(arg, &view)) {
                fprintf(stderr, "geo-view: %s:%u: %s\n", path, number, geo_last_error());
                rc = CLI_EXIT_USAGE;
            } else {
                set_view(v, view);
            }
        } else if (strcmp(cmd, "key") == 0 && sscanf(line, "%*s %31s", arg) == 1 && key_from_name(arg) >= 0) {
            key(v, key_from_name(arg), 0);
        } else if (strcmp(cmd, "drag") == 0 && sscanf(line, "%*s %lf %lf %lf %lf", &a[0], &a[1], &a[2], &a[3]) == 4) {
            rotate_by_drag(v, a[0], a[1], a[2], a[3]);
        } else if (strcmp(cmd, "pan") == 0 && sscanf(line, "%*s %lf %lf", &a[0], &a[1]) == 2) {
            pan(v, a[0], a[1]);
        } else if (strcmp(cmd, "zoom") == 0 && sscanf(line, "%*s %lf", &a[0]) == 1 && a[0] > 0 && a[0] < 1e6) {
            zoom(v, (float)a[0]);
        } else if (strcmp(cmd, "press") == 0 && (n = sscanf(line, "%*s %lf %lf %31s", &a[0], &a[1], arg)) >= 2 &&
                   (n == 2 || button_from_name(arg) >= 0)) {
            mouse_button(v, n == 2 ? GLFW_MOUSE_BUTTON_LEFT : button_from_name(arg), true, a[0], a[1], 0);
        } else if (strcmp(cmd, "move") == 0 && sscanf(line, "%*s %lf %lf", &a[0], &a[1]) == 2) {
            mouse_move(v, a[0], a[1]);
        } else if (strcmp(cmd, "release") == 0 && sscanf(line, "%*s %lf %lf", &a[0], &a[1]) == 2) {
            mouse_move(v, a[0], a[1]);
            mouse_button(v, v->panning && !v->pressed_left ? GLFW_MOUSE_BUTTON_RIGHT : GLFW_MOUSE_BUTTON_LEFT, false,
                         a[0], a[1], 0);
        } else if (strcmp(cmd, "click") == 0 && sscanf(line, "%*s %lf %lf", &a[0], &a[1]) == 2) {
            mouse_button(v, GLFW_MOUSE_BUTTON_LEFT, true, a[0], a[1], 0);
            mouse_button(v, GLFW_MOUSE_BUTTON_LEFT, false, a[0], a[1], 0);
        } else if (strcmp(cmd, "lod") == 0 && sscanf(line, "%*s %lf", &a[0]) == 1 && a[0] >= 0 && a[0] <= 1) {
            set_level_fraction(v, a[0]);
            print_lod(v);
        } else if (strcmp(cmd, "stats") == 0) {
            print_stats(v);
        } else if (strcmp(cmd, "timing") == 0) {
            print_timing(v);
        } else if (strcmp(cmd, "simplified") == 0) {
            script_simplify(v);
        } else if (strcmp(cmd, "drop") == 0 && sscanf(line, "%*s %3999s", arg) == 1) {
            drop_file(v, arg);
        } else if (strcmp(cmd, "wait-reload") == 0 && sscanf(line, "%*s %lf", &a[0]) == 1 && a[0] >= 0 &&
                   a[0] <= 3600) {
            double deadline = geo_wall_seconds() + a[0];
            bool reloaded = false;
            while (!reloaded && geo_wall_seconds() < deadline) {
                struct timespec pause = {0, 50 * 1000 * 1000};
                nanosleep(&pause, NULL);
                glfwPollEvents();
                reloaded = poll_watch(v);
            }
            if (!reloaded) {
                fprintf(stderr, "geo-view: %s:%u: no reload within %g s%s\n", path, number, a[0],
                        v->watch ? "" : " (not in --watch mode)");
                rc = CLI_EXIT_DATA;
            }
        } else if (strcmp(cmd, "screenshot") == 0 && sscanf(line, "%*s %3999s", arg) == 1) {
            rc = screenshot(v, arg);
        } else {
            fprintf(stderr, "geo-view: %s:%u: cannot parse '%s'\n", path, number, cmd);
            rc = CLI_EXIT_USAGE;
        }
        if (!rc)
            rc = script_frame(v);
    }
    fclose(f);
    return rc;
}

/* ---- main ----------------------------------------------------------------- */

static void interactive_loop(viewer *v)
{
    glfwSetKeyCallback(v->window, on_key);
    glfwSetMouseButtonCallback(v->window, on_button);
    glfwSetCursorPosCallback(v->window, on_cursor);
    glfwSetScrollCallback(v->window, on_scroll);
    glfwSetDropCallback(v->window, on_drop);
    double last_watch = 0.0;
    while (!glfwWindowShouldClose(v->window)) {
        if (v->spinning) {
            /* Turntable spin: a quarter turn every two seconds about the world's up axis. */
            double t = geo_wall_seconds();
            rotate_camera(v, (float)(-(t - v->spin_clock) * 0.25 * 3.14159265), geo_v3(0, 1, 0));
            v->spin_clock = t;
            update_camera(v);
        }
        if (draw(v))
            return;
        glfwSwapBuffers(v->window);
        bool moving = camera_moving(v);
        if (v->spinning || (moving && v->show_stats))
            glfwPollEvents();
        else if (moving || v->watch || v->job)
            glfwWaitEventsTimeout(moving ? 0.05 : 0.25); /* a reduced mesh in the making is looked for too */
        else
            glfwWaitEvents();
        if (v->watch && geo_wall_seconds() - last_watch >= 0.25) {
            last_watch = geo_wall_seconds();
            poll_watch(v);
        }
    }
}

static void on_glfw_error(int code, const char *text)
{
    (void)code;
    fprintf(stderr, "geo-view: %s\n", text);
}

int main(int argc, char **argv)
{
    enum { O_WATCH = 256, O_REDUCE, O_SAMPLES, O_TEXTURE, O_CREASE };
    static const struct option longopts[] = {{"size", required_argument, 0, 's'},
                                             {"view", required_argument, 0, 'v'},
                                             {"script", required_argument, 0, 'S'},
                                             {"watch", no_argument, 0, O_WATCH},
                                             {"reduce-above", required_argument, 0, O_REDUCE},
                                             {"samples", required_argument, 0, O_SAMPLES},
                                             {"texture", required_argument, 0, O_TEXTURE},
                                             {"crease", required_argument, 0, O_CREASE},
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    int width = 800, height = 600, c;
    const char *script = NULL;
    bool watch = false;
    unsigned long long reduce_above = DEFAULT_REDUCE_ABOVE;
    long samples = -1;
    const char *texture = NULL;
    float crease = 40.0f; /* geo render's default */
    geo_render_view initial = GEO_VIEW_ISO;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (c) {
        case 's':
            if (sscanf(optarg, "%dx%d", &width, &height) != 2 || width < 1 || height < 1 || width > 16384 ||
                height > 16384) {
                fprintf(stderr, "geo-view: --size wants WxH\n");
                return CLI_EXIT_USAGE;
            }
            break;
        case 'v':
            if (geo_render_view_from_name(optarg, &initial)) {
                fprintf(stderr, "geo-view: --view: %s\n", geo_last_error());
                return CLI_EXIT_USAGE;
            }
            break;
        case 'S': script = optarg; break;
        case O_WATCH: watch = true; break;
        case O_REDUCE: {
            char *end;
            reduce_above = strtoull(optarg, &end, 10);
            if (end == optarg || *end || optarg[0] == '-') {
                fprintf(stderr, "geo-view: --reduce-above wants a triangle count\n");
                return CLI_EXIT_USAGE;
            }
            break;
        }
        case O_SAMPLES: {
            char *end;
            samples = strtol(optarg, &end, 10);
            if (end == optarg || *end || samples < 0 || samples > 64) {
                fprintf(stderr, "geo-view: --samples wants 0..64\n");
                return CLI_EXIT_USAGE;
            }
            break;
        }
        case O_TEXTURE: texture = optarg; break;
        case O_CREASE: {
            char *end;
            crease = strtof(optarg, &end);
            if (end == optarg || *end || !(crease >= 0.0f && crease <= 180.0f)) {
                fprintf(stderr, "geo-view: --crease wants degrees 0..180\n");
                return CLI_EXIT_USAGE;
            }
            break;
        }
        case 'h': usage(stdout); return 0;
        default: fprintf(stderr, "geo-view: see --help\n"); return CLI_EXIT_USAGE;
        }
    }
    if (optind + 1 != argc) {
        fprintf(stderr, "geo-view: expected one mesh file (see --help)\n");
        return CLI_EXIT_USAGE;
    }
    /* The file is read before a window opens, so bad input fails the same
     * way with or without a display. */
    model_file first;
    geo_status s = read_model(argv[optind], texture, &first);
    if (s) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        return cli_exit_code(s);
    }
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
        drop_model(&first);
        fprintf(stderr, "geo-view: no display (use geo render for headless images)\n");
        return CLI_EXIT_UNSUPPORTED;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    /* Not forward-compatible: such a context refuses lines wider than one
     * pixel, and the supersampled still frame draws the normals two wide. */
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_FALSE);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    glfwWindowHint(GLFW_RESIZABLE, script ? GLFW_FALSE : GLFW_TRUE);
    /* Antialiasing is the offscreen still frame's; moving frames go to the window at one sample. */
    glfwWindowHint(GLFW_SAMPLES, 0);
    viewer v;
    memset(&v, 0, sizeof v);
    v.scripted = script != NULL;
    v.watch = watch;
    v.reduce_above = reduce_above;
    v.texture = texture;
    v.crease = crease;
    /* Scripted screenshots match geo render --samples 0 unless asked otherwise. */
    v.samples = samples >= 0 ? (unsigned)samples : script ? 0u : (unsigned)DEFAULT_SAMPLES;
    if (script && !(v.times = calloc(1, sizeof *v.times))) {
        drop_model(&first);
        glfwTerminate();
        fprintf(stderr, "geo-view: out of memory\n");
        return CLI_EXIT_DATA;
    }
    v.show_stats = !script;
    v.wheel_clock = -1e9;
    v.window = glfwCreateWindow(width, height, "geo-view", NULL, NULL);
    if (!v.window) {
        drop_model(&first);
        free(v.times);
        glfwTerminate();
        fprintf(stderr, "geo-view: cannot open an OpenGL 3.3 core window\n");
        return CLI_EXIT_UNSUPPORTED;
    }
    glfwMakeContextCurrent(v.window);
    glfwSetWindowUserPointer(v.window, &v);
    const char *missing = NULL;
    int rc = 0;
    v.options = geo_render_options_default();
    bool loaded = geo_gl_load(&v.gl, glfw_proc, NULL, &missing);
    if (loaded) {
        const GLubyte *name = v.gl.GetString(GL_RENDERER);
        const char *renderer = name ? (const char *)name : "";
        v.software = strstr(renderer, "llvmpipe") || strstr(renderer, "softpipe") || strstr(renderer, "swrast");
    }
    if (!loaded) {
        fprintf(stderr, "geo-view: no %s in the GL library\n", missing);
        rc = CLI_EXIT_UNSUPPORTED;
        drop_model(&first);
    } else if ((s = geo_renderer_create(&v.gl, &v.renderer)) || (s = geo_overlay_create(&v.gl, &v.overlay))) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        rc = CLI_EXIT_UNSUPPORTED;
        drop_model(&first);
    } else if ((s = install_model(&v, argv[optind], &first, false, initial))) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        rc = cli_exit_code(s);
    }

    if (!rc) {
        glfwSwapInterval(script ? 0 : 1);
        if (script)
            rc = run_script(&v, script);
        else
            interactive_loop(&v);
    }
    reduce_abandon(&v);
    if (loaded)
        scene_target_release(&v);
    geo_pick_destroy(v.pick);
    geo_overlay_destroy(v.overlay);
    geo_renderer_destroy(v.reduced_renderer);
    geo_render_materials_free(&v.materials);
    geo_renderer_destroy(v.renderer);
    glfwDestroyWindow(v.window);
    glfwTerminate();
    geo_mesh_destroy(v.mesh);
    geo_progressive_destroy(v.pm);
    free(v.path);
    free(v.times);
    return rc;
}
