// OpenGL 3.3 core entry points, called directly through GLVND's libOpenGL, and small helpers.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace panservo::render::gl {

// Compiles and links a vertex + fragment program; throws RenderError with the info log.
GLuint make_program(const char* name, const char* vs, const char* fs);

// Sets the bound 2D texture's filter (both ways) and clamps it at the edges.
void set_texture_sampling(GLint filter = GL_LINEAR);

}  // namespace panservo::render::gl
