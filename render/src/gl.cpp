#include "gl.hpp"

#include <vector>

#include "panservo/render/renderer.hpp"

namespace panservo::render::gl {

namespace {

GLuint compile(const char* name, GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &n);
    std::vector<char> log(static_cast<std::size_t>(n > 1 ? n : 1));
    glGetShaderInfoLog(s, n, nullptr, log.data());
    glDeleteShader(s);
    throw RenderError(std::string("shader '") + name + "' does not compile: " + log.data());
  }
  return s;
}

}  // namespace

void make_vertex_buffers(GLuint* vao, GLuint* vbo) {
  glGenVertexArrays(1, vao);
  glGenBuffers(1, vbo);
  glBindVertexArray(*vao);
  glBindBuffer(GL_ARRAY_BUFFER, *vbo);
}

GLuint make_program(const char* name, const char* vs, const char* fs) {
  const GLuint v = compile(name, GL_VERTEX_SHADER, (std::string(kVertexHead) + vs).c_str());
  const GLuint f = compile(name, GL_FRAGMENT_SHADER, (std::string(kFragmentHead) + fs).c_str());
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &n);
    std::vector<char> log(static_cast<std::size_t>(n > 1 ? n : 1));
    glGetProgramInfoLog(p, n, nullptr, log.data());
    glDeleteProgram(p);
    throw RenderError(std::string("program '") + name + "' does not link: " + log.data());
  }
  return p;
}

void set_texture_sampling(GLint filter) {
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

}  // namespace panservo::render::gl
