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

}  // namespace panservo::render::gl
