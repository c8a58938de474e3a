/* Headless GL contexts: EGL on Mesa's surfaceless platform first, OSMesa as
 * the fallback. Both libraries are opened with dlopen at run time, so `geo`
 * starts (and reports a clean "unsupported") on machines without them, and
 * no GL library is ever linked into the executable (see gl.h). */
#define _POSIX_C_SOURCE 200809L
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/core.h"
#include "gl.h"
#include "render.h"

/* The part of GL/osmesa.h used here, declared locally because that header
 * pulls in the compatibility-profile GL/gl.h, which clashes with
 * GL/glcorearb.h; the values are OSMesa's ABI. */
typedef struct osmesa_context *OSMesaContext;
typedef void (*OSMESAproc)(void);
#define OSMESA_RGBA GL_RGBA
#define OSMESA_FORMAT 0x22
#define OSMESA_DEPTH_BITS 0x30
#define OSMESA_PROFILE 0x33
#define OSMESA_CORE_PROFILE 0x34
#define OSMESA_CONTEXT_MAJOR_VERSION 0x36
#define OSMESA_CONTEXT_MINOR_VERSION 0x37

struct geo_render_context {
    geo_render_backend backend;
    geo_gl gl;
    uint32_t width, height, samples, scale; /* scale: framebuffer pixels per image pixel (supersampling) */
    GLuint fbo, resolve_fbo, color, depth, resolve_color;
    char renderer[256];
    /* EGL */
    void *egl_lib;
    EGLDisplay egl_display;
    EGLContext egl_context;
    EGLSurface egl_surface;
    PFNEGLGETPROCADDRESSPROC egl_get_proc;
    PFNEGLMAKECURRENTPROC egl_make_current;
    PFNEGLDESTROYCONTEXTPROC egl_destroy_context;
    PFNEGLDESTROYSURFACEPROC egl_destroy_surface;
    /* OSMesa */
    void *osmesa_lib;
    OSMesaContext osmesa_context;
    unsigned char osmesa_buffer[16 * 16 * 4];
    OSMESAproc (*osmesa_get_proc)(const char *);
    GLboolean (*osmesa_make_current)(OSMesaContext, void *, GLenum, GLsizei, GLsizei);
    void (*osmesa_destroy)(OSMesaContext);
};

/* dlsym returns an object pointer; ISO C has no conversion to a function
 * pointer, but POSIX guarantees the representation is the same. */
static geo_gl_proc symbol(void *lib, const char *name)
{
    void *p = dlsym(lib, name);
    geo_gl_proc f = NULL;
    if (p)
        memcpy(&f, &p, sizeof f);
    return f;
}

static void *open_library(const char *env, const char *fallback, char *why, size_t size)
{
    const char *name = getenv(env);
    if (!name || !*name)
        name = fallback;
    void *lib = dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        const char *e = dlerror();
        snprintf(why, size, "cannot open %s (%s)", name, e ? e : "unknown error");
    }
    return lib;
}

/* ---- EGL ------------------------------------------------------------------ */

static geo_gl_proc egl_proc(void *user, const char *name)
{
    geo_render_context *c = user;
    return (geo_gl_proc)c->egl_get_proc(name);
}

#define EGL_SYM(type, var, name)                                                  \
    type var;                                                                   \
    {                                                                           \
        geo_gl_proc f_ = symbol(c->egl_lib, name);                              \
        if (!f_) {                                                              \
            snprintf(why, size, "%s missing from the EGL library", name);        \
            return false;                                                       \
        }                                                                       \
        var = (type)f_;                                                         \
    }

