#include "knitsim/surface/sweep.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <exception>
#include <limits>
#include <numbers>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>

#include "knitsim/errors.hpp"
#include "../text.hpp"
#include "parallel_pieces.hpp"

namespace knitsim {

namespace {

using std::numbers::pi;

size_t idx(long i) { return static_cast<size_t>(i); }

using detail::numberText;

void requireDiameter(double diameter) {
  if (!std::isfinite(diameter) || diameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0, got " +
                                                     numberText(diameter));
}

void requireSides(int sides) {
  if (sides < kMinSides || sides > kMaxSides)
    throw InvalidParameterError("sides", "must be a whole number from " + std::to_string(kMinSides) +
                                             " to " + std::to_string(kMaxSides) + ", got " +
                                             std::to_string(sides));
}

void requireSamples(int samples) {
  if (samples < kMinSweepSamplesPerLoop || samples > kMaxSweepSamplesPerLoop)
    throw InvalidParameterError("samples_per_loop",
                                "must be a whole number from " +
                                    std::to_string(kMinSweepSamplesPerLoop) + " to " +
                                    std::to_string(kMaxSweepSamplesPerLoop) + ", got " +
                                    std::to_string(samples));
}

// A point of a section outline with its unit outward normal.
struct SectionPoint {
  Vec2 position;
  Vec2 normal;
};

// Lenticular lens of half-width c and half-height s: two arcs of radius R = (c² + s²) / (2s)
// whose centres sit at (0, ∓(R - s)), each spanning ±alpha about the y axis, sin(alpha) = c / R.
struct Lens {
  double c;
  double s;
  double radius;
  double alpha;
};

Lens lens(double halfWidth, double halfHeight) {
  const double r = (halfWidth * halfWidth + halfHeight * halfHeight) / (2.0 * halfHeight);
  // R - s = (c² - s²) / (2s) >= 0 for c >= s; atan2 keeps alpha accurate near π/2 (aspect 1).
  const double below = (halfWidth * halfWidth - halfHeight * halfHeight) / (2.0 * halfHeight);
  return {halfWidth, halfHeight, r, std::atan2(halfWidth, below)};
}

// Area of the lens: two circular segments, each R²·alpha - c·(R - s).
double lensArea(const Lens& l) {
  return 2.0 * (l.radius * l.radius * l.alpha - l.c * (l.radius - l.s));
}

// Height of each shape of unit area-equivalent diameter d = 1 and the given aspect: every shape
// has the circle's area π/4, so its height is sqrt(π/4 / (area of the shape of height 1)).
double unitHeight(CrossSectionShape shape, double aspect) {
  switch (shape) {
    case CrossSectionShape::Circle: return 1.0;
    case CrossSectionShape::Ellipse: return 1.0 / std::sqrt(aspect);
    case CrossSectionShape::Racetrack: return std::sqrt((pi / 4.0) / (aspect - 1.0 + pi / 4.0));
    case CrossSectionShape::Lenticular: return std::sqrt((pi / 4.0) / lensArea(lens(aspect / 2.0, 0.5)));
  }
  return 1.0;
}

// The point at fraction f in [0, 1) of the outline, counter-clockwise from (+w/2, 0).
// Circle and ellipse: f is the fraction of the angle; racetrack and lenticular: of the perimeter.
SectionPoint sectionPoint(CrossSectionShape shape, double aspect, double diameter, double f) {
  const double height = unitHeight(shape, shape == CrossSectionShape::Circle ? 1.0 : aspect) * diameter;
  const double width = (shape == CrossSectionShape::Circle ? 1.0 : aspect) * height;
  switch (shape) {
    case CrossSectionShape::Circle:
    case CrossSectionShape::Ellipse: {
      const double a = width / 2.0;
      const double b = height / 2.0;
      const double t = 2.0 * pi * f;
      return {{a * std::cos(t), b * std::sin(t)}, Vec2(b * std::cos(t), a * std::sin(t)).normalized()};
    }
    case CrossSectionShape::Racetrack: {
      const double rho = height / 2.0;
      const double straight = width - height;
      const double arc = pi * rho;  // one semicircle
      const double perimeter = 2.0 * straight + 2.0 * arc;
      double s = f * perimeter;
      const auto onArc = [&](double cx, double angle) -> SectionPoint {
        const Vec2 n(std::cos(angle), std::sin(angle));
        return {Vec2(cx, 0.0) + rho * n, n};
      };
      if (s < arc / 2.0) return onArc(straight / 2.0, s / rho);
      s -= arc / 2.0;
      if (s < straight) return {{straight / 2.0 - s, rho}, {0.0, 1.0}};
      s -= straight;
      if (s < arc) return onArc(-straight / 2.0, pi / 2.0 + s / rho);
      s -= arc;
      if (s < straight) return {{-straight / 2.0 + s, -rho}, {0.0, -1.0}};
      s -= straight;
      return onArc(straight / 2.0, 1.5 * pi + s / rho);
    }
    case CrossSectionShape::Lenticular: {
      const Lens l = lens(width / 2.0, height / 2.0);
      const double arcLength = 2.0 * l.radius * l.alpha;  // one arc
      const double s = f * 2.0 * arcLength;
      if (s == 0.0) return {{l.c, 0.0}, {1.0, 0.0}};  // a point of the lens: normal on the bisector
      if (s == arcLength) return {{-l.c, 0.0}, {-1.0, 0.0}};
      // Upper arc (centre below the x axis) first, then the lower one.
      const bool upper = s < arcLength;
      const double centreY = upper ? l.s - l.radius : l.radius - l.s;
      const double angle =
          upper ? pi / 2.0 - l.alpha + s / l.radius : 1.5 * pi - l.alpha + (s - arcLength) / l.radius;
      const Vec2 n(std::cos(angle), std::sin(angle));
      return {Vec2(0.0, centreY) + l.radius * n, n};
    }
  }
  return {{0.0, 0.0}, {1.0, 0.0}};
}

std::vector<SectionPoint> sectionPoints(const CrossSection& section, int sides, double diameter) {
  section.validate();
  requireSides(sides);
  requireDiameter(diameter);
  std::vector<SectionPoint> points;
  points.reserve(idx(sides));
  for (int i = 0; i < sides; ++i)
    points.push_back(sectionPoint(section.shape, section.aspect, diameter,
                                  static_cast<double>(i) / static_cast<double>(sides)));
  return points;
}

// Rotates a frame about its tangent by `angle` (right-handed).
void twist(Frame& f, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const Vec3 n = c * f.normal + s * f.binormal;
  f.binormal = -s * f.normal + c * f.binormal;
  f.normal = n;
}

// The sampled period with plain RMF frames: samples + 1 frames, the last at u = 1, where point and
// tangent are set to exactly those of u = 0 moved by the drift.
std::vector<Frame> plainPeriodFrames(const PeriodicCurve& curve, int samples) {
  std::vector<Vec3> points(idx(samples + 1));
  std::vector<Vec3> tangents(idx(samples + 1));
  for (int k = 0; k < samples; ++k) {
    const auto d = curve.derivatives(static_cast<double>(k) / static_cast<double>(samples), 1);
    points[idx(k)] = d[0];
    tangents[idx(k)] = d[1].normalized();
  }
  points[idx(samples)] = points[0] + curve.drift();
  tangents[idx(samples)] = tangents[0];
  // The normal in the fabric plane, so the binormal is z projected onto the normal plane.
  Vec3 first = Vec3::UnitZ().cross(tangents[0]);
  if (first.norm() < 1e-6) first = Vec3::UnitX().cross(tangents[0]);  // tangent along z
  return rotationMinimizingFrames(points, tangents, first);
}

// Angle about the tangent from frame a's normal to frame b's normal (same tangent).
double angleAbout(const Vec3& tangent, const Vec3& from, const Vec3& to) {
  return std::atan2(tangent.dot(from.cross(to)), from.dot(to));
}

// The section's width and height axes at a frame. A circle rides on the RMF, so its vertex lines
// do not twist. A flattened section keeps its width in the fabric plane: its height axis is z
// projected onto the normal plane (where the tangent is along z, the RMF's binormal).
std::pair<Vec3, Vec3> sectionAxes(const Frame& f, const SweepOptions& options) {
  if (options.section.shape == CrossSectionShape::Circle ||
      options.alignment == SectionAlignment::RotationMinimizing)
    return {f.normal, f.binormal};
  const Vec3 width = Vec3::UnitZ().cross(f.tangent);
  if (width.norm() < 1e-9) return {f.normal, f.binormal};
  const Vec3 w = width.normalized();
  return {w, f.tangent.cross(w)};
}

// One loop's ring positions (double) and normals, samples + 1 rings of `sides` points; ring S is
// ring 0 moved by the drift, computed as such so that it matches the next loop's first ring.
struct LoopRings {
  int samples;
  int sides;
  std::vector<Frame> frames;
  std::vector<Vec3> positions;  // ring-major
  std::vector<Vec3f> normals;
};

// The rings of one period of `curve`, sampled `samples` times (S per loop times the loops of the
// period).
LoopRings periodRings(const PeriodicCurve& curve, int samples, double diameter,
                      const SweepOptions& options) {
  options.validate();
  requireDiameter(diameter);
  LoopRings rings{samples, options.sides, periodFrames(curve, samples), {}, {}};
  const auto section = sectionPoints(options.section, options.sides, diameter);
  const size_t s = idx(options.sides);
  rings.positions.resize(idx(rings.samples + 1) * s);
  rings.normals.resize(rings.positions.size());
  for (size_t k = 0; k <= idx(rings.samples); ++k) {
    const Frame& f = rings.frames[k];
    const auto [ax, ay] = sectionAxes(f, options);
    for (size_t i = 0; i < s; ++i) {
      const Vec2& q = section[i].position;
      const Vec2& n = section[i].normal;
      rings.positions[k * s + i] = (k == idx(rings.samples))
                                       ? Vec3(rings.positions[i] + curve.drift())
                                       : Vec3(f.point + q.x() * ax + q.y() * ay);
      rings.normals[k * s + i] = (n.x() * ax + n.y() * ay).normalized().cast<float>();
    }
  }
  return rings;
}

void checkVertexCount(size_t count) {
  if (count > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("the mesh would need " + std::to_string(count) +
                            " vertices, more than 32-bit indices can address; use fewer wales, "
                            "samples per loop or sides");
}

std::uint32_t u32(size_t i) { return static_cast<std::uint32_t>(i); }

// Triangles between consecutive rings of (sides + 1) vertices from `first`, rings r..r+count-1.
void stitchRings(TriangleMesh& mesh, size_t first, size_t ringCount, size_t sides) {
  const size_t stride = sides + 1;
  for (size_t k = 0; k + 1 < ringCount; ++k) {
    for (size_t i = 0; i < sides; ++i) {
      const size_t a = first + k * stride + i;
      const size_t b = a + stride;
      // Counter-clockwise seen from outside: the outline runs counter-clockwise about the tangent.
      mesh.indices.insert(mesh.indices.end(), {u32(a), u32(a + 1), u32(b + 1)});
      mesh.indices.insert(mesh.indices.end(), {u32(a), u32(b + 1), u32(b)});
    }
  }
}

void pushVertex(TriangleMesh& mesh, const Vec3& p, const Vec3f& n, float u, float v) {
  mesh.positions.push_back(p.cast<float>());
  mesh.normals.push_back(n);
  mesh.uvs.emplace_back(u, v);
}

// A UV sphere of radius r at frame f: polar axis the tangent, `sides` meridians, sides/2 bands
// (at least 2), single pole vertices. Open seam (`closed` false): each band ring repeats its first
// vertex for the v seam. Closed: rings of `sides` vertices, the seam kept apart (TriangleMesh's
// seamVertices, seamUvs, uvIndices), the seam copies numbered from `seamBase` (the vertex count of
// the finished mesh).
void addSphere(TriangleMesh& mesh, const Frame& f, const Vec3& offset, double r, int sides, float u,
               bool closed = false, size_t seamBase = 0) {
  const size_t meridians = idx(sides);
  const size_t bands = std::max<size_t>(2, meridians / 2);
  const size_t north = mesh.positions.size();
  const Vec3 centre = f.point + offset;
  const size_t perRing = closed ? meridians : meridians + 1;
  pushVertex(mesh, centre + r * f.tangent, f.tangent.cast<float>(), u, 0.0F);
  const size_t firstSeam = mesh.seamVertices.size();
  for (size_t l = 1; l < bands; ++l) {
    const double theta = pi * static_cast<double>(l) / static_cast<double>(bands);
    if (closed) {
      mesh.seamVertices.push_back(u32(mesh.positions.size()));
      mesh.seamUvs.emplace_back(u, 1.0F);
    }
    for (size_t i = 0; i < perRing; ++i) {
      const double phi = 2.0 * pi * static_cast<double>(i % meridians) / static_cast<double>(meridians);
      const Vec3 n = std::cos(theta) * f.tangent +
                     std::sin(theta) * (std::cos(phi) * f.normal + std::sin(phi) * f.binormal);
      pushVertex(mesh, centre + r * n, n.cast<float>(), u,
                 static_cast<float>(i) / static_cast<float>(meridians));
    }
  }
  const size_t south = mesh.positions.size();
  pushVertex(mesh, centre - r * f.tangent, (-f.tangent).cast<float>(), u, 1.0F);
  const auto ring = [&](size_t l, size_t i) {
    return u32(north + 1 + (l - 1) * perRing + (closed ? i % meridians : i));
  };
  // Corner at ring l's point i; reached across the seam (from point meridians - 1) when `across`.
  const auto corner = [&](size_t l, size_t i, bool across) {
    mesh.indices.push_back(ring(l, i));
    if (closed)
      mesh.uvIndices.push_back(across && i % meridians == 0 ? u32(seamBase + firstSeam + l - 1)
                                                            : ring(l, i));
  };
  const auto pole = [&](size_t v) {
    mesh.indices.push_back(u32(v));
    if (closed) mesh.uvIndices.push_back(u32(v));
  };
  for (size_t i = 0; i < meridians; ++i) {
    const bool across = i + 1 == meridians;
    pole(north), corner(1, i, false), corner(1, i + 1, across);
    for (size_t l = 1; l + 1 < bands; ++l) {
      corner(l, i, false), corner(l + 1, i, false), corner(l + 1, i + 1, across);
      corner(l, i, false), corner(l + 1, i + 1, across), corner(l, i + 1, across);
    }
    pole(south), corner(bands - 1, i + 1, across), corner(bands - 1, i, false);
  }
}

size_t sphereVertexCount(int sides, bool closed = false) {
  const size_t bands = std::max<size_t>(2, idx(sides) / 2);
  return 2 + (bands - 1) * (idx(sides) + (closed ? 0 : 1));
}

// Spheres at `loops` loops' interpolation points along a periodic curve of `periodLoops` loops a
// period, S a loop; `closed`: each sphere closed by index, its uv seam kept apart.
TriangleMesh sphereChain(const PeriodicCurve& curve, long periodLoops, double diameter,
                         const SweepOptions& options, long loops, bool closingSphere,
                         const Vec3& shift, bool closed = false) {
  options.validate();
  requireDiameter(diameter);
  const long s = options.samplesPerLoop * periodLoops;  // spheres a period
  checkVertexCount(idx(s));
  const std::vector<Frame> frames = periodFrames(curve, static_cast<int>(s));
  const long periods = (loops + periodLoops - 1) / periodLoops;
  const long count = loops * options.samplesPerLoop + (closingSphere ? 1 : 0);
  const size_t per = sphereVertexCount(options.sides, closed);
  const size_t total = idx(count) * per;
  // A closed sphere's seam copies, (bands - 1) a sphere, where a format needs them.
  checkVertexCount(closed ? total + idx(count) * (per - 2) / idx(options.sides) : total);
  TriangleMesh mesh;
  mesh.positions.reserve(total);
  mesh.normals.reserve(total);
  mesh.uvs.reserve(total);
  const Vec3 drift = curve.drift();
  for (long g = 0; g < count; ++g) {
    const long j = std::min(g / s, periods - 1);
    const long k = g - j * s;  // k == s only for the closing sphere
    addSphere(mesh, frames[idx(k)], shift + static_cast<double>(j) * drift, diameter / 2.0,
              options.sides,
              static_cast<float>(static_cast<double>(g) / static_cast<double>(options.samplesPerLoop)),
              closed, total);
  }
  return mesh;
}

// One cell's open tube: rings first .. first + samples of `rings`, with its v seam.
TriangleMesh cellMesh(const LoopRings& rings, int first, int samples) {
  const size_t s = idx(rings.sides);
  const size_t ringCount = idx(samples) + 1;
  TriangleMesh mesh;
  mesh.positions.reserve(ringCount * (s + 1));
  mesh.normals.reserve(ringCount * (s + 1));
  mesh.uvs.reserve(ringCount * (s + 1));
  for (size_t k = 0; k < ringCount; ++k) {
    const auto u = static_cast<float>(static_cast<double>(k) / static_cast<double>(samples));
    for (size_t i = 0; i <= s; ++i) {
      const size_t at = (k + idx(first)) * s + i % s;  // i == s repeats point 0: the v seam
      pushVertex(mesh, rings.positions[at], rings.normals[at], u,
                 static_cast<float>(i) / static_cast<float>(s));
    }
  }
  stitchRings(mesh, 0, ringCount, s);
  return mesh;
}

}  // namespace

// --- Names --------------------------------------------------------------------------------------

CrossSectionShape parseCrossSectionShape(std::string_view text) {
  if (text == "circle") return CrossSectionShape::Circle;
  if (text == "ellipse") return CrossSectionShape::Ellipse;
  if (text == "racetrack") return CrossSectionShape::Racetrack;
  if (text == "lenticular") return CrossSectionShape::Lenticular;
  throw InvalidParameterError("cross_section", "must be circle, ellipse, racetrack or lenticular, got '" +
                                                   std::string(text) + "'");
}

std::string_view toString(CrossSectionShape shape) {
  switch (shape) {
    case CrossSectionShape::Circle: return "circle";
    case CrossSectionShape::Ellipse: return "ellipse";
    case CrossSectionShape::Racetrack: return "racetrack";
    case CrossSectionShape::Lenticular: return "lenticular";
  }
  return "unknown";
}

YarnStyle parseYarnStyle(std::string_view text) {
  if (text == "tube") return YarnStyle::Tube;
  if (text == "spheres") return YarnStyle::Spheres;
  throw InvalidParameterError("style", "must be tube or spheres, got '" + std::string(text) + "'");
}

std::string_view toString(YarnStyle style) {
  switch (style) {
    case YarnStyle::Tube: return "tube";
    case YarnStyle::Spheres: return "spheres";
  }
  return "unknown";
}

// --- CrossSection -------------------------------------------------------------------------------

void CrossSection::validate() const {
  switch (shape) {
    case CrossSectionShape::Circle:
    case CrossSectionShape::Ellipse:
    case CrossSectionShape::Racetrack:
    case CrossSectionShape::Lenticular: break;
    default:
      throw InvalidParameterError("cross_section", "unknown shape " +
                                                       std::to_string(static_cast<int>(shape)));
  }
  if (!std::isfinite(aspect) || aspect < 1.0 || aspect > kMaxAspect)
    throw InvalidParameterError("aspect", "must be a finite number from 1 to " +
                                              numberText(kMaxAspect) + " (width / height), got " +
                                              numberText(aspect));
}

std::vector<Vec2> CrossSection::outline(int sides, double diameter) const {
  std::vector<Vec2> out;
  for (const SectionPoint& p : sectionPoints(*this, sides, diameter)) out.push_back(p.position);
  return out;
}

std::vector<Vec2> CrossSection::outlineNormals(int sides, double diameter) const {
  std::vector<Vec2> out;
  for (const SectionPoint& p : sectionPoints(*this, sides, diameter)) out.push_back(p.normal);
  return out;
}

Vec2 CrossSection::extent(double diameter) const {
  validate();
  requireDiameter(diameter);
  const double k = shape == CrossSectionShape::Circle ? 1.0 : aspect;
  const double h = unitHeight(shape, k) * diameter;
  return {k * h, h};
}

double CrossSection::area(double diameter) const {
  const Vec2 e = extent(diameter);
  const double w = e.x();
  const double h = e.y();
  switch (shape) {
    case CrossSectionShape::Circle:
    case CrossSectionShape::Ellipse: return pi * w * h / 4.0;
    case CrossSectionShape::Racetrack: return (w - h) * h + pi * h * h / 4.0;
    case CrossSectionShape::Lenticular: return lensArea(lens(w / 2.0, h / 2.0));
  }
  return 0.0;
}

void SweepOptions::validate() const {
  requireSamples(samplesPerLoop);
  requireSides(sides);
  section.validate();
  if (style != YarnStyle::Tube && style != YarnStyle::Spheres)
    throw InvalidParameterError("style", "unknown style " + std::to_string(static_cast<int>(style)));
  if (alignment != SectionAlignment::FabricPlane &&
      alignment != SectionAlignment::RotationMinimizing)
    throw InvalidParameterError("section_alignment",
                                "unknown alignment " + std::to_string(static_cast<int>(alignment)));
}

// --- Frames -------------------------------------------------------------------------------------

std::vector<Frame> rotationMinimizingFrames(std::span<const Vec3> points,
                                            std::span<const Vec3> tangents, const Vec3& firstNormal) {
  if (points.empty() || points.size() != tangents.size())
    throw InvalidInputError("rotation-minimising frames need as many tangents as points, and at "
                            "least one of each");
  const auto unitTangent = [&](size_t k) {
    const Vec3& t = tangents[k];
    if (!t.allFinite() || !(t.norm() > 0.0))
      throw InvalidInputError("rotation-minimising frames: tangent " + std::to_string(k) +
                              " is zero or not finite");
    return Vec3(t.normalized());
  };
  std::vector<Frame> frames(points.size());
  Vec3 t = unitTangent(0);
  Vec3 r = firstNormal - firstNormal.dot(t) * t;
  if (!r.allFinite() || r.norm() < 1e-9 * std::max(1.0, firstNormal.norm()))
    throw InvalidInputError("rotation-minimising frames: the first normal is parallel to the first "
                            "tangent");
  r.normalize();
  frames[0] = {points[0], t, r, t.cross(r)};
  for (size_t k = 0; k + 1 < points.size(); ++k) {
    const Vec3 tNext = unitTangent(k + 1);
    // Reflection 1, in the plane bisecting the chord: takes x_k to x_{k+1}.
    const Vec3 v1 = points[k + 1] - points[k];
    const double c1 = v1.dot(v1);
    Vec3 rL = r;
    Vec3 tL = t;
    if (c1 > 0.0) {
      rL -= (2.0 / c1) * v1.dot(r) * v1;
      tL -= (2.0 / c1) * v1.dot(t) * v1;
    }
    // Reflection 2, in the plane that takes the reflected tangent onto the next tangent.
    const Vec3 v2 = tNext - tL;
    const double c2 = v2.dot(v2);
    if (c2 > 0.0) rL -= (2.0 / c2) * v2.dot(rL) * v2;
    // Reflections are exact isometries; re-orthonormalise only against rounding.
    r = (rL - rL.dot(tNext) * tNext).normalized();
    t = tNext;
    frames[k + 1] = {points[k + 1], t, r, t.cross(r)};
  }
  return frames;
}

double loopClosingAngle(const LoopCenterline& centerline, int samplesPerLoop) {
  requireSamples(samplesPerLoop);
  const std::vector<Frame> frames = plainPeriodFrames(centerline.curve, samplesPerLoop);
  return angleAbout(frames.front().tangent, frames.front().normal, frames.back().normal);
}

std::vector<Frame> loopFrames(const LoopCenterline& centerline, int samplesPerLoop) {
  requireSamples(samplesPerLoop);
  return periodFrames(centerline.curve, samplesPerLoop);
}

std::vector<Frame> periodFrames(const PeriodicCurve& curve, int samplesPerLoop) {
  if (samplesPerLoop < 1) throw InvalidInputError("periodFrames needs at least one sample");
  std::vector<Frame> frames = plainPeriodFrames(curve, samplesPerLoop);
  const Frame& first = frames.front();
  const double closing = angleAbout(first.tangent, first.normal, frames.back().normal);
  // A twist growing linearly in u undoes the closing angle; the least departure from an RMF that
  // makes the frames periodic (its rate of twist, closing / loop length, is constant).
  for (size_t k = 1; k < frames.size(); ++k)
    twist(frames[k], -closing * static_cast<double>(k) / static_cast<double>(samplesPerLoop));
  Frame& last = frames.back();
  last = {first.point + curve.drift(), first.tangent, first.normal, first.binormal};
  return frames;
}

double minRadiusOfCurvature(const LoopCenterline& centerline, int samples) {
  if (samples < 1)
    throw InvalidParameterError("samples_per_loop",
                                "must be at least 1, got " + std::to_string(samples));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < samples; ++k) {
    const auto d =
        centerline.curve.derivatives(static_cast<double>(k) / static_cast<double>(samples), 2);
    const double speed = d[1].norm();
    const double cross = d[1].cross(d[2]).norm();
    if (cross > 0.0) best = std::min(best, speed * speed * speed / cross);
  }
  return best;
}

// --- Meshes -------------------------------------------------------------------------------------

TriangleMesh sweepLoop(const Fabric& fabric, double diameter, const SweepOptions& options) {
  options.validate();
  requireDiameter(diameter);
  if (options.style == YarnStyle::Spheres)
    return sphereChain(fabric.centerline().curve, 1, diameter, options, 1, false, Vec3::Zero());
  return cellMesh(periodRings(fabric.centerline().curve, options.samplesPerLoop, diameter, options), 0,
                  options.samplesPerLoop);
}

TriangleMesh sweepCell(const Fabric& fabric, int repeatCourse, int slot, int column, double diameter,
                       const SweepOptions& options) {
  options.validate();
  requireDiameter(diameter);
  const auto& paths = fabric.repeatCourse(repeatCourse);
  if (slot < 0 || slot >= static_cast<int>(paths.size()) || column < 0 || column >= fabric.repeatWales())
    throw InvalidInputError("sweepCell: no yarn " + std::to_string(slot) + " at column " +
                            std::to_string(column) + " of repeat course " + std::to_string(repeatCourse));
  const CoursePath& path = paths[idx(slot)];
  const int S = options.samplesPerLoop;
  if (options.style == YarnStyle::Spheres) {
    // The period's spheres of this column: sweep the period and keep the column's share.
    TriangleMesh all = sphereChain(path.curve, path.columns(), diameter, options, path.columns(), false,
                                   Vec3::Zero());
    const size_t per = sphereVertexCount(options.sides);
    const size_t first = idx(column) * idx(S) * per, count = idx(S) * per;
    TriangleMesh mesh;
    mesh.positions.assign(all.positions.begin() + static_cast<long>(first),
                          all.positions.begin() + static_cast<long>(first + count));
    mesh.normals.assign(all.normals.begin() + static_cast<long>(first),
                        all.normals.begin() + static_cast<long>(first + count));
    mesh.uvs.assign(all.uvs.begin() + static_cast<long>(first), all.uvs.begin() + static_cast<long>(first + count));
    for (size_t t = 0; t + 2 < all.indices.size(); t += 3) {
      const std::uint32_t a = all.indices[t];
      if (a < first || a >= first + count) continue;
      for (size_t q = 0; q < 3; ++q) mesh.indices.push_back(all.indices[t + q] - u32(first));
    }
    return mesh;
  }
  return cellMesh(periodRings(path.curve, S * path.columns(), diameter, options), column * S, S);
}

TriangleMesh sweepAlongFrames(std::span<const Frame> frames, double diameter,
                              const SweepOptions& options) {
  options.validate();
  requireDiameter(diameter);
  if (frames.size() < 2) throw InvalidInputError("sweepAlongFrames needs at least two frames");
  const auto section = sectionPoints(options.section, options.sides, diameter);
  const size_t s = idx(options.sides);
  const size_t ringCount = frames.size();
  checkVertexCount(ringCount * (s + 1) + 2 * (s + 1));
  TriangleMesh mesh;
  mesh.positions.reserve(ringCount * (s + 1) + 2 * (s + 1));
  mesh.normals.reserve(mesh.positions.capacity());
  mesh.uvs.reserve(mesh.positions.capacity());
  for (size_t k = 0; k < ringCount; ++k) {
    const auto [ax, ay] = sectionAxes(frames[k], options);
    const auto u = static_cast<float>(static_cast<double>(k) / static_cast<double>(ringCount - 1));
    for (size_t i = 0; i <= s; ++i) {
      const SectionPoint& q = section[i % s];
      pushVertex(mesh, frames[k].point + q.position.x() * ax + q.position.y() * ay,
                 (q.normal.x() * ax + q.normal.y() * ay).normalized().cast<float>(), u,
                 static_cast<float>(i) / static_cast<float>(s));
    }
  }
  stitchRings(mesh, 0, ringCount, s);
  // Flat caps: a centre vertex and a rim repeating the end ring, normals along ∓tangent.
  const auto cap = [&](const Frame& f, size_t ring, bool atEnd) {
    const Vec3f normal = (atEnd ? f.tangent : Vec3(-f.tangent)).cast<float>();
    const size_t c = mesh.positions.size();
    pushVertex(mesh, f.point, normal, atEnd ? 1.0F : 0.0F, 0.5F);
    for (size_t i = 0; i < s; ++i)
      pushVertex(mesh, mesh.positions[ring * (s + 1) + i].cast<double>(), normal, atEnd ? 1.0F : 0.0F,
                 static_cast<float>(i) / static_cast<float>(s));
    for (size_t i = 0; i < s; ++i) {
      const auto a = u32(c + 1 + i);
      const auto b = u32(c + 1 + (i + 1) % s);
      if (atEnd)
        mesh.indices.insert(mesh.indices.end(), {u32(c), a, b});
      else
        mesh.indices.insert(mesh.indices.end(), {u32(c), b, a});
    }
  };
  cap(frames.front(), 0, false);
  cap(frames.back(), ringCount - 1, true);
  return mesh;
}


// --- Courses ------------------------------------------------------------------------------------

struct CourseSweeper::Impl {
  const Fabric& fabric;
  SweepOptions options;
  // Rings per (repeat course, slot, diameter): a handful for any built-in pattern.
  struct Key {
    int row;
    int slot;
    double diameter;
    bool operator==(const Key&) const = default;
  };
  std::vector<std::pair<Key, LoopRings>> ringCache;
  TriangleMesh mesh;
  Key meshKey{-1, -1, -1.0};  // whose normals `mesh` holds; row < 0: nothing swept yet

