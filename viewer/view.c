/* geo-view FILE: interactive viewer (GLFW, OpenGL 3.3 core, double
 * buffered as in §14.1) on the shared renderer. Trackball rotation (§6.10),
 * pan, zoom, standard views and shading toggles; `--script FILE` replays
 * commands and takes screenshots, so tests can drive it under Xvfb. */
#define _POSIX_C_SOURCE 200809L
/* Our own GL 3.3 core declarations (gl.h), not the compatibility GL/gl.h. */
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <getopt.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#include "geo/vecmath.h"
#include "gl.h"
#include "render.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo-view FILE [--size WxH] [--view V] [--script FILE]\n\n"
            "Mouse: left drag rotates (virtual trackball), right or middle drag pans,\n"
            "       wheel zooms.\n"
            "Keys:  1 front  2 back  3 left  4 right  5 top  6 bottom  0 iso  (standard views)\n"
            "       F flat/smooth shading   W wireframe   N normals   U UV checker   C culling\n"
            "       R reset view   P screenshot (geo-view-NNN.png)   Q / Esc quit\n\n"
            "--script FILE runs one command a line, then exits:\n"
            "       view NAME | key K | drag X0 Y0 X1 Y1 | pan DX DY | zoom FACTOR |\n"
            "       screenshot PATH   (coordinates in window pixels; # starts a comment)\n"
            "Exit codes: 0 ok, 1 bad data, 2 usage, 3 I/O, 4 no display or GL 3.3.\n");
}

typedef struct viewer {
    GLFWwindow *window;
    geo_gl gl;
    geo_renderer *renderer;
    geo_render_options options;
    /* Orbit camera: orientation (columns right, up, back), distance, target. */
    geo_vec3 axis[3];
    float distance;
    geo_vec3 target;
    float center[3], radius;
    bool dragging, panning;
    double last_x, last_y;
    int screenshots;
} viewer;

static geo_gl_proc glfw_proc(void *user, const char *name)
{
    (void)user;
    return (geo_gl_proc)glfwGetProcAddress(name);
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
    int w, h;
    glfwGetFramebufferSize(v->window, &w, &h);
    float half = 0.5f * 35.0f * 3.14159265f / 180.0f, aspect = (float)w / (float)(h ? h : 1);
    if (aspect < 1.0f)
        half = atanf(tanf(half) * aspect);
    v->distance = v->radius / sinf(half) * 1.02f;
    /* Until the camera moves, draw exactly what `geo render --view` draws. */
    v->options.use_camera = false;
    v->options.view = view;
}

