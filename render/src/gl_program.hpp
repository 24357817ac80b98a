#pragma once
// Internal: GLSL programs of the renderer and a small owner for GL program objects.

#include <epoxy/gl.h>

#include <string>
#include <utility>

namespace knitsim::render::detail {

enum class GlKind { Buffer, VertexArray, Texture, Framebuffer, Renderbuffer };

//! One GL object name, deleted with its owner: a throw between making an object and handing it
//! on (an incomplete framebuffer, an allocation) leaks nothing. Move-only; the context it was
//! made in must be current when it goes.
template <GlKind Kind>
class GlObject {
 public:
  GlObject() {
    switch (Kind) {
      case GlKind::Buffer: glGenBuffers(1, &id_); break;
      case GlKind::VertexArray: glGenVertexArrays(1, &id_); break;
      case GlKind::Texture: glGenTextures(1, &id_); break;
      case GlKind::Framebuffer: glGenFramebuffers(1, &id_); break;
      case GlKind::Renderbuffer: glGenRenderbuffers(1, &id_); break;
    }
  }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  GlObject(GlObject&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  ~GlObject() { reset(); }

  [[nodiscard]] GLuint get() const noexcept { return id_; }

 private:
  void reset() noexcept {
    if (id_ == 0) return;
    switch (Kind) {
      case GlKind::Buffer: glDeleteBuffers(1, &id_); break;
      case GlKind::VertexArray: glDeleteVertexArrays(1, &id_); break;
      case GlKind::Texture: glDeleteTextures(1, &id_); break;
      case GlKind::Framebuffer: glDeleteFramebuffers(1, &id_); break;
      case GlKind::Renderbuffer: glDeleteRenderbuffers(1, &id_); break;
    }
    id_ = 0;
  }

  GLuint id_ = 0;
};

using GlBuffer = GlObject<GlKind::Buffer>;
using GlVertexArray = GlObject<GlKind::VertexArray>;
using GlTexture = GlObject<GlKind::Texture>;
using GlFramebuffer = GlObject<GlKind::Framebuffer>;
using GlRenderbuffer = GlObject<GlKind::Renderbuffer>;

//! Fault injection for the tests (knitsim/render/testing.hpp): the next completeness check of
//! the framebuffer of this name fails as an incomplete one would; empty: none.
extern std::string failingFramebuffer;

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
extern const char* const kShadowVertexShader;
extern const char* const kShadowFragmentShader;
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
