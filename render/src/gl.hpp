#pragma once
// Private: the OpenGL entry points the renderer calls, as a table of function pointers loaded
// through the current backend's GetProcAddress (eglGetProcAddress or OSMesaGetProcAddress).
//
// Why not call the exported gl* symbols: libOSMesa exports every GL function (dispatching through
// Mesa's own table), and so do glvnd's libOpenGL/libGL (dispatching through glvnd's table, which
// only eglMakeCurrent/glXMakeCurrent fill). In one binary with both, the dynamic linker binds
// each gl* to whichever library comes first. Measured on Debian 12 (Mesa 22.3.6, glvnd 1.6): with
// libOpenGL first, an OSMesa context's draws are silently dropped (glGetString returns NULL)
// until an EGL context has been made current once; with libOSMesa first, EGL draws go through
// Mesa's table, which works for Mesa's EGL but not for another vendor's (NVIDIA). Loading the
// pointers from the backend that made the context avoids both: sph_render links no GL library,
// only libEGL and/or libOSMesa, and never references a gl* symbol.
//
// GL_GLEXT_PROTOTYPES only declares the functions, so that decltype can name their types;
// nothing here references them. After this header, glClear(...) means
// (sph::render::gl::api().glClear)(...): the table of the context current on this thread.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

#define SPH_GL_FUNCTIONS(X)                                                                        \
    X(glActiveTexture)                                                                             \
    X(glAttachShader)                                                                              \
    X(glBindBuffer)                                                                                \
    X(glBindFramebuffer)                                                                           \
    X(glBindRenderbuffer)                                                                          \
    X(glBindTexture)                                                                               \
    X(glBindVertexArray)                                                                           \
    X(glBlendEquation)                                                                             \
    X(glBlendFunc)                                                                                 \
    X(glBlendFuncSeparate)                                                                         \
    X(glBufferData)                                                                                \
    X(glCheckFramebufferStatus)                                                                    \
    X(glClear)                                                                                     \
    X(glClearColor)                                                                                \
    X(glCompileShader)                                                                             \
    X(glCreateProgram)                                                                             \
    X(glCreateShader)                                                                              \
    X(glDeleteBuffers)                                                                             \
    X(glDeleteFramebuffers)                                                                        \
    X(glDeleteProgram)                                                                             \
    X(glDeleteRenderbuffers)                                                                       \
    X(glDeleteShader)                                                                              \
    X(glDeleteTextures)                                                                            \
    X(glDeleteVertexArrays)                                                                        \
    X(glDisable)                                                                                   \
    X(glDrawArrays)                                                                                \
    X(glDrawArraysInstanced)                                                                       \
    X(glEnable)                                                                                    \
    X(glEnableVertexAttribArray)                                                                   \
    X(glFramebufferRenderbuffer)                                                                   \
    X(glFramebufferTexture2D)                                                                      \
    X(glGenBuffers)                                                                                \
    X(glGenFramebuffers)                                                                           \
    X(glGenRenderbuffers)                                                                          \
    X(glGenTextures)                                                                               \
    X(glGenVertexArrays)                                                                           \
    X(glGetError)                                                                                  \
    X(glGetIntegerv)                                                                               \
    X(glGetProgramInfoLog)                                                                         \
    X(glGetProgramiv)                                                                              \
    X(glGetShaderInfoLog)                                                                          \
    X(glGetShaderiv)                                                                               \
    X(glGetString)                                                                                 \
    X(glGetStringi)                                                                                \
    X(glGetUniformLocation)                                                                        \
    X(glLinkProgram)                                                                               \
    X(glPixelStorei)                                                                               \
    X(glReadPixels)                                                                                \
    X(glRenderbufferStorage)                                                                       \
    X(glScissor)                                                                                   \
    X(glShaderSource)                                                                              \
    X(glTexImage2D)                                                                                \
    X(glTexParameteri)                                                                             \
    X(glUniform1f)                                                                                 \
    X(glUniform1i)                                                                                 \
    X(glUniform2f)                                                                                 \
    X(glUniform3f)                                                                                 \
    X(glUseProgram)                                                                                \
    X(glVertexAttribDivisor)                                                                       \
    X(glVertexAttribPointer)                                                                       \
    X(glViewport)

