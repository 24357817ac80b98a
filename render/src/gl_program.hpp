#pragma once
// Internal: GLSL programs of the renderer and a small owner for GL program objects.

#include <epoxy/gl.h>

#include <string>

namespace knitsim::render::detail {

//! A linked program; throws RenderError with the driver's log if compiling or linking fails.
class Program {
 public:
  Program(const char* name, const char* vertex, const char* geometry, const char* fragment);
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  ~Program();

  void use() const { glUseProgram(id_); }
  [[nodiscard]] GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

// The shader sources (shaders.cpp).
extern const char* const kMeshVertexShader;
extern const char* const kMeshShadedFragmentShader;
extern const char* const kCourseIdFragmentShader;
extern const char* const kLineVertexShader;
extern const char* const kLineGeometryShader;
extern const char* const kLineFragmentShader;
extern const char* const kMarkerVertexShader;
extern const char* const kMarkerGeometryShader;
extern const char* const kMarkerFragmentShader;
extern const char* const kImpostorVertexShader;
extern const char* const kImpostorFragmentShader;

}  // namespace knitsim::render::detail
