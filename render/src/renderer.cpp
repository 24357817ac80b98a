#include "knitsim/render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "fibre_pass.hpp"
#include "gl_program.hpp"
#include "knitsim/render/testing.hpp"

namespace knitsim::render {

namespace detail {
std::string failingFramebuffer;
}  // namespace detail

namespace testing {

void failFramebufferCheck(const std::string& what) { detail::failingFramebuffer = what; }

long liveTextures(unsigned limit) {
  long alive = 0;
  for (GLuint name = 1; name <= limit; ++name) alive += glIsTexture(name) == GL_TRUE ? 1 : 0;
  return alive;
}

}  // namespace testing

namespace {

using detail::GlBuffer;
using detail::GlFramebuffer;
using detail::GlRenderbuffer;
using detail::GlTexture;
using detail::GlVertexArray;
using detail::Program;

// Interleaved layouts of the vertex buffers.
struct MeshVertex {
  float position[3];
  float normal[3];
  float occlusion;
  float tangent[3];  // along the yarn or ply; zero: the plain highlight
  float fibrePhase;  // the groove normal map's coordinate
};
struct InstanceData {
  float offset[3];
  float color[3];
  std::uint32_t course;
};
static_assert(sizeof(InstanceData) == 28 && sizeof(MeshVertex) == 44);
using LineVertexData = InstanceData;  // position, colour, course: the same three fields

// What one share of the scene has on the GPU; the objects go with it.
struct GpuMesh {
  GlVertexArray vao;
  GlBuffer vertices;
  GlBuffer indices;
  GlBuffer instances;
  GLsizei indexCount = 0;
  GLsizei instanceCount = 0;
  bool grooves = false;  // carries fibre groove phases
};
struct GpuLines {
  GlVertexArray vao;
  GlBuffer vertices;
  std::vector<GLint> first;
  std::vector<GLsizei> count;
  double width = 0.0;
};
struct GpuMarkers {
  GlVertexArray vao;
  GlBuffer vertices;
  GLsizei count = 0;
  Rgb color;
  double radius = 0.0;
};
struct GpuQuad {
  GlVertexArray vao;
  GlBuffer vertices;
};

const void* byteOffset(size_t offset) { return reinterpret_cast<const void*>(offset); }

void floatAttribute(GLuint location, GLint size, GLsizei stride, size_t offset, GLuint divisor) {
  glEnableVertexAttribArray(location);
  glVertexAttribPointer(location, size, GL_FLOAT, GL_FALSE, stride, byteOffset(offset));
  glVertexAttribDivisor(location, divisor);
}

void uintAttribute(GLuint location, GLsizei stride, size_t offset, GLuint divisor) {
  glEnableVertexAttribArray(location);
  glVertexAttribIPointer(location, 1, GL_UNSIGNED_INT, stride, byteOffset(offset));
  glVertexAttribDivisor(location, divisor);
}

template <class T>
GlBuffer uploadBuffer(GLenum target, const std::vector<T>& data) {
  GlBuffer buffer;
  glBindBuffer(target, buffer.get());
  glBufferData(target, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.data(), GL_STATIC_DRAW);
  return buffer;
}

void setMatrix(GLint location, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();  // column-major, as GL wants
  glUniformMatrix4fv(location, 1, GL_FALSE, f.data());
}

// A framebuffer object and its renderbuffers, deleted together.
struct Framebuffer {
  GlFramebuffer object;
  GLuint fbo = object.get();
  std::vector<GlRenderbuffer> renderbuffers;