  const LoopRings& rings(const Key& key) {
    for (const auto& [k, r] : ringCache)
      if (k == key) return r;
    const CoursePath& path = fabric.repeatCourse(key.row)[idx(key.slot)];
    ringCache.emplace_back(key, periodRings(path.curve, options.samplesPerLoop * path.columns(),
                                            key.diameter, options));
    return ringCache.back().second;
  }

  // Tube style, closed by index: rings of `sides` vertices (no repeated seam column), each loop
  // joint one ring shared by the loops on either side, and a flat cap at each fabric edge, a fan
  // from a centre vertex to the end ring itself. The uv seam (v = 1 | 0) is kept apart:
  // seamVertices are the rings' vertex 0, seamUvs their (u, 1), and uvIndices the corners that
  // take it. Repeat p's rings are repeat 0's moved by p·(columns·W); the course's last ring is
  // the last wale's ring S. The layout (rings, then the two cap centres) is fixed, so a course
  // overwrites the previous one's positions and normals in place.
  void tube(int course, int slot) {
    const double diameter = fabric.courseYarn(course, slot).diameter;  // checks the course
    const Key key{course % fabric.repeatCourses(), slot, diameter};
    const LoopRings& r = rings(key);
    const Vec3 shift = fabric.courseOrigin(course);
    const long loops = fabric.wales();
    const long perLoop = options.samplesPerLoop;
    const long samples = r.samples;  // a period's
    const long periods = (loops + fabric.repeatWales() - 1) / fabric.repeatWales();
    const size_t s = idx(r.sides);
    const size_t ringCount = idx(loops * perLoop + 1);
    const size_t tubeVertices = ringCount * s;
    const size_t total = tubeVertices + 2;
    checkVertexCount(total + ringCount);  // the seam's copies, where a format needs them
    const bool fresh = mesh.positions.size() != total;
    const bool newNormals = fresh || !(key == meshKey);
    if (fresh) {
      mesh = TriangleMesh{};
      mesh.positions.resize(total);
      mesh.normals.resize(total);
      mesh.uvs.resize(total);
    }
    const Vec3 drift = fabric.repeatCourse(key.row)[idx(slot)].curve.drift();
    Vec3f* p = mesh.positions.data();
    Vec3f* n = mesh.normals.data();
    Vec2f* uv = mesh.uvs.data();
    for (long g = 0; g < loops * perLoop + 1; ++g) {
      const long j = std::min(g / samples, periods - 1);
      const size_t k = idx(g - j * samples);
      const Vec3 offset = shift + static_cast<double>(j) * drift;
      const Vec3* ring = r.positions.data() + k * s;
      for (size_t i = 0; i < s; ++i) *p++ = (ring[i] + offset).cast<float>();
      if (newNormals) std::copy_n(r.normals.data() + k * s, s, n);
      n += s;
      if (fresh) {
        const auto u = static_cast<float>(static_cast<double>(g) / static_cast<double>(perLoop));
        for (size_t i = 0; i < s; ++i)
          *uv++ = Vec2f(u, static_cast<float>(i) / static_cast<float>(s));
      }
    }
    // The caps' centres; their rims are the end rings. The last wale's end frame is ring
    // (loops·S) of the course, in its period.
    const long lastPeriod = periods - 1;
    const Frame& first = r.frames.front();
    const Frame& last = r.frames[idx(loops * perLoop - lastPeriod * samples)];
    const size_t start = tubeVertices;
    const size_t end = tubeVertices + 1;
    mesh.positions[start] = (first.point + shift).cast<float>();
    mesh.positions[end] = (last.point + shift + static_cast<double>(lastPeriod) * drift).cast<float>();
    mesh.normals[start] = (-first.tangent).cast<float>();
    mesh.normals[end] = last.tangent.cast<float>();
    meshKey = key;
    if (!fresh) return;
    mesh.uvs[start] = Vec2f(0.0F, 0.5F);
    mesh.uvs[end] = Vec2f(static_cast<float>(loops), 0.5F);
    // Seam copy g is ring g's vertex 0 with v = 1.
    mesh.seamVertices.resize(ringCount);
    mesh.seamUvs.resize(ringCount);
    for (size_t g = 0; g < ringCount; ++g) {
      mesh.seamVertices[g] = u32(g * s);
      mesh.seamUvs[g] = Vec2f(mesh.uvs[g * s].x(), 1.0F);
    }
    const size_t triangles = 2 * (ringCount - 1) * s + 2 * s;
    mesh.indices.reserve(3 * triangles);
    mesh.uvIndices.reserve(3 * triangles);
    // A corner at ring g's vertex i; `across`: reached from vertex s - 1, so past the seam.
    const auto corner = [&](size_t g, size_t i, bool across) {
      mesh.indices.push_back(u32(g * s + i % s));
      mesh.uvIndices.push_back(across && i % s == 0 ? u32(total + g) : u32(g * s + i % s));
    };
    const auto centre = [&](size_t c) {
      mesh.indices.push_back(u32(c));
      mesh.uvIndices.push_back(u32(c));
    };
    for (size_t g = 0; g + 1 < ringCount; ++g) {
      for (size_t i = 0; i < s; ++i) {
        // Counter-clockwise seen from outside: the outline runs counter-clockwise about the
        // tangent.
        const bool across = i + 1 == s;
        corner(g, i, false), corner(g, i + 1, across), corner(g + 1, i + 1, across);
        corner(g, i, false), corner(g + 1, i + 1, across), corner(g + 1, i, false);
      }
    }
    const size_t lastRing = ringCount - 1;
    for (size_t i = 0; i < s; ++i) {
      const bool across = i + 1 == s;
      centre(start), corner(0, i + 1, across), corner(0, i, false);
      centre(end), corner(lastRing, i, false), corner(lastRing, i + 1, across);
    }
  }
};

CourseSweeper::CourseSweeper(const Fabric& fabric, const SweepOptions& options)
    : impl_(std::make_unique<Impl>(Impl{fabric, options, {}, {}, {-1, -1, -1.0}})) {
  options.validate();
}
CourseSweeper::CourseSweeper(CourseSweeper&&) noexcept = default;
CourseSweeper::~CourseSweeper() = default;

const TriangleMesh& CourseSweeper::sweep(int course, int slot) {
  Impl& s = *impl_;
  if (s.options.style == YarnStyle::Spheres) {
    const double diameter = s.fabric.courseYarn(course, slot).diameter;  // checks the course
    const CoursePath& path = s.fabric.coursePath(course, slot);
    s.mesh = sphereChain(path.curve, path.columns(), diameter, s.options, s.fabric.wales(), true,
                         s.fabric.courseOrigin(course), true);
    s.meshKey = {-1, -1, -1.0};
    return s.mesh;
  }
  s.tube(course, slot);
  return s.mesh;
}

TriangleMesh CourseSweeper::release() {
  impl_->meshKey = {-1, -1, -1.0};
  return std::exchange(impl_->mesh, TriangleMesh{});
}

TriangleMesh sweepCourse(const Fabric& fabric, int course, const SweepOptions& options, int slot) {
  CourseSweeper sweeper(fabric, options);
  static_cast<void>(sweeper.sweep(course, slot));
  return sweeper.release();
}

std::vector<std::pair<int, int>> courseYarnPieces(const Fabric& fabric) {
  std::vector<std::pair<int, int>> pieces;
  pieces.reserve(idx(fabric.courses()));
  for (int i = 0; i < fabric.courses(); ++i)
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) pieces.emplace_back(i, slot);
  return pieces;
}

