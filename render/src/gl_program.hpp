#pragma once
// Private: compiling and linking GLSL programs, with the driver's log in the error.
#include "gl.hpp"

#include <string>

#include "sph/error.hpp"

namespace sph::render::gl {

inline GLuint compileShader(GLenum type, const char* src) {
    GLuint sh = glCreateShader(type);
    glShaderSource(sh, 1, &src, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetShaderInfoLog(sh, sizeof log, nullptr, log);
        glDeleteShader(sh);
        throw Error(std::string("renderer: GLSL shader failed to compile: ") + log);
    }
    return sh;
}

/// Compiles and links a vertex + fragment shader pair; throws sph::Error with the log.
inline GLuint linkProgram(const char* vertex_src, const char* fragment_src) {
    GLuint vs = compileShader(GL_VERTEX_SHADER, vertex_src);
    GLuint fs = compileShader(GL_FRAGMENT_SHADER, fragment_src);
    GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        glDeleteProgram(program);
        throw Error(std::string("renderer: GLSL program failed to link: ") + log);
    }
    return program;
}

} // namespace sph::render::gl