  void attach(GLenum attachment, GLenum format, int samples, int width, int height) {
    const GLuint rb = renderbuffers.emplace_back().get();
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
  }
  void check(const char* what) const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (!detail::failingFramebuffer.empty() && detail::failingFramebuffer == what) {
      detail::failingFramebuffer.clear();
      status = GL_FRAMEBUFFER_UNSUPPORTED;
    }
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw RenderError(std::string("the ") + what + " framebuffer is incomplete (status 0x" +
                        [&] {
                          char buf[16];
                          std::snprintf(buf, sizeof buf, "%x", status);
                          return std::string(buf);
                        }() + ")");
  }
};

// --- Shadows from the key light -----------------------------------------------------------------

const Vec3 kKeyLightEye = Vec3(-0.45, 0.60, 0.66).normalized();

// World to the shadow map's [0, 1]³: a parallel projection along the key light, fitted to `box`;
// depth 0 nearest the light.
Eigen::Matrix4d lightMapMatrix(const Bounds& box, const Vec3& towardLight, Vec3& extent) {
  const Vec3 z = towardLight.normalized();
  const Vec3 helper = std::abs(z.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  const Vec3 x = helper.cross(z).normalized();
  const Vec3 y = z.cross(x);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (int k = 0; k < 8; ++k) {
    const Vec3 c = box.corner(k);
    const Vec3 l(x.dot(c), y.dot(c), z.dot(c));
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  // A margin so the outermost yarn is inside the map, and depth to spare at both ends.
  const Vec3 pad = 0.01 * (hi - lo) + Vec3::Constant(1e-6);
  lo -= pad;
  hi += pad;
  extent = hi - lo;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = x.transpose() / extent.x();
  m(0, 3) = -lo.x() / extent.x();
  m.block<1, 3>(1, 0) = y.transpose() / extent.y();
  m(1, 3) = -lo.y() / extent.y();
  m.block<1, 3>(2, 0) = -z.transpose() / extent.z();
  m(2, 3) = hi.z() / extent.z();
  return m;
}

// The part of `box` the camera can see: the view frustum's corner rays cut the slab between the
// box's lowest and highest z, widened by what casts a shadow into it from outside; the whole box
// when a ray does not cross the slab ahead of the eye (an edge-on view).
Bounds visiblePart(const Bounds& box, const Camera& camera, const Vec3& towardLight) {
  const Eigen::Matrix4d inverse = camera.viewProjection().inverse();
  const double height = box.max.z() - box.min.z();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int k = 0; k < 4; ++k) {
    const double nx = (k & 1) ? 1.0 : -1.0;
    const double ny = (k & 2) ? 1.0 : -1.0;
    const Eigen::Vector4d a = inverse * Eigen::Vector4d(nx, ny, -1.0, 1.0);
    const Eigen::Vector4d b = inverse * Eigen::Vector4d(nx, ny, 1.0, 1.0);
    const Vec3 p0 = a.head<3>() / a.w();
    const Vec3 p1 = b.head<3>() / b.w();
    const double dz = p1.z() - p0.z();
    for (const double plane : {box.min.z(), box.max.z()}) {
      if (std::abs(dz) < 1e-12) return box;
      const double t = (plane - p0.z()) / dz;
      if (t < 0.0) return box;
      const Vec3 q = p0 + std::min(t, 1.0) * (p1 - p0);
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
    }
  }
  const double slope = towardLight.head<2>().norm() / std::max(std::abs(towardLight.z()), 1e-3);
  const double reach = std::min(height * slope, 1e6);
  Bounds out;
  out.min = Vec3(std::max(box.min.x(), lo.x() - reach), std::max(box.min.y(), lo.y() - reach), box.min.z());
  out.max = Vec3(std::min(box.max.x(), hi.x() + reach), std::min(box.max.y(), hi.y() + reach), box.max.z());
  return out.empty() ? box : out;
}

}  // namespace

Vec3 keyLightEye() { return kKeyLightEye; }

Vec3 keyLightDirection(const Camera& camera) {
  // The eye-space direction through the view's rotation (the view is a rotation and a shift).
  const Eigen::Matrix3d rotation = camera.viewMatrix().block<3, 3>(0, 0);
  return rotation.transpose() * kKeyLightEye;
}

struct Renderer::Impl {
  Program meshShaded{"yarn", detail::kMeshVertexShader, nullptr, detail::kMeshShadedFragmentShader};
  Program meshIds{"yarn id", detail::kMeshVertexShader, nullptr, detail::kCourseIdFragmentShader};
  Program lineShaded{"line", detail::kLineVertexShader, detail::kLineGeometryShader,
                     detail::kLineFragmentShader};
  Program lineIds{"line id", detail::kLineVertexShader, detail::kLineGeometryShader,
                  detail::kCourseIdFragmentShader};
  Program marker{"marker", detail::kMarkerVertexShader, detail::kMarkerGeometryShader,
                 detail::kMarkerFragmentShader};
  Program impostorQuad{"impostor", detail::kImpostorVertexShader, nullptr,
                       detail::kImpostorFragmentShader};
  Program shadowDepth{"shadow", detail::kShadowVertexShader, nullptr, detail::kShadowFragmentShader};
  // The key light's shadow map, kept between frames and remade when its size changes.
  struct Shadow {
    std::optional<GlTexture> texture;
    std::optional<GlFramebuffer> fbo;
    int size = 0;
    bool active = false;  // this frame's meshes are shadowed
    Eigen::Matrix4d toMap = Eigen::Matrix4d::Identity();
    double texelWorld = 0.0;  // mm a texel covers, the larger side
    double biasDepth = 0.0;
    long drawnForScene = -1;  // the scene the map holds, with toMap: unchanged, it is reused
  } shadow;
  long sceneVersion = 0;  // counts setScene calls
  bool shadowsWanted = true;
  Bounds geometry;  // every mesh instance's extent: what can cast a shadow
  double thinnest = 0.0;  // the thinnest yarn drawn, mm
  std::vector<GpuMesh> meshes;
  std::vector<GpuLines> lines;
  std::vector<GpuMarkers> markers;
  Bounds bounds;
  std::optional<Impostor> impostor;
  std::optional<GpuQuad> quad;  // the impostor's
  detail::FibrePass fibres;     // fibre detail: render/src/fibre_pass.cpp
  DrawStatistics stats;
  long trianglesPerFrame = 0;