static bool start_egl(geo_render_context *c, char *why, size_t size)
{
    c->egl_lib = open_library("GEO_RENDER_LIBEGL", "libEGL.so.1", why, size);
    if (!c->egl_lib)
        return false;
    EGL_SYM(PFNEGLGETPROCADDRESSPROC, get_proc, "eglGetProcAddress")
    EGL_SYM(PFNEGLQUERYSTRINGPROC, query_string, "eglQueryString")
    EGL_SYM(PFNEGLINITIALIZEPROC, initialize, "eglInitialize")
    EGL_SYM(PFNEGLBINDAPIPROC, bind_api, "eglBindAPI")
    EGL_SYM(PFNEGLCHOOSECONFIGPROC, choose_config, "eglChooseConfig")
    EGL_SYM(PFNEGLCREATECONTEXTPROC, create_context, "eglCreateContext")
    EGL_SYM(PFNEGLCREATEPBUFFERSURFACEPROC, create_pbuffer, "eglCreatePbufferSurface")
    EGL_SYM(PFNEGLMAKECURRENTPROC, make_current, "eglMakeCurrent")
    EGL_SYM(PFNEGLDESTROYCONTEXTPROC, destroy_context, "eglDestroyContext")
    EGL_SYM(PFNEGLDESTROYSURFACEPROC, destroy_surface, "eglDestroySurface")
    c->egl_get_proc = get_proc;
    c->egl_make_current = make_current;
    c->egl_destroy_context = destroy_context;
    c->egl_destroy_surface = destroy_surface;

    const char *client_ext = query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client_ext || !strstr(client_ext, "EGL_MESA_platform_surfaceless")) {
        snprintf(why, size, "EGL_MESA_platform_surfaceless is not available");
        return false;
    }
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)get_proc("eglGetPlatformDisplayEXT");
    if (!get_platform_display) {
        snprintf(why, size, "eglGetPlatformDisplayEXT is not available");
        return false;
    }
    c->egl_display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    EGLint major = 0, minor = 0;
    if (c->egl_display == EGL_NO_DISPLAY || !initialize(c->egl_display, &major, &minor)) {
        c->egl_display = EGL_NO_DISPLAY;
        snprintf(why, size, "the surfaceless EGL display does not initialise");
        return false;
    }
    if (!bind_api(EGL_OPENGL_API)) {
        snprintf(why, size, "EGL has no desktop OpenGL");
        return false;
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                     EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig config;
    EGLint configs = 0;
    if (!choose_config(c->egl_display, config_attribs, &config, 1, &configs) || configs < 1) {
        snprintf(why, size, "no EGL config with OpenGL and pbuffers");
        return false;
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    c->egl_context = create_context(c->egl_display, config, EGL_NO_CONTEXT, context_attribs);
    if (c->egl_context == EGL_NO_CONTEXT) {
        snprintf(why, size, "cannot create an OpenGL 3.3 core context");
        return false;
    }
    /* We draw into our own framebuffer object, so no surface is needed
     * where EGL_KHR_surfaceless_context exists; otherwise a 1x1 pbuffer. */
    c->egl_surface = EGL_NO_SURFACE;
    if (!make_current(c->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, c->egl_context)) {
        const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        c->egl_surface = create_pbuffer(c->egl_display, config, pbuffer_attribs);
        if (c->egl_surface == EGL_NO_SURFACE ||
            !make_current(c->egl_display, c->egl_surface, c->egl_surface, c->egl_context)) {
            snprintf(why, size, "cannot make the EGL context current");
            return false;
        }
    }
    return true;
}

static void stop_egl(geo_render_context *c)
{
    if (c->egl_display != EGL_NO_DISPLAY && c->egl_make_current) {
        c->egl_make_current(c->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (c->egl_surface != EGL_NO_SURFACE)
            c->egl_destroy_surface(c->egl_display, c->egl_surface);
        if (c->egl_context != EGL_NO_CONTEXT)
            c->egl_destroy_context(c->egl_display, c->egl_context);
        /* eglTerminate would unload the DRI driver while Mesa still holds
         * allocations from it; the display lives until exit instead. */
    }
    c->egl_display = EGL_NO_DISPLAY;
    c->egl_context = EGL_NO_CONTEXT;
    c->egl_surface = EGL_NO_SURFACE;
    /* The libraries stay loaded: Mesa registers exit handlers (LLVM's among
     * them) that would run into unmapped code after dlclose. */
}

/* ---- OSMesa --------------------------------------------------------------- */

static geo_gl_proc osmesa_proc(void *user, const char *name)
{
    geo_render_context *c = user;
    return (geo_gl_proc)c->osmesa_get_proc(name);
}

static bool start_osmesa(geo_render_context *c, char *why, size_t size)
{
    c->osmesa_lib = open_library("GEO_RENDER_LIBOSMESA", "libOSMesa.so.8", why, size);
    if (!c->osmesa_lib)
        return false;
    typedef OSMesaContext (*create_fn)(const int *, OSMesaContext);
    typedef GLboolean (*make_current_fn)(OSMesaContext, void *, GLenum, GLsizei, GLsizei);
    typedef OSMESAproc (*get_proc_fn)(const char *);
    typedef void (*destroy_fn)(OSMesaContext);
    geo_gl_proc create = symbol(c->osmesa_lib, "OSMesaCreateContextAttribs");
    geo_gl_proc make_current = symbol(c->osmesa_lib, "OSMesaMakeCurrent");
    geo_gl_proc get_proc = symbol(c->osmesa_lib, "OSMesaGetProcAddress");
    geo_gl_proc destroy = symbol(c->osmesa_lib, "OSMesaDestroyContext");
    if (!create || !make_current || !get_proc || !destroy) {
        snprintf(why, size, "the OSMesa library lacks OSMesaCreateContextAttribs");
        return false;
    }
    c->osmesa_get_proc = (get_proc_fn)get_proc;
    c->osmesa_destroy = (destroy_fn)destroy;
    c->osmesa_make_current = (make_current_fn)make_current;
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    c->osmesa_context = ((create_fn)create)(attribs, NULL);
    if (!c->osmesa_context) {
        snprintf(why, size, "cannot create an OpenGL 3.3 core context");
        return false;
    }
    /* A token buffer: drawing goes to our framebuffer object. */
    if (!((make_current_fn)make_current)(c->osmesa_context, c->osmesa_buffer, GL_UNSIGNED_BYTE, 16, 16)) {
        snprintf(why, size, "cannot make the OSMesa context current");
        return false;
    }
    return true;
}

static void stop_osmesa(geo_render_context *c)
{
    if (c->osmesa_context)
        c->osmesa_destroy(c->osmesa_context);
    c->osmesa_context = NULL;
}

/* ---- framebuffer ---------------------------------------------------------- */

/* llvmpipe and softpipe: CPU rasterisers, where multisampling costs more
 * per triangle than shading four times the pixels (llvmpipe evaluates
 * every edge function per sample for every triangle, and has 4x only). */
static bool software_renderer(const char *name)
{
    return strstr(name, "llvmpipe") || strstr(name, "softpipe") || strstr(name, "swrast");
}

static bool make_framebuffer(geo_render_context *c, char *why, size_t size)
{
    geo_gl *gl = &c->gl;
    GLint max_samples = 0, max_size = 0;
    gl->GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    gl->GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    /* Antialiasing on a software rasteriser is 2x2 supersampling: the same
     * four samples per pixel and box filter as a 4x MSAA resolve, with each
     * sample shaded, for 20-40% less CPU than llvmpipe's MSAA on big meshes. */
    c->scale = 1;
    if (c->samples >= 2 && software_renderer(c->renderer) && (uint64_t)c->width * 2 <= (uint64_t)max_size &&
        (uint64_t)c->height * 2 <= (uint64_t)max_size) {
        c->scale = 2;
        c->samples = 0;
    }
    gl->pixel_scale = c->scale;
    if (c->samples > (uint32_t)max_samples)
        c->samples = (uint32_t)max_samples;
    if (c->samples < 2)
        c->samples = 0;
    GLsizei w = (GLsizei)(c->width * c->scale), h = (GLsizei)(c->height * c->scale), s = (GLsizei)c->samples;
    gl->GenFramebuffers(1, &c->fbo);
    gl->GenRenderbuffers(1, &c->color);
    gl->GenRenderbuffers(1, &c->depth);
    gl->BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    gl->BindRenderbuffer(GL_RENDERBUFFER, c->color);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA8, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c->color);
    gl->BindRenderbuffer(GL_RENDERBUFFER, c->depth);
    gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT24, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, c->depth);
    if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(why, size, "offscreen framebuffer %ux%u incomplete", c->width, c->height);
        return false;
    }
    if (c->samples) {
        gl->GenFramebuffers(1, &c->resolve_fbo);
        gl->GenRenderbuffers(1, &c->resolve_color);
        gl->BindFramebuffer(GL_FRAMEBUFFER, c->resolve_fbo);
        gl->BindRenderbuffer(GL_RENDERBUFFER, c->resolve_color);
        gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c->resolve_color);
        if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            snprintf(why, size, "resolve framebuffer incomplete");
            return false;
        }
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    if (gl->GetError() != GL_NO_ERROR) {
        snprintf(why, size, "cannot allocate a %ux%u framebuffer", c->width, c->height);
        return false;
    }
    return true;
}

