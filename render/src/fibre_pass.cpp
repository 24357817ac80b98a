// Fibre detail in the renderer: the scene's fibre sets and their GL pass (fibre_pass.hpp).

#include "fibre_pass.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "gl_program.hpp"

namespace knitsim::render::detail {

// --- Scene (no GL) -------------------------------------------------------------------------------

void addFibreSets(Scene& scene, const Fabric& fabric, const SceneOptions& options) {
  if (options.view == View::Yarn) {
    const Yarn& y = fabric.courseYarn(0);
    scene.fibres.push_back({straightYarnFibres(fabric, options.yarnLength), y.color, 0});
    return;
  }
  for (CourseFibres& f : fabricFibres(fabric, options.sweep))
    scene.fibres.push_back({std::move(f.fibres), fabric.yarns()[f.yarn].color,
                            static_cast<std::uint32_t>(f.course)});
}

// --- GL ------------------------------------------------------------------------------------------

namespace {

// Each curve point twice, once each side of the ribbon (aSide ±1); the vertex shader turns the
// ribbon to face the camera and widens it to at least a pixel.
const char* const kFibreVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aTangent;
layout(location = 2) in vec3 aNormal;
layout(location = 3) in float aCoverage;
layout(location = 4) in float aSide;
uniform mat4 uView;
uniform mat4 uProjection;
uniform float uHalfWidth;   // mm: half a fibre diameter
uniform float uPixelScale;  // a pixel's size in mm at unit depth
out vec3 vPositionEye;
out vec3 vTangentEye;
out vec3 vNormalEye;
out vec3 vSideEye;
out float vAcross;
out float vAlpha;
void main() {
  vec3 p = (uView * vec4(aPosition, 1.0)).xyz;
  vec3 t = normalize(mat3(uView) * aTangent);
  vec3 side = cross(t, normalize(-p));
  float len = length(side);
  side = len > 1e-4 ? side / len : normalize(cross(t, vec3(0.0, 0.001, 1.0)));
  // At least a pixel wide; the alpha keeps the fibre's true share of the pixel.
  float pixel = uPixelScale * max(-p.z, 1e-6);
  float halfWidth = max(uHalfWidth, 0.5 * pixel);
  p += aSide * halfWidth * side;
  vPositionEye = p;
  vTangentEye = t;
  vNormalEye = mat3(uView) * aNormal;
  vSideEye = side;
  vAcross = aSide;
  vAlpha = aCoverage * uHalfWidth / halfWidth;
  gl_Position = uProjection * vec4(p, 1.0);
}
)";

// The mesh shader's lights (render/src/shaders.cpp), on a thin cylinder: the normal turns across
// the ribbon, so each fibre is rounded and its edges darker; diffuse Lambert for fibres lying on a
// ply, Kajiya-Kay's sin(t, l) for free hairs; the highlight Kajiya-Kay's sin(t, h)^80 along the
// fibre, as the plies have it.
const char* const kFibreFragmentShader = R"(#version 330 core
in vec3 vPositionEye;
in vec3 vTangentEye;
in vec3 vNormalEye;
in vec3 vSideEye;
in float vAcross;
in float vAlpha;
uniform vec3 uColor;
uniform float uHair;  // 1: hairs, 0: fibres on a ply
out vec4 fragColor;
void main() {
  vec3 t = normalize(vTangentEye);
  vec3 v = normalize(-vPositionEye);
  vec3 base = normalize(vNormalEye);
  vec3 facing = normalize(v - dot(v, t) * t);
  float a = clamp(vAcross, -1.0, 1.0);
  vec3 up = normalize(mix(base, facing, uHair));
  vec3 n = normalize(up * sqrt(1.0 - a * a) + vSideEye * a);
  vec3 albedo = pow(uColor, vec3(2.2));
  const vec3 key = normalize(vec3(-0.45, 0.60, 0.66));
  const vec3 fill = normalize(vec3(0.60, -0.30, 0.74));
  float tk = dot(t, key);
  float tf = dot(t, fill);
  float diffuseKey = mix(max(dot(n, key), 0.0), 0.8 * sqrt(max(1.0 - tk * tk, 0.0)), uHair);
  float diffuseFill = mix(max(dot(n, fill), 0.0), 0.8 * sqrt(max(1.0 - tf * tf, 0.0)), uHair);
  vec3 h = normalize(key + v);
  float th = dot(t, h);
  float specular = pow(sqrt(max(1.0 - th * th, 0.0)), 80.0) * 0.10
                 * mix(pow(max(dot(base, h), 0.0), 6.0) * smoothstep(0.0, 0.25, max(dot(base, key), 0.0)),
                       1.0, uHair);
  float sky = 0.5 + 0.5 * n.y;
  vec3 linear = albedo * (0.80 * diffuseKey + 0.28 * diffuseFill) + albedo * mix(0.08, 0.20, sky)
              + vec3(specular);
  fragColor = vec4(pow(linear, vec3(1.0 / 2.2)), clamp(vAlpha, 0.0, 1.0));
}
)";

const char* const kFibreIdFragmentShader = R"(#version 330 core
in float vAlpha;
uniform uint uCourse;
out uint fragCourse;
void main() {
  if (vAlpha < 0.5) discard;
  fragCourse = uCourse + 1u;
}
)";

struct RibbonVertex {
  float position[3];
  float tangent[3];
  float normal[3];
  float coverage;
  float side;
};
static_assert(sizeof(RibbonVertex) == 44);