  void clear() {
    meshes.clear();
    lines.clear();
    markers.clear();
    quad.reset();
    impostor.reset();
    fibres.clear();
    geometry = {};
    thinnest = 0.0;
  }

  // The depth pass from the key light into the shadow map, for the meshes as the camera lights
  // them; restores the framebuffer and viewport it found. `focus`: fit the map to the part of the
  // geometry the camera sees (not for the impostor's tile, which the camera does not see).
  void renderShadowMap(const Camera& camera, int width, int height, bool focus) {
    shadow.active = false;
    if (!shadowsWanted || meshes.empty() || geometry.empty()) return;
    // Level of detail: yarns a pixel or so wide show no shadow worth a second pass over them (the
    // impostor's tile included: it stands for loops this small).
    const double perPixel = camera.worldPerPixel(height);
    if (std::isfinite(perPixel) && perPixel > 0.0 && thinnest < kShadowMinPixels * perPixel) return;
    const Vec3 towardLight = keyLightDirection(camera);
    const Bounds box = focus ? visiblePart(geometry, camera, towardLight) : geometry;
    Vec3 extent;
    const Eigen::Matrix4d toMap = lightMapMatrix(box, towardLight, extent);
    // About 1.5 texels a pixel of the larger image side, 1024 to 4096.
    GLint maxSize = 4096;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
    int size = 1024;
    while (size < std::min(4096, maxSize) && size < 1.5 * std::max(width, height)) size *= 2;
    // The same scene seen the same way (a viewer's frames while nothing moves): the map holds.
    if (shadow.texture && size == shadow.size && shadow.drawnForScene == sceneVersion &&
        toMap == shadow.toMap) {
      shadow.active = true;
      stats.shadows = true;
      return;
    }
    shadow.toMap = toMap;
    shadow.drawnForScene = -1;
    GLint previous = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
    if (size != shadow.size || !shadow.texture) {
      shadow.texture.emplace();
      glBindTexture(GL_TEXTURE_2D, shadow.texture->get());
      glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, size, size, 0, GL_DEPTH_COMPONENT,
                   GL_UNSIGNED_INT, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
      shadow.fbo.emplace();
      glBindFramebuffer(GL_FRAMEBUFFER, shadow.fbo->get());
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D,
                             shadow.texture->get(), 0);
      glDrawBuffer(GL_NONE);
      glReadBuffer(GL_NONE);
      shadow.size = size;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, shadow.fbo->get());
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
      return;  // drawn unshadowed rather than not at all
    }
    glViewport(0, 0, size, size);
    glClearDepth(1.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    // Acne: a thin tube's lit side would compare with its own depth at every texel. The map keeps
    // the sides that face away from the light, so a lit surface lies a yarn's thickness in front
    // of what it is compared with; receivers also sample half a texel off their surface.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_FRONT);
    glFrontFace(GL_CCW);
    const Eigen::Matrix4d toClip = (Eigen::Matrix4d() << 2, 0, 0, -1, 0, 2, 0, -1, 0, 0, 2, -1, 0, 0,
                                    0, 1).finished() * shadow.toMap;
    shadowDepth.use();
    setMatrix(shadowDepth.uniform("uLightViewProjection"), toClip);
    for (const GpuMesh& m : meshes) {
      glBindVertexArray(m.vao.get());
      glDrawElementsInstanced(GL_TRIANGLES, m.indexCount, GL_UNSIGNED_INT, nullptr, m.instanceCount);
      stats.shadowTriangles += long{m.indexCount} / 3 * m.instanceCount;
    }
    glBindVertexArray(0);
    glDisable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
    glViewport(0, 0, width, height);
    shadow.texelWorld = std::max(extent.x(), extent.y()) / size;
    shadow.biasDepth = 0.05 * thinnest / extent.z();
    shadow.drawnForScene = sceneVersion;
    shadow.active = true;
    stats.shadows = true;
  }

