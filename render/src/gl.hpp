// OpenGL 3.3 core entry points, called directly through GLVND's libOpenGL, and small helpers.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace panservo::render::gl {

// Compiles and links a vertex + fragment program; throws RenderError with the info log. The
// vertex program's text follows kVertexHead: GLSL 3.30 and pixel_to_clip(p), framebuffer
// pixels (top-left origin, y down) to clip space for a framebuffer of u_fb pixels; the
// fragment program's follows kFragmentHead: GLSL 3.30 and its output o_color.
GLuint make_program(const char* name, const char* vs, const char* fs);
inline constexpr char kVertexHead[] =
    "#version 330 core\n"
    "uniform vec2 u_fb;\n"
    "vec4 pixel_to_clip(vec2 p) {\n"
    "  return vec4(p.x / u_fb.x * 2.0 - 1.0, 1.0 - p.y / u_fb.y * 2.0, 0.0, 1.0);\n"
    "}\n";
inline constexpr char kFragmentHead[] = "#version 330 core\nout vec4 o_color;\n";

// Makes a vertex array and its buffer and leaves both bound (the attributes are set up next).
void make_vertex_buffers(GLuint* vao, GLuint* vbo);

// Sets the bound 2D texture's filter (both ways) and clamps it at the edges.
void set_texture_sampling(GLint filter = GL_LINEAR);

}  // namespace panservo::render::gl