struct GpuRibbons {
  GlVertexArray vao;
  GlBuffer vertices;
  GlBuffer indices;
  GLsizei indexCount = 0;
  Rgb color;
  std::uint32_t course = 0;
  float halfWidth = 0.0F;
  bool hair = false;
};

void attribute(GLuint location, GLint size, size_t offset) {
  glEnableVertexAttribArray(location);
  glVertexAttribPointer(location, size, GL_FLOAT, GL_FALSE, sizeof(RibbonVertex),
                        reinterpret_cast<const void*>(offset));
}

void setMatrix(GLint location, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(location, 1, GL_FALSE, f.data());
}

}  // namespace

struct FibrePass::Impl {
  Program shaded{"fibre", kFibreVertexShader, nullptr, kFibreFragmentShader};
  Program ids{"fibre id", kFibreVertexShader, nullptr, kFibreIdFragmentShader};
  std::vector<GpuRibbons> ribbons;

  void add(const FibreCurves& curves, const Rgb& color, std::uint32_t course, bool hair) {
    if (curves.segmentCount() == 0) return;
    std::vector<RibbonVertex> vertices;
    vertices.reserve(2 * curves.points.size());
    std::vector<std::uint32_t> indices;
    indices.reserve(6 * curves.segmentCount());
    for (size_t c = 0; c < curves.curveCount(); ++c) {
      const auto base = static_cast<std::uint32_t>(vertices.size());
      for (std::uint32_t i = 0; i < curves.count[c]; ++i) {
        const size_t k = curves.first[c] + i;
        const Vec3f& p = curves.points[k];
        const Vec3f& t = curves.tangents[k];
        const Vec3f& n = curves.normals[k];
        for (const float side : {-1.0F, 1.0F})
          vertices.push_back({{p.x(), p.y(), p.z()}, {t.x(), t.y(), t.z()}, {n.x(), n.y(), n.z()},
                              curves.coverage[k], side});
      }
      for (std::uint32_t i = 0; i + 1 < curves.count[c]; ++i) {
        const std::uint32_t a = base + 2 * i;
        indices.insert(indices.end(), {a, a + 1, a + 2, a + 1, a + 3, a + 2});
      }
    }
    GpuRibbons r;
    glBindVertexArray(r.vao.get());
    glBindBuffer(GL_ARRAY_BUFFER, r.vertices.get());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(RibbonVertex)),
                 vertices.data(), GL_STATIC_DRAW);
    attribute(0, 3, offsetof(RibbonVertex, position));
    attribute(1, 3, offsetof(RibbonVertex, tangent));
    attribute(2, 3, offsetof(RibbonVertex, normal));
    attribute(3, 1, offsetof(RibbonVertex, coverage));
    attribute(4, 1, offsetof(RibbonVertex, side));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.indices.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * 4), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    r.indexCount = static_cast<GLsizei>(indices.size());
    r.color = color;
    r.course = course;
    r.halfWidth = static_cast<float>(0.5 * curves.width);
    r.hair = hair;
    ribbons.push_back(std::move(r));
  }

  void drawAll(const Program& program, const Camera& camera, int height, bool withColour,
               DrawStatistics* stats) {
    program.use();
    setMatrix(program.uniform("uView"), camera.viewMatrix());
    setMatrix(program.uniform("uProjection"), camera.projectionMatrix());
    glUniform1f(program.uniform("uPixelScale"),
                static_cast<float>(2.0 * std::tan(0.5 * camera.verticalFov) / height));
    for (const GpuRibbons& r : ribbons) {
      // Course ids are of the yarns' bodies: their plies and surface fibres, not the hairs.
      if (!withColour && r.hair) continue;
      glUniform1f(program.uniform("uHalfWidth"), r.halfWidth);
      if (withColour) {
        glUniform3f(program.uniform("uColor"), r.color.r, r.color.g, r.color.b);
        glUniform1f(program.uniform("uHair"), r.hair ? 1.0F : 0.0F);
      } else {
        glUniform1ui(program.uniform("uCourse"), r.course);
      }
      glBindVertexArray(r.vao.get());
      glDrawElements(GL_TRIANGLES, r.indexCount, GL_UNSIGNED_INT, nullptr);
      if (stats != nullptr) {
        ++stats->drawCalls;
        stats->triangles += r.indexCount / 3;
      }
    }
    glBindVertexArray(0);
  }
};

FibrePass::FibrePass() = default;
FibrePass::~FibrePass() = default;

void FibrePass::clear() {
  if (impl_) impl_->ribbons.clear();
}

void FibrePass::upload(const std::vector<FibreSet>& sets) {
  clear();
  if (sets.empty()) return;
  if (!impl_) impl_ = std::make_unique<Impl>();  // the programs only once fibres are drawn
  for (const FibreSet& s : sets) {
    impl_->add(s.curves.fibres, s.color, s.course, false);
    impl_->add(s.curves.hairs, s.color, s.course, true);
  }
}

void FibrePass::draw(const Camera& camera, int height, DrawStatistics& stats) {
  if (!impl_ || impl_->ribbons.empty()) return;
  GLint samples = 0;
  glGetIntegerv(GL_SAMPLES, &samples);
  const bool toCoverage = samples > 1;
  glDisable(GL_CULL_FACE);
  if (toCoverage) {
    glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  } else {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
  }
  impl_->drawAll(impl_->shaded, camera, height, true, &stats);
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

void FibrePass::drawIds(const Camera& camera, int height) {
  if (!impl_ || impl_->ribbons.empty()) return;
  impl_->drawAll(impl_->ids, camera, height, false, nullptr);
}

}  // namespace knitsim::render::detail