static void update_camera(viewer *v)
{
    geo_vec3 eye = geo_v3_add(v->target, geo_v3_scale(v->axis[2], v->distance));
    geo_v3_store(eye, v->options.eye);
    geo_v3_store(v->target, v->options.target);
    geo_v3_store(v->axis[1], v->options.up);
    v->options.use_camera = true;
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

static void rotate_by_drag(viewer *v, double x0, double y0, double x1, double y1)
{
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
    geo_mat4 r = geo_m4_rotate(-angle, axis.x, axis.y, axis.z);
    for (int k = 0; k < 3; k++)
        v->axis[k] = geo_v3_normalize(geo_m4_transform_direction(r, v->axis[k]));
    v->axis[0] = geo_v3_normalize(geo_v3_cross(v->axis[1], v->axis[2])); /* keep it orthonormal */
    v->axis[1] = geo_v3_cross(v->axis[2], v->axis[0]);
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
    update_camera(v);
}

static int screenshot(viewer *v, const char *path);

static void key(viewer *v, int k)
{
    switch (k) {
    case GLFW_KEY_1: set_view(v, GEO_VIEW_FRONT); break;
    case GLFW_KEY_2: set_view(v, GEO_VIEW_BACK); break;
    case GLFW_KEY_3: set_view(v, GEO_VIEW_LEFT); break;
    case GLFW_KEY_4: set_view(v, GEO_VIEW_RIGHT); break;
    case GLFW_KEY_5: set_view(v, GEO_VIEW_TOP); break;
    case GLFW_KEY_6: set_view(v, GEO_VIEW_BOTTOM); break;
    case GLFW_KEY_0: case GLFW_KEY_R: set_view(v, GEO_VIEW_ISO); break;
    case GLFW_KEY_F:
        v->options.shading = v->options.shading == GEO_SHADING_FLAT ? GEO_SHADING_SMOOTH : GEO_SHADING_FLAT;
        break;
    case GLFW_KEY_W: v->options.wireframe = !v->options.wireframe; break;
    case GLFW_KEY_N: v->options.normals = !v->options.normals; break;
    case GLFW_KEY_U: v->options.uv_checker = !v->options.uv_checker; break;
    case GLFW_KEY_C: v->options.no_cull = !v->options.no_cull; break;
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
}

static int draw(viewer *v)
{
    int w, h;
    glfwGetFramebufferSize(v->window, &w, &h);
    if (w < 1 || h < 1)
        return 0;
    v->gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    geo_status s = geo_renderer_draw(v->renderer, &v->options, (uint32_t)w, (uint32_t)h);
    if (s) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        return 4;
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
        return s == GEO_ERR_IO ? 3 : 4;
    }
    return 0;
}

static void on_key(GLFWwindow *window, int k, int scancode, int action, int mods)
{
    (void)scancode;
    (void)mods;
    if (action == GLFW_PRESS)
        key(glfwGetWindowUserPointer(window), k);
}

static void on_button(GLFWwindow *window, int button, int action, int mods)
{
    (void)mods;
    viewer *v = glfwGetWindowUserPointer(window);
    glfwGetCursorPos(window, &v->last_x, &v->last_y);
    bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT)
        v->dragging = down;
    else
        v->panning = down;
}

static void on_cursor(GLFWwindow *window, double x, double y)
{
    viewer *v = glfwGetWindowUserPointer(window);
    if (v->dragging)
        rotate_by_drag(v, v->last_x, v->last_y, x, y);
    else if (v->panning)
        pan(v, x - v->last_x, y - v->last_y);
    v->last_x = x;
    v->last_y = y;
}

static void on_scroll(GLFWwindow *window, double dx, double dy)
{
    (void)dx;
    zoom(glfwGetWindowUserPointer(window), powf(1.1f, (float)dy));
}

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
    }
    return -1;
}

static int run_script(viewer *v, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "geo-view: %s: cannot open script\n", path);
        return 3;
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
        if (strcmp(cmd, "view") == 0 && sscanf(line, "%*s %31s", arg) == 1) {
            geo_render_view view;
            if (!geo_render_view_from_name(arg, &view)) {
                fprintf(stderr, "geo-view: %s:%u: unknown view '%s'\n", path, number, arg);
                rc = 2;
            } else {
                set_view(v, view);
            }
        } else if (strcmp(cmd, "key") == 0 && sscanf(line, "%*s %31s", arg) == 1 && key_from_name(arg) >= 0) {
            key(v, key_from_name(arg));
        } else if (strcmp(cmd, "drag") == 0 && sscanf(line, "%*s %lf %lf %lf %lf", &a[0], &a[1], &a[2], &a[3]) == 4) {
            rotate_by_drag(v, a[0], a[1], a[2], a[3]);
        } else if (strcmp(cmd, "pan") == 0 && sscanf(line, "%*s %lf %lf", &a[0], &a[1]) == 2) {
            pan(v, a[0], a[1]);
        } else if (strcmp(cmd, "zoom") == 0 && sscanf(line, "%*s %lf", &a[0]) == 1 && a[0] > 0 && a[0] < 1e6) {
            zoom(v, (float)a[0]);
        } else if (strcmp(cmd, "screenshot") == 0 && sscanf(line, "%*s %3999s", arg) == 1) {
            rc = screenshot(v, arg);
        } else {
            fprintf(stderr, "geo-view: %s:%u: cannot parse '%s'\n", path, number, cmd);
            rc = 2;
        }
        if (!rc && (rc = draw(v)) == 0)
            glfwSwapBuffers(v->window);
    }
    fclose(f);
    return rc;
}

