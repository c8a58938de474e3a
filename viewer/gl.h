/* The OpenGL 3.3 core entry points the renderer uses, as a table filled
 * through the context backend's GetProcAddress. Nothing links libGL: with
 * OSMesa and libGL both in the process, whichever library the dynamic
 * linker binds first wins, and libGL's dispatch without a GLX context turns
 * every call into a silent no-op. Loading through the backend avoids that. */
#ifndef GEO_VIEWER_GL_H
#define GEO_VIEWER_GL_H

#include <GL/glcorearb.h>
#include <stdbool.h>

/* X(type suffix, name) for every function in the table. */
#define GEO_GL_FUNCTIONS(X)                                                                   \
    X(PFNGLGETERRORPROC, GetError)                                                            \
    X(PFNGLGETSTRINGPROC, GetString)                                                          \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                      \
    X(PFNGLVIEWPORTPROC, Viewport)                                                            \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                                        \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                        \
    X(PFNGLCLEARPROC, Clear)                                                                  \
    X(PFNGLENABLEPROC, Enable)                                                                \
    X(PFNGLDISABLEPROC, Disable)                                                              \
    X(PFNGLCULLFACEPROC, CullFace)                                                            \
    X(PFNGLFRONTFACEPROC, FrontFace)                                                          \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                          \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                          \
    X(PFNGLLINEWIDTHPROC, LineWidth)                                                          \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                                          \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                      \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                                        \
    X(PFNGLREADBUFFERPROC, ReadBuffer)                                                        \
    X(PFNGLDRAWBUFFERPROC, DrawBuffer)                                                        \
    X(PFNGLFINISHPROC, Finish)                                                                \
    X(PFNGLFLUSHPROC, Flush)                                                                  \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                    \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                        \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                        \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                  \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                        \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                        \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                              \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                        \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                              \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                              \
    X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray)                            \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                      \
    X(PFNGLVERTEXATTRIB2FPROC, VertexAttrib2f)                                                \
    X(PFNGLVERTEXATTRIB3FPROC, VertexAttrib3f)                                                \
    X(PFNGLVERTEXATTRIB4FPROC, VertexAttrib4f)                                                \
    X(PFNGLCREATESHADERPROC, CreateShader)                                                    \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                                    \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                    \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                                  \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                      \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                            \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                  \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                  \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                                    \
    X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                        \
    X(PFNGLBINDFRAGDATALOCATIONPROC, BindFragDataLocation)                                    \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                      \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                    \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                          \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                        \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                        \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                                          \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                                          \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                                          \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                                        \
    X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                            \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                            \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                              \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                        \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                              \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                              \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                                \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                            \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                      \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                            \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                                      \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                              \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                                      \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                                      \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                                  \
    X(PFNGLTEXBUFFERPROC, TexBuffer)                                                          \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                        \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                                  \
    X(PFNGLTEXPARAMETERFPROC, TexParameterf)                                                  \
    X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                                \
    X(PFNGLGETSTRINGIPROC, GetStringi)                                                        \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                                          \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                                  \
    X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                                                \
    X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)

typedef struct geo_gl {
#define GEO_GL_MEMBER(type, name) type name;
    GEO_GL_FUNCTIONS(GEO_GL_MEMBER)
#undef GEO_GL_MEMBER
    /* Framebuffer pixels per image pixel along each axis (0 means 1): a
     * headless context that supersamples sets 2, and the renderer draws
     * width x height images into a framebuffer that many times larger,
     * keeping line and wire widths in image pixels. */
    unsigned pixel_scale;
} geo_gl;

typedef void (*geo_gl_proc)(void);
typedef geo_gl_proc (*geo_gl_get_proc)(void *user, const char *name);

/* Fills every entry; on failure stores the first missing name in *missing
 * and returns false. */
bool geo_gl_load(geo_gl *gl, geo_gl_get_proc get_proc, void *user, const char **missing);

#endif