  void setShadowUniforms(const Program& program) const {
    glUniform3f(program.uniform("uKey"), static_cast<float>(kKeyLightEye.x()),
                static_cast<float>(kKeyLightEye.y()), static_cast<float>(kKeyLightEye.z()));
    glUniform1i(program.uniform("uShadows"), shadow.active ? 1 : 0);
    glUniform1i(program.uniform("uShadowMap"), 1);
    glUniform1f(program.uniform("uGrooveTilt"), 0.55F);
    if (!shadow.active) return;
    setMatrix(program.uniform("uLightViewProjection"), shadow.toMap);
    glUniform1f(program.uniform("uShadowNormalOffset"), static_cast<float>(0.5 * shadow.texelWorld));
    glUniform1f(program.uniform("uShadowTexel"), 1.0F / static_cast<float>(shadow.size));
    glUniform1f(program.uniform("uShadowBias"), static_cast<float>(shadow.biasDepth));
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, shadow.texture->get());
    glActiveTexture(GL_TEXTURE0);
  }

  void drawMeshes(const Program& program, const Camera& camera) {
    drawMeshes(program, camera.viewMatrix(), camera.viewProjection());
  }

  void drawMeshes(const Program& program, const Eigen::Matrix4d& view,
                  const Eigen::Matrix4d& viewProjection) {
    program.use();
    setMatrix(program.uniform("uView"), view);
    setMatrix(program.uniform("uViewProjection"), viewProjection);
    glUniform1f(program.uniform("uOcclusionStrength"), 0.85F);
    setShadowUniforms(program);
    const GLint grooves = program.uniform("uGrooves");
    for (const GpuMesh& m : meshes) {
      glUniform1i(grooves, m.grooves ? 1 : 0);
      glBindVertexArray(m.vao.get());
      glDrawElementsInstanced(GL_TRIANGLES, m.indexCount, GL_UNSIGNED_INT, nullptr, m.instanceCount);
      ++stats.drawCalls;
      stats.instances += m.instanceCount;
      stats.triangles += long{m.indexCount} / 3 * m.instanceCount;
    }
  }

  // World to the tile's clip space: every point slides along the view direction onto the plane
  // z = planeZ, and the tile rectangle there fills [-1, 1]²; depth runs along the view direction.
  // Periodic in x and y as the fabric is, whatever the direction.
  static Eigen::Matrix4d tileProjection(const Impostor& imp, const Vec3& towardEye) {
    const double kx = towardEye.x() / towardEye.z();
    const double ky = towardEye.y() / towardEye.z();
    const double z0 = imp.planeZ;
    const Vec3 center(imp.tileOrigin.x(), imp.tileOrigin.y(), z0);
    const double depthRange = 8.0 * imp.period.norm();
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m.row(0) << 2 / imp.period.x(), 0, -2 * kx / imp.period.x(),
        2 * (kx * z0 - imp.tileOrigin.x()) / imp.period.x() - 1;
    m.row(1) << 0, 2 / imp.period.y(), -2 * ky / imp.period.y(),
        2 * (ky * z0 - imp.tileOrigin.y()) / imp.period.y() - 1;
    m.row(2) << -towardEye.transpose() / depthRange, towardEye.dot(center) / depthRange;
    m(3, 3) = 1;
    return m;
  }

  // Draws the tile's loops into a mipmapped texture (colour premultiplied by coverage), then the
  // quad over the fabric's extent into the framebuffer that was bound, cleared to background.
  void drawImpostor(const Camera& camera, int width, int height, const Rgb& background) {
    const Impostor& imp = *impostor;
    GLint target = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
    // 128 texels a wale: loops drawn this way are under kImpostorCellPixels wide.
    constexpr int kTileWidth = 256;
    const int tileHeight = std::clamp(
        static_cast<int>(std::lround(kTileWidth * imp.period.y() / imp.period.x())), 16, 4096);
    const GlTexture texture;  // freed however this ends, an incomplete framebuffer included
    glBindTexture(GL_TEXTURE_2D, texture.get());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kTileWidth, tileHeight, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    {
      GLint maxSamples = 1;
      glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
      const int samples = std::clamp(8, 1, std::max(1, maxSamples));
      Framebuffer msaa;
      msaa.attach(GL_COLOR_ATTACHMENT0, GL_RGBA8, samples, kTileWidth, tileHeight);
      msaa.attach(GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT24, samples, kTileWidth, tileHeight);
      msaa.check("impostor tile");
      Framebuffer resolved;
      glBindFramebuffer(GL_FRAMEBUFFER, resolved.fbo);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture.get(), 0);
      resolved.check("impostor texture");
      glBindFramebuffer(GL_FRAMEBUFFER, msaa.fbo);
      glViewport(0, 0, kTileWidth, tileHeight);
      glClearColor(0, 0, 0, 0);
      glClearDepth(1.0);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      // Lit as the camera lights the fabric; projected along its direction. Seen from -z the
      // tile's x, y axes mirror the view: front faces wind the other way.
      const Vec3 towardEye = camera.viewDirection();
      if (towardEye.z() < 0) glFrontFace(GL_CW);
      drawMeshes(meshShaded, camera.viewMatrix(), tileProjection(imp, towardEye));
      glFrontFace(GL_CCW);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa.fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved.fbo);
      glBlitFramebuffer(0, 0, kTileWidth, tileHeight, 0, 0, kTileWidth, tileHeight,
                        GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindTexture(GL_TEXTURE_2D, texture.get());
    glGenerateMipmap(GL_TEXTURE_2D);

    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target));
    glViewport(0, 0, width, height);
    glClearColor(background.r, background.g, background.b, 1.0F);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    impostorQuad.use();
    setMatrix(impostorQuad.uniform("uViewProjection"), camera.viewProjection());
    glUniform2f(impostorQuad.uniform("uTileOrigin"), static_cast<float>(imp.tileOrigin.x()),
                static_cast<float>(imp.tileOrigin.y()));
    glUniform2f(impostorQuad.uniform("uPeriod"), static_cast<float>(imp.period.x()),
                static_cast<float>(imp.period.y()));
    glUniform1i(impostorQuad.uniform("uTile"), 0);
    glActiveTexture(GL_TEXTURE0);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied
    glBindVertexArray(quad->vao.get());
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisable(GL_BLEND);
    glBindVertexArray(0);
    ++stats.drawCalls;
    stats.triangles += 2;
    stats.impostor = true;
  }

  void drawLines(const Program& program, const Camera& camera, int width, int height) {
    program.use();
    setMatrix(program.uniform("uViewProjection"), camera.viewProjection());
    glUniform2f(program.uniform("uViewport"), static_cast<float>(width), static_cast<float>(height));
    const double scale = height / 720.0;
    for (const GpuLines& l : lines) {
      const double pixels = std::clamp(l.width / camera.worldPerPixel(height), 1.0, 3.0 * scale);
      glUniform1f(program.uniform("uHalfWidth"), static_cast<float>(0.5 * pixels));
      glBindVertexArray(l.vao.get());
      glMultiDrawArrays(GL_LINE_STRIP, l.first.data(), l.count.data(),
                        static_cast<GLsizei>(l.first.size()));
      ++stats.drawCalls;
    }
  }

  void drawMarkers(const Camera& camera, int width, int height) {
    marker.use();
    setMatrix(marker.uniform("uViewProjection"), camera.viewProjection());
    glUniform2f(marker.uniform("uViewport"), static_cast<float>(width), static_cast<float>(height));
    const double scale = height / 720.0;
    for (const GpuMarkers& m : markers) {
      const double radius = std::clamp(m.radius / camera.worldPerPixel(height), 1.5, 7.0 * scale);
      glUniform1f(marker.uniform("uRadius"), static_cast<float>(radius));
      glUniform3f(marker.uniform("uColor"), m.color.r, m.color.g, m.color.b);
      glBindVertexArray(m.vao.get());
      glDrawArrays(GL_POINTS, 0, m.count);
      ++stats.drawCalls;
    }
  }
};