/* ---- context ---------------------------------------------------------------- */

static const char *const backend_names[] = {"auto", "egl", "osmesa"};

const char *geo_render_backend_name(geo_render_backend backend)
{
    return (unsigned)backend < 3 ? backend_names[backend] : "?";
}

geo_status geo_render_backend_from_name(const char *name, geo_render_backend *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(backend_names, GEO_COUNT_OF(backend_names), "backend", name, &value);
    if (!s)
        *out = (geo_render_backend)value;
    return s;
}

static bool start(geo_render_context *c, geo_render_backend backend, char *why, size_t size)
{
    bool ok = backend == GEO_RENDER_BACKEND_EGL ? start_egl(c, why, size) : start_osmesa(c, why, size);
    const char *missing = NULL;
    if (ok && !geo_gl_load(&c->gl, backend == GEO_RENDER_BACKEND_EGL ? egl_proc : osmesa_proc, c, &missing)) {
        snprintf(why, size, "no %s in the GL library", missing);
        ok = false;
    }
    if (ok) {
        const GLubyte *name = c->gl.GetString(GL_RENDERER);
        snprintf(c->renderer, sizeof c->renderer, "%s", name ? (const char *)name : "unknown");
        ok = make_framebuffer(c, why, size);
    }
    if (ok) {
        c->backend = backend;
        return true;
    }
    if (backend == GEO_RENDER_BACKEND_EGL)
        stop_egl(c);
    else
        stop_osmesa(c);
    memset(&c->gl, 0, sizeof c->gl);
    c->fbo = c->resolve_fbo = c->color = c->depth = c->resolve_color = 0;
    return false;
}

