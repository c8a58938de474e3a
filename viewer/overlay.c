/* The overlay's geometry is rebuilt on the CPU each frame. §11.5 draws a
 * character as one rectangle textured from a pre-rendered character set;
 * here, as in the book's SimpleFont before it became a texture font (a
 * bitmap font defined in code, drawn with glBitmap), every inked font pixel
 * is drawn: each horizontal run of them is one small quad. No texture or
 * sampler state, text stays crisp at integer scales, and the whole overlay
 * is one vertex buffer and one draw call; a few thousand quads a frame are
 * negligible next to the scene. */
#include <stdlib.h>
#include <string.h>

#include "geo/core.h"
#include "font.h"
#include "overlay.h"

enum { ATTR_XY = 0, ATTR_RGBA = 1, FLOATS_PER_VERTEX = 6 };

static const char *const overlay_vertex_source =
    "#version 330 core\n"
    "in vec2 a_xy;\n"
    "in vec4 a_rgba;\n"
    "uniform vec2 u_viewport;\n"
    "out vec4 vs_rgba;\n"
    "void main() {\n"
    /* Window pixels (top-left origin) to normalised device coordinates. */
    "    gl_Position = vec4(2.0 * a_xy.x / u_viewport.x - 1.0, 1.0 - 2.0 * a_xy.y / u_viewport.y, 0.0, 1.0);\n"
    "    vs_rgba = a_rgba;\n"
    "}\n";
static const char *const overlay_fragment_source =
    "#version 330 core\n"
    "in vec4 vs_rgba;\n"
    "out vec4 frag_color;\n"
    "void main() { frag_color = vs_rgba; }\n";

struct geo_overlay {
    const geo_gl *gl;
    GLuint program, vao, buffer;
    GLint viewport;
    uint32_t width, height;
    float *vertices;
    size_t count, capacity; /* in vertices */
    bool out_of_memory;
};

static GLuint compile(const geo_gl *gl, GLenum kind, const char *source, char *log, GLsizei log_size)
{
    GLuint shader = gl->CreateShader(kind);
    gl->ShaderSource(shader, 1, &source, NULL);
    gl->CompileShader(shader);
    GLint ok = 0;
    gl->GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        gl->GetShaderInfoLog(shader, log_size, NULL, log);
        gl->DeleteShader(shader);
        return 0;
    }
    return shader;
}

geo_status geo_overlay_create(const geo_gl *gl, geo_overlay **out)
{
    *out = NULL;
    geo_overlay *o = calloc(1, sizeof *o);
    if (!o)
        return geo_fail_oom();
    o->gl = gl;
    char log[1024] = "";
    GLuint vs = compile(gl, GL_VERTEX_SHADER, overlay_vertex_source, log, sizeof log);
    GLuint fs = vs ? compile(gl, GL_FRAGMENT_SHADER, overlay_fragment_source, log, sizeof log) : 0;
    if (!vs || !fs) {
        if (vs)
            gl->DeleteShader(vs);
        free(o);
        return geo_fail(GEO_ERR_UNSUPPORTED, "overlay: shader compilation failed: %s", log);
    }
    o->program = gl->CreateProgram();
    gl->AttachShader(o->program, vs);
    gl->AttachShader(o->program, fs);
    gl->BindAttribLocation(o->program, ATTR_XY, "a_xy");
    gl->BindAttribLocation(o->program, ATTR_RGBA, "a_rgba");
    gl->BindFragDataLocation(o->program, 0, "frag_color");
    gl->LinkProgram(o->program);
    gl->DeleteShader(vs);
    gl->DeleteShader(fs);
    GLint ok = 0;
    gl->GetProgramiv(o->program, GL_LINK_STATUS, &ok);
    if (!ok) {
        gl->GetProgramInfoLog(o->program, sizeof log, NULL, log);
        gl->DeleteProgram(o->program);
        free(o);
        return geo_fail(GEO_ERR_UNSUPPORTED, "overlay: shader link failed: %s", log);
    }
    o->viewport = gl->GetUniformLocation(o->program, "u_viewport");
    gl->GenVertexArrays(1, &o->vao);
    gl->GenBuffers(1, &o->buffer);
    gl->BindVertexArray(o->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, o->buffer);
    const GLsizei stride = FLOATS_PER_VERTEX * (GLsizei)sizeof(float);
    gl->VertexAttribPointer(ATTR_XY, 2, GL_FLOAT, GL_FALSE, stride, NULL);
    gl->VertexAttribPointer(ATTR_RGBA, 4, GL_FLOAT, GL_FALSE, stride, (const void *)(2 * sizeof(float)));
    gl->EnableVertexAttribArray(ATTR_XY);
    gl->EnableVertexAttribArray(ATTR_RGBA);
    gl->BindVertexArray(0);
    *out = o;
    return GEO_OK;
}