Renderer::Renderer() {
  if (epoxy_gl_version() < 33 || !epoxy_is_desktop_gl())
    throw RenderError("the renderer needs a current desktop OpenGL 3.3 context");
  impl_ = std::make_unique<Impl>();
}

Renderer::~Renderer() = default;

const Bounds& Renderer::bounds() const { return impl_->bounds; }
const DrawStatistics& Renderer::statistics() const noexcept { return impl_->stats; }

void Renderer::setScene(const Scene& scene) {
  impl_->clear();
  ++impl_->sceneVersion;
  impl_->bounds = scene.bounds;
  impl_->shadowsWanted = scene.shadows;
  for (const MeshBatch& batch : scene.meshes) {
    std::vector<MeshVertex> vertices(batch.mesh.vertexCount());
    for (size_t k = 0; k < vertices.size(); ++k) {
      const Vec3f& p = batch.mesh.positions[k];
      const Vec3f& n = batch.mesh.normals[k];
      const Vec3f t = batch.tangents.empty() ? Vec3f::Zero() : batch.tangents[k];
      vertices[k] = {{p.x(), p.y(), p.z()},
                     {n.x(), n.y(), n.z()},
                     batch.occlusion.empty() ? 0.0F : batch.occlusion[k],
                     {t.x(), t.y(), t.z()},
                     batch.fibrePhase.empty() ? 0.0F : batch.fibrePhase[k]};
    }
    // What can cast a shadow: the mesh moved by its smallest and largest offsets.
    Bounds meshBox;
    for (const Vec3f& q : batch.mesh.positions) meshBox.add(q.cast<double>());
    Bounds offsets;
    for (const LoopInstance& inst : batch.instances) offsets.add(inst.offset.cast<double>());
    if (!meshBox.empty() && !offsets.empty())
      impl_->geometry.add(Bounds{meshBox.min + offsets.min, meshBox.max + offsets.max});
    if (batch.diameter > 0.0)
      impl_->thinnest = impl_->thinnest > 0.0 ? std::min(impl_->thinnest, batch.diameter) : batch.diameter;
    std::vector<InstanceData> instances;
    instances.reserve(batch.instances.size());
    for (const LoopInstance& inst : batch.instances)
      instances.push_back({{inst.offset.x(), inst.offset.y(), inst.offset.z()},
                           {inst.color.r, inst.color.g, inst.color.b},
                           inst.course});
    GpuMesh m;
    glBindVertexArray(m.vao.get());
    m.vertices = uploadBuffer(GL_ARRAY_BUFFER, vertices);
    constexpr auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
    floatAttribute(0, 3, stride, offsetof(MeshVertex, position), 0);
    floatAttribute(1, 3, stride, offsetof(MeshVertex, normal), 0);
    floatAttribute(2, 1, stride, offsetof(MeshVertex, occlusion), 0);
    floatAttribute(6, 3, stride, offsetof(MeshVertex, tangent), 0);
    floatAttribute(7, 1, stride, offsetof(MeshVertex, fibrePhase), 0);
    m.instances = uploadBuffer(GL_ARRAY_BUFFER, instances);
    constexpr auto istride = static_cast<GLsizei>(sizeof(InstanceData));
    floatAttribute(3, 3, istride, offsetof(InstanceData, offset), 1);
    floatAttribute(4, 3, istride, offsetof(InstanceData, color), 1);
    uintAttribute(5, istride, offsetof(InstanceData, course), 1);
    m.indices = uploadBuffer(GL_ELEMENT_ARRAY_BUFFER, batch.mesh.indices);
    m.indexCount = static_cast<GLsizei>(batch.mesh.indices.size());
    m.instanceCount = static_cast<GLsizei>(instances.size());
    m.grooves = !batch.fibrePhase.empty();
    impl_->meshes.push_back(std::move(m));
  }
  for (const LineSet& set : scene.lines) {
    std::vector<LineVertexData> vertices;
    vertices.reserve(set.vertices.size());
    for (const auto& v : set.vertices)
      vertices.push_back({{v.position.x(), v.position.y(), v.position.z()},
                          {v.color.r, v.color.g, v.color.b},
                          v.course});
    GpuLines l;
    glBindVertexArray(l.vao.get());
    l.vertices = uploadBuffer(GL_ARRAY_BUFFER, vertices);
    constexpr auto stride = static_cast<GLsizei>(sizeof(LineVertexData));
    floatAttribute(0, 3, stride, offsetof(LineVertexData, offset), 0);
    floatAttribute(1, 3, stride, offsetof(LineVertexData, color), 0);
    uintAttribute(2, stride, offsetof(LineVertexData, course), 0);
    l.first.assign(set.first.begin(), set.first.end());
    l.count.assign(set.count.begin(), set.count.end());
    l.width = set.width;
    impl_->lines.push_back(std::move(l));
  }
  for (const MarkerSet& set : scene.markers) {
    std::vector<float> positions;
    positions.reserve(3 * set.positions.size());
    for (const Vec3f& p : set.positions) positions.insert(positions.end(), {p.x(), p.y(), p.z()});
    GpuMarkers m;
    glBindVertexArray(m.vao.get());
    m.vertices = uploadBuffer(GL_ARRAY_BUFFER, positions);
    floatAttribute(0, 3, 3 * sizeof(float), 0, 0);
    m.count = static_cast<GLsizei>(set.positions.size());
    m.color = set.color;
    m.radius = set.radius;
    impl_->markers.push_back(std::move(m));
  }
  if (scene.impostor) {
    const Impostor& imp = *scene.impostor;
    const auto z = static_cast<float>(imp.planeZ);
    const std::vector<float> corners = {
        static_cast<float>(imp.min.x()), static_cast<float>(imp.min.y()), z,
        static_cast<float>(imp.max.x()), static_cast<float>(imp.min.y()), z,
        static_cast<float>(imp.min.x()), static_cast<float>(imp.max.y()), z,
        static_cast<float>(imp.max.x()), static_cast<float>(imp.max.y()), z};
    GpuQuad& quad = impl_->quad.emplace();
    glBindVertexArray(quad.vao.get());
    quad.vertices = uploadBuffer(GL_ARRAY_BUFFER, corners);
    floatAttribute(0, 3, 3 * sizeof(float), 0, 0);
    impl_->impostor = imp;  // only once its quad is there
  }
  impl_->fibres.upload(scene.fibres);
  glBindVertexArray(0);
  impl_->stats.meshesUploaded = static_cast<long>(impl_->meshes.size());
}

