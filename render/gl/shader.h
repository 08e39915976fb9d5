// Compiling a GLSL shader on the current GL context, shared by the canvas and the house
// renderer. GL types are plain unsigned here so callers' headers stay free of GL.
#pragma once

#include <string>

namespace lm {

// kind: GL_VERTEX_SHADER or GL_FRAGMENT_SHADER. Returns the shader object.
// throws std::runtime_error("<what> shader: <compiler log>") when it does not compile.
unsigned compile_gl_shader(unsigned kind, const char* source, const std::string& what);

}  // namespace lm