void geo_overlay_destroy(geo_overlay *o)
{
    if (!o)
        return;
    o->gl->DeleteProgram(o->program);
    o->gl->DeleteBuffers(1, &o->buffer);
    o->gl->DeleteVertexArrays(1, &o->vao);
    free(o->vertices);
    free(o);
}

void geo_overlay_begin(geo_overlay *o, uint32_t width, uint32_t height)
{
    o->width = width;
    o->height = height;
    o->count = 0;
    o->out_of_memory = false;
}

void geo_overlay_rect(geo_overlay *o, float x, float y, float w, float h, const float rgba[4])
{
    if (o->count + 6 > o->capacity) {
        size_t capacity = o->capacity ? 2 * o->capacity : 6 * 1024;
        float *grown = realloc(o->vertices, capacity * FLOATS_PER_VERTEX * sizeof *grown);
        if (!grown) {
            o->out_of_memory = true;
            return;
        }
        o->vertices = grown;
        o->capacity = capacity;
    }
    const float corners[6][2] = {{x, y}, {x + w, y}, {x + w, y + h}, {x, y}, {x + w, y + h}, {x, y + h}};
    float *v = o->vertices + o->count * FLOATS_PER_VERTEX;
    for (int i = 0; i < 6; i++, v += FLOATS_PER_VERTEX) {
        v[0] = corners[i][0];
        v[1] = corners[i][1];
        memcpy(v + 2, rgba, 4 * sizeof *rgba);
    }
    o->count += 6;
}

float geo_overlay_text_width(const char *text, int scale)
{
    return (float)(strlen(text) * GEO_FONT_CELL_WIDTH * (size_t)scale);
}

float geo_overlay_text(geo_overlay *o, float x, float y, int scale, const float rgba[4], const char *text)
{
    const float s = (float)scale;
    float pen = x;
    for (const unsigned char *c = (const unsigned char *)text; *c; c++, pen += GEO_FONT_CELL_WIDTH * s) {
        for (int row = 0; row < GEO_FONT_GLYPH_HEIGHT; row++) {
            int col = 0;
            while (col < GEO_FONT_GLYPH_WIDTH) {
                if (!geo_font_pixel(*c, col, row)) {
                    col++;
                    continue;
                }
                int run = col;
                while (run < GEO_FONT_GLYPH_WIDTH && geo_font_pixel(*c, run, row))
                    run++;
                geo_overlay_rect(o, pen + (float)col * s, y + (float)row * s, (float)(run - col) * s, s, rgba);
                col = run;
            }
        }
    }
    return pen - x;
}

geo_status geo_overlay_draw(geo_overlay *o)
{
    if (o->out_of_memory)
        return geo_fail_oom();
    if (o->count == 0 || o->width == 0 || o->height == 0)
        return GEO_OK;
    const geo_gl *gl = o->gl;
    gl->Viewport(0, 0, (GLsizei)o->width, (GLsizei)o->height);
    gl->Disable(GL_DEPTH_TEST);
    gl->Disable(GL_CULL_FACE);
    gl->Enable(GL_BLEND);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl->UseProgram(o->program);
    gl->Uniform2f(o->viewport, (float)o->width, (float)o->height);
    gl->BindVertexArray(o->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, o->buffer);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(o->count * FLOATS_PER_VERTEX * sizeof(float)), o->vertices,
                   GL_STREAM_DRAW);
    gl->DrawArrays(GL_TRIANGLES, 0, (GLsizei)o->count);
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->Disable(GL_BLEND);
    /* The renderer sets its own state each draw; leave depth testing as it expects. */
    gl->Enable(GL_DEPTH_TEST);
    GLenum err = gl->GetError();
    if (err != GL_NO_ERROR)
        return geo_fail(GEO_ERR_UNSUPPORTED, "overlay: GL error 0x%04x while drawing", err);
    return GEO_OK;
}