namespace sph::render {

/// One context's GL entry points (the member names are the GL names).
struct GlApi {
#define SPH_GL_MEMBER(name) decltype(&::name) name = nullptr;
    SPH_GL_FUNCTIONS(SPH_GL_MEMBER)
#undef SPH_GL_MEMBER
};

namespace gl {

/// Fills `api` through `get` (a GetProcAddress); returns the names it could not find, space
/// separated (empty: all found). Defined here, before the macros below rename the members.
inline std::string load(GlApi& api, void (*(*get)(const char*))()) {
    std::string missing;
#define SPH_GL_LOAD(name)                                                                          \
    api.name = reinterpret_cast<decltype(&::name)>(get(#name));                                    \
    if (!api.name) {                                                                               \
        missing += missing.empty() ? #name : " " #name;                                            \
    }
    SPH_GL_FUNCTIONS(SPH_GL_LOAD)
#undef SPH_GL_LOAD
    return missing;
}

/// The table of the GlContext current on this thread (GlContext::makeCurrent selects it).
/// Throws sph::Error when no context is current: a GL call outside makeCurrent is a bug.
const GlApi& api();

} // namespace gl

} // namespace sph::render

// Every GL call of render/src goes through the current table.
#define glActiveTexture (::sph::render::gl::api().glActiveTexture)
#define glAttachShader (::sph::render::gl::api().glAttachShader)
#define glBindBuffer (::sph::render::gl::api().glBindBuffer)
#define glBindFramebuffer (::sph::render::gl::api().glBindFramebuffer)
#define glBindRenderbuffer (::sph::render::gl::api().glBindRenderbuffer)
#define glBindTexture (::sph::render::gl::api().glBindTexture)
#define glBindVertexArray (::sph::render::gl::api().glBindVertexArray)
#define glBlendEquation (::sph::render::gl::api().glBlendEquation)
#define glBlendFunc (::sph::render::gl::api().glBlendFunc)
#define glBlendFuncSeparate (::sph::render::gl::api().glBlendFuncSeparate)
#define glBufferData (::sph::render::gl::api().glBufferData)
#define glCheckFramebufferStatus (::sph::render::gl::api().glCheckFramebufferStatus)
#define glClear (::sph::render::gl::api().glClear)
#define glClearColor (::sph::render::gl::api().glClearColor)
#define glCompileShader (::sph::render::gl::api().glCompileShader)
#define glCreateProgram (::sph::render::gl::api().glCreateProgram)
#define glCreateShader (::sph::render::gl::api().glCreateShader)
#define glDeleteBuffers (::sph::render::gl::api().glDeleteBuffers)
#define glDeleteFramebuffers (::sph::render::gl::api().glDeleteFramebuffers)
#define glDeleteProgram (::sph::render::gl::api().glDeleteProgram)
#define glDeleteRenderbuffers (::sph::render::gl::api().glDeleteRenderbuffers)
#define glDeleteShader (::sph::render::gl::api().glDeleteShader)
#define glDeleteTextures (::sph::render::gl::api().glDeleteTextures)
#define glDeleteVertexArrays (::sph::render::gl::api().glDeleteVertexArrays)
#define glDisable (::sph::render::gl::api().glDisable)
#define glDrawArrays (::sph::render::gl::api().glDrawArrays)
#define glDrawArraysInstanced (::sph::render::gl::api().glDrawArraysInstanced)
#define glEnable (::sph::render::gl::api().glEnable)
#define glEnableVertexAttribArray (::sph::render::gl::api().glEnableVertexAttribArray)
#define glFramebufferRenderbuffer (::sph::render::gl::api().glFramebufferRenderbuffer)
#define glFramebufferTexture2D (::sph::render::gl::api().glFramebufferTexture2D)
#define glGenBuffers (::sph::render::gl::api().glGenBuffers)
#define glGenFramebuffers (::sph::render::gl::api().glGenFramebuffers)
#define glGenRenderbuffers (::sph::render::gl::api().glGenRenderbuffers)
#define glGenTextures (::sph::render::gl::api().glGenTextures)
#define glGenVertexArrays (::sph::render::gl::api().glGenVertexArrays)
#define glGetError (::sph::render::gl::api().glGetError)
#define glGetIntegerv (::sph::render::gl::api().glGetIntegerv)
#define glGetProgramInfoLog (::sph::render::gl::api().glGetProgramInfoLog)
#define glGetProgramiv (::sph::render::gl::api().glGetProgramiv)
#define glGetShaderInfoLog (::sph::render::gl::api().glGetShaderInfoLog)
#define glGetShaderiv (::sph::render::gl::api().glGetShaderiv)
#define glGetString (::sph::render::gl::api().glGetString)
#define glGetStringi (::sph::render::gl::api().glGetStringi)
#define glGetUniformLocation (::sph::render::gl::api().glGetUniformLocation)
#define glLinkProgram (::sph::render::gl::api().glLinkProgram)
#define glPixelStorei (::sph::render::gl::api().glPixelStorei)
#define glReadPixels (::sph::render::gl::api().glReadPixels)
#define glRenderbufferStorage (::sph::render::gl::api().glRenderbufferStorage)
#define glScissor (::sph::render::gl::api().glScissor)
#define glShaderSource (::sph::render::gl::api().glShaderSource)
#define glTexImage2D (::sph::render::gl::api().glTexImage2D)
#define glTexParameteri (::sph::render::gl::api().glTexParameteri)
#define glUniform1f (::sph::render::gl::api().glUniform1f)
#define glUniform1i (::sph::render::gl::api().glUniform1i)
#define glUniform2f (::sph::render::gl::api().glUniform2f)
#define glUniform3f (::sph::render::gl::api().glUniform3f)
#define glUseProgram (::sph::render::gl::api().glUseProgram)
#define glVertexAttribDivisor (::sph::render::gl::api().glVertexAttribDivisor)
#define glVertexAttribPointer (::sph::render::gl::api().glVertexAttribPointer)
#define glViewport (::sph::render::gl::api().glViewport)