std::vector<CourseMesh> sweepFabric(const Fabric& fabric, const SweepOptions& options) {
  options.validate();
  const auto pieces = courseYarnPieces(fabric);
  std::vector<CourseMesh> meshes(pieces.size());
  detail::forEachPiece(pieces.size(), [&](size_t p) {
    const auto [i, slot] = pieces[p];
    meshes[p] = {i, fabric.courseYarnIndex(i, slot), sweepCourse(fabric, i, options, slot), slot};
  });
  return meshes;
}

// --- Seams --------------------------------------------------------------------------------------

TriangleMesh seamSplit(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.positions = mesh.positions;
  out.normals = mesh.normals;
  out.uvs = mesh.uvs;
  if (!mesh.hasSeam()) {
    out.indices = mesh.indices;
    return out;
  }
  const size_t extra = mesh.seamVertices.size();
  out.positions.reserve(mesh.positions.size() + extra);
  out.normals.reserve(mesh.normals.size() + extra);
  out.uvs.reserve(mesh.uvs.size() + extra);
  for (size_t j = 0; j < extra; ++j) {
    const std::uint32_t v = mesh.seamVertices[j];
    out.positions.push_back(mesh.positions[v]);
    out.normals.push_back(mesh.normals[v]);
    out.uvs.push_back(mesh.seamUvs[j]);
  }
  out.indices = mesh.uvIndices;
  return out;
}