void Renderer::draw(const Camera& camera, int width, int height, const Rgb& background) {
  Impl& r = *impl_;
  r.stats.drawCalls = r.stats.instances = r.stats.triangles = r.stats.shadowTriangles = 0;
  r.stats.impostor = false;
  r.stats.shadows = false;
  glDisable(GL_BLEND);
  r.renderShadowMap(camera, width, height, !r.impostor);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // open tube ends show their inside
  if (r.impostor) {
    r.drawImpostor(camera, width, height, background);
    return;
  }
  glViewport(0, 0, width, height);
  glClearColor(background.r, background.g, background.b, 1.0F);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // open tube ends show their inside
  glDisable(GL_BLEND);
  r.drawMeshes(r.meshShaded, camera);
  r.fibres.draw(camera, height, r.stats);
  r.drawLines(r.lineShaded, camera, width, height);
  // Data points are drawn over the lines they sit on, and over lines in front of them.
  glDisable(GL_DEPTH_TEST);
  r.drawMarkers(camera, width, height);
  glEnable(GL_DEPTH_TEST);
}

void Renderer::drawCourseIds(const Camera& camera, int width, int height) {
  Impl& r = *impl_;
  glViewport(0, 0, width, height);
  const std::array<GLuint, 4> zero = {0, 0, 0, 0};
  glClearBufferuiv(GL_COLOR, 0, zero.data());
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  if (r.impostor) return;  // the tile's loops are not where the fabric's are: no ids
  r.drawMeshes(r.meshIds, camera);
  r.fibres.drawIds(camera, height);
  r.drawLines(r.lineIds, camera, width, height);
}