uint64_t geo_render_framebuffer_bytes(uint32_t width, uint32_t height, uint32_t samples)
{
    /* Colour and depth, 4 bytes each per sample, plus the resolve and read-back copies. */
    return (uint64_t)width * height * 8u * (samples > 1 ? samples : 1u) + (uint64_t)width * height * 11u;
}

geo_status geo_render_context_create(geo_render_backend backend, uint32_t width, uint32_t height, uint32_t samples,
                                     uint64_t memory_limit, geo_render_context **out)
{
    *out = NULL;
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "image size %ux%u outside 1..16384", width, height);
    if (geo_check_memory(geo_render_framebuffer_bytes(width, height, samples), memory_limit,
                         "a %ux%u image with %u samples needs a framebuffer", width, height, samples))
        return GEO_ERR_LIMIT;
    if ((unsigned)backend > GEO_RENDER_BACKEND_OSMESA)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "unknown render backend %d", (int)backend);
    geo_render_context *c = calloc(1, sizeof *c);
    if (!c)
        return geo_fail_oom();
    c->width = width;
    c->height = height;
    c->egl_display = EGL_NO_DISPLAY;
    char egl_why[256] = "", osmesa_why[256] = "";
    bool ok = false;
    if (backend != GEO_RENDER_BACKEND_OSMESA) {
        c->samples = samples;
        ok = start(c, GEO_RENDER_BACKEND_EGL, egl_why, sizeof egl_why);
    }
    if (!ok && backend != GEO_RENDER_BACKEND_EGL) {
        c->samples = samples;
        ok = start(c, GEO_RENDER_BACKEND_OSMESA, osmesa_why, sizeof osmesa_why);
    }
    if (!ok) {
        free(c);
        if (backend == GEO_RENDER_BACKEND_EGL)
            return geo_fail(GEO_ERR_UNSUPPORTED, "no GL backend could start: EGL: %s", egl_why);
        if (backend == GEO_RENDER_BACKEND_OSMESA)
            return geo_fail(GEO_ERR_UNSUPPORTED, "no GL backend could start: OSMesa: %s", osmesa_why);
        return geo_fail(GEO_ERR_UNSUPPORTED, "no GL backend could start: EGL: %s; OSMesa: %s", egl_why,
                        osmesa_why);
    }
    *out = c;
    return GEO_OK;
}