// --- Mesh checks --------------------------------------------------------------------------------

std::vector<std::uint32_t> weldedIndices(const TriangleMesh& mesh) {
  struct KeyHash {
    size_t operator()(const std::array<std::uint32_t, 3>& k) const noexcept {
      size_t h = 1469598103934665603ULL;
      for (std::uint32_t v : k) h = (h ^ v) * 1099511628211ULL;
      return h;
    }
  };
  // Bit patterns, with -0 folded onto +0 so that equal coordinates are equal keys.
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0F ? 0.0F : v); };
  std::unordered_map<std::array<std::uint32_t, 3>, std::uint32_t, KeyHash> first;
  first.reserve(mesh.positions.size());
  std::vector<std::uint32_t> remap(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f& p = mesh.positions[v];
    remap[v] = first.try_emplace({bits(p.x()), bits(p.y()), bits(p.z())}, u32(v)).first->second;
  }
  std::vector<std::uint32_t> out(mesh.indices.size());
  for (size_t k = 0; k < out.size(); ++k) out[k] = remap[mesh.indices[k]];
  return out;
}

double signedVolume(const TriangleMesh& mesh) {
  double six = 0.0;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Vec3 a = mesh.positions[mesh.indices[t]].cast<double>();
    const Vec3 b = mesh.positions[mesh.indices[t + 1]].cast<double>();
    const Vec3 c = mesh.positions[mesh.indices[t + 2]].cast<double>();
    six += a.dot(b.cross(c));
  }
  return six / 6.0;
}

}  // namespace knitsim