static void on_glfw_error(int code, const char *text)
{
    (void)code;
    fprintf(stderr, "geo-view: %s\n", text);
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {{"size", required_argument, 0, 's'},
                                             {"view", required_argument, 0, 'v'},
                                             {"script", required_argument, 0, 'S'},
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    int width = 800, height = 600, c;
    const char *script = NULL;
    geo_render_view initial = GEO_VIEW_ISO;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (c) {
        case 's':
            if (sscanf(optarg, "%dx%d", &width, &height) != 2 || width < 1 || height < 1 || width > 16384 ||
                height > 16384) {
                fprintf(stderr, "geo-view: --size wants WxH\n");
                return 2;
            }
            break;
        case 'v':
            if (!geo_render_view_from_name(optarg, &initial)) {
                fprintf(stderr, "geo-view: unknown view '%s'\n", optarg);
                return 2;
            }
            break;
        case 'S': script = optarg; break;
        case 'h': usage(stdout); return 0;
        default: fprintf(stderr, "geo-view: see --help\n"); return 2;
        }
    }
    if (optind + 1 != argc) {
        fprintf(stderr, "geo-view: expected one mesh file (see --help)\n");
        return 2;
    }
    geo_mesh *mesh;
    geo_status s = geo_mesh_read(argv[optind], NULL, &mesh, NULL);
    if (s) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        return s == GEO_ERR_IO ? 3 : s == GEO_ERR_UNSUPPORTED ? 4 : 1;
    }
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
        geo_mesh_destroy(mesh);
        fprintf(stderr, "geo-view: no display (use geo render for headless images)\n");
        return 4;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    glfwWindowHint(GLFW_RESIZABLE, script ? GLFW_FALSE : GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, script ? 0 : 4); /* scripted screenshots match geo render --samples 0 */
    viewer v;
    memset(&v, 0, sizeof v);
    v.window = glfwCreateWindow(width, height, "geo-view", NULL, NULL);
    if (!v.window) {
        geo_mesh_destroy(mesh);
        glfwTerminate();
        fprintf(stderr, "geo-view: cannot open an OpenGL 3.3 core window\n");
        return 4;
    }
    glfwMakeContextCurrent(v.window);
    glfwSetWindowUserPointer(v.window, &v);
    const char *missing = NULL;
    int rc = 0;
    if (!geo_gl_load(&v.gl, glfw_proc, NULL, &missing)) {
        fprintf(stderr, "geo-view: no %s in the GL library\n", missing);
        rc = 4;
    } else if ((s = geo_renderer_create(&v.gl, &v.renderer)) || (s = geo_renderer_upload(v.renderer, mesh))) {
        fprintf(stderr, "geo-view: %s\n", geo_last_error());
        rc = s == GEO_ERR_INVALID_DATA ? 1 : 4;
    }
    if (!rc) {
        char title[512];
        snprintf(title, sizeof title, "geo-view %s (%u vertices, %llu triangles)", argv[optind], mesh->vertex_count,
                 (unsigned long long)geo_mesh_triangle_count(mesh));
        glfwSetWindowTitle(v.window, title);
        geo_renderer_bounds(v.renderer, v.center, &v.radius);
        v.options = geo_render_options_default();
        set_view(&v, initial);
        glfwSwapInterval(script ? 0 : 1);
        if (script) {
            rc = run_script(&v, script);
        } else {
            glfwSetKeyCallback(v.window, on_key);
            glfwSetMouseButtonCallback(v.window, on_button);
            glfwSetCursorPosCallback(v.window, on_cursor);
            glfwSetScrollCallback(v.window, on_scroll);
            while (!rc && !glfwWindowShouldClose(v.window)) {
                rc = draw(&v);
                glfwSwapBuffers(v.window);
                glfwWaitEvents();
            }
        }
    }
    geo_renderer_destroy(v.renderer);
    glfwDestroyWindow(v.window);
    glfwTerminate();
    geo_mesh_destroy(mesh);
    return rc;
}