/* Several contexts may live in one process: each call makes its own current. */
static void make_current(geo_render_context *c)
{
    if (c->backend == GEO_RENDER_BACKEND_EGL)
        c->egl_make_current(c->egl_display, c->egl_surface, c->egl_surface, c->egl_context);
    else
        c->osmesa_make_current(c->osmesa_context, c->osmesa_buffer, GL_UNSIGNED_BYTE, 16, 16);
}

void geo_render_context_destroy(geo_render_context *c)
{
    if (!c)
        return;
    const geo_gl *gl = &c->gl;
    if (gl->DeleteFramebuffers) {
        make_current(c);
        gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
        GLuint fbos[2] = {c->fbo, c->resolve_fbo}, rbos[3] = {c->color, c->depth, c->resolve_color};
        gl->DeleteFramebuffers(2, fbos);
        gl->DeleteRenderbuffers(3, rbos);
    }
    if (c->backend == GEO_RENDER_BACKEND_EGL)
        stop_egl(c);
    else
        stop_osmesa(c);
    free(c);
}

geo_render_backend geo_render_context_backend(const geo_render_context *c) { return c->backend; }
const char *geo_render_context_renderer(const geo_render_context *c) { return c->renderer; }
const geo_gl *geo_render_context_gl(const geo_render_context *c) { return &c->gl; }

void geo_render_context_bind(geo_render_context *c)
{
    make_current(c);
    c->gl.BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    c->gl.Viewport(0, 0, (GLsizei)(c->width * c->scale), (GLsizei)(c->height * c->scale));
}

/* 2x2 box filter, rounded: what a 4x MSAA resolve does with its samples. */
static geo_status downsample(const geo_image *big, uint32_t width, uint32_t height, geo_image **out)
{
    geo_status s = geo_image_create(NULL, width, height, 3, GEO_PIXEL_U8, 0, out);
    if (s)
        return s;
    for (uint32_t y = 0; y < height; y++) {
        const unsigned char *a = geo_image_row(big, 2 * y), *b = geo_image_row(big, 2 * y + 1);
        unsigned char *d = geo_image_row(*out, y);
        for (uint32_t x = 0; x < 3 * width; x += 3)
            for (int k = 0; k < 3; k++)
                d[x + k] = (unsigned char)((a[2 * x + k] + a[2 * x + 3 + k] + b[2 * x + k] + b[2 * x + 3 + k] + 2) / 4);
    }
    return GEO_OK;
}

geo_status geo_render_context_read(geo_render_context *c, geo_image **out)
{
    *out = NULL;
    make_current(c);
    const geo_gl *gl = &c->gl;
    GLsizei w = (GLsizei)c->width, h = (GLsizei)c->height;
    if (c->samples) {
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, c->fbo);
        gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, c->resolve_fbo);
        gl->BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, c->resolve_fbo);
    } else {
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, c->fbo);
    }
    geo_status s;
    if (c->scale > 1) {
        geo_image *big;
        s = geo_gl_read_image(gl, c->width * c->scale, c->height * c->scale, &big);
        if (!s) {
            s = downsample(big, c->width, c->height, out);
            geo_image_destroy(big);
        }
    } else {
        s = geo_gl_read_image(gl, c->width, c->height, out);
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    return s;
}


#if defined(__SANITIZE_ADDRESS__)
/* OSMesa never frees the framebuffer it attaches in OSMesaMakeCurrent, even
 * after OSMesaDestroyContext; that is Mesa's leak, not ours. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
#endif