void ImageOptions::validate() const {
  const auto side = [](const char* field, int v) {
    if (v < 1 || v > kMaxImageSide)
      throw InvalidParameterError(field, "must be a whole number of pixels from 1 to " +
                                             std::to_string(kMaxImageSide) + ", got " +
                                             std::to_string(v));
  };
  side("width", width);
  side("height", height);
  if (samples < 1 || samples > 64)
    throw InvalidParameterError("samples", "must be from 1 to 64, got " + std::to_string(samples));
}

Image Renderer::renderImage(const Camera& camera, const ImageOptions& options) {
  options.validate();
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
  if (options.width > maxSize || options.height > maxSize)
    throw InvalidParameterError(options.width > maxSize ? "width" : "height",
                                "this OpenGL driver renders at most " + std::to_string(maxSize) +
                                    " pixels a side");
  GLint maxSamples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  const int samples = std::clamp(options.samples, 1, std::max(1, maxSamples));
  const int w = options.width;
  const int h = options.height;
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);

  Image image;
  image.width = w;
  image.height = h;
  const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
  image.rgba.resize(4 * pixels);
  std::vector<std::uint8_t> rows(4 * pixels);
  {
    // Draw multisampled, resolve into a single-sample buffer, read that back.
    Framebuffer msaa;
    msaa.attach(GL_COLOR_ATTACHMENT0, GL_RGBA8, samples, w, h);
    msaa.attach(GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT24, samples, w, h);
    msaa.check("multisampled colour");
    Framebuffer resolved;
    resolved.attach(GL_COLOR_ATTACHMENT0, GL_RGBA8, 0, w, h);
    resolved.check("resolve");
    glBindFramebuffer(GL_FRAMEBUFFER, msaa.fbo);
    draw(camera, w, h, options.background);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved.fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolved.fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  }
  // GL's rows run bottom-up, the image's top-down.
  const size_t stride = 4 * static_cast<size_t>(w);
  for (int y = 0; y < h; ++y)
    std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(h - 1 - y) * stride),
                stride, image.rgba.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(y) * stride));

  if (options.courseIds) {
    const DrawStatistics shaded = impl_->stats;
    Framebuffer ids;
    ids.attach(GL_COLOR_ATTACHMENT0, GL_R32UI, 0, w, h);
    ids.attach(GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT24, 0, w, h);
    ids.check("course id");
    glBindFramebuffer(GL_FRAMEBUFFER, ids.fbo);
    drawCourseIds(camera, w, h);
    std::vector<std::uint32_t> idRows(pixels);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, idRows.data());
    image.courseIds.resize(pixels);
    const auto row = static_cast<size_t>(w);
    for (int y = 0; y < h; ++y)
      std::copy_n(idRows.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(h - 1 - y) * row), row,
                  image.courseIds.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(y) * row));
    impl_->stats = shaded;  // report the shaded frame, not the id pass
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  if (const GLenum error = glGetError(); error != GL_NO_ERROR)
    throw RenderError("OpenGL error 0x" + [&] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%x", error);
      return std::string(buf);
    }() + " while rendering a " + std::to_string(w) + "×" + std::to_string(h) + " image");
  return image;
}

}  // namespace knitsim::render
