#include "knitsim/surface/ply.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>

#include "knitsim/errors.hpp"
#include "../text.hpp"
#include "parallel_pieces.hpp"

namespace knitsim {

namespace {

using std::numbers::pi;

size_t idx(long i) { return static_cast<size_t>(i); }

using detail::numberText;

// A twist direction's sense of rotation about the tangent: Z is a right-handed helix.
double handedness(TwistDirection d) { return d == TwistDirection::Z ? 1.0 : -1.0; }

// The ply tube's options: a circle with the yarn's sides scaled to the ply's perimeter.
SweepOptions plyOptions(const SweepOptions& yarn, const PlyLayout& layout, double yarnDiameter) {
  SweepOptions o = yarn;
  o.style = YarnStyle::Tube;
  o.section = CrossSection{};
  const double scale = layout.plies > 1 ? layout.plyDiameter / yarnDiameter : 1.0;
  int sides = static_cast<int>(std::ceil(yarn.sides * scale));
  sides = std::clamp(sides + sides % 2, std::min(6, yarn.sides), yarn.sides);
  o.sides = sides;
  return o;
}

// A start phase per course that does not line courses up: the golden ratio's multiples mod 1.
double courseStartPhase(int course, int plies) {
  const double f = std::fmod(0.6180339887498949 * static_cast<double>(course), 1.0);
  return 2.0 * pi * f / static_cast<double>(std::max(1, plies));
}

}  // namespace

YarnDetail parseYarnDetail(std::string_view text) {
  if (text == "tube") return YarnDetail::Tube;
  if (text == "ply") return YarnDetail::Ply;
  if (text == "fibre") return YarnDetail::Fibre;
  throw InvalidParameterError("detail", "must be tube, ply or fibre, got '" + std::string(text) + "'");
}

std::string_view toString(YarnDetail detail) {
  switch (detail) {
    case YarnDetail::Ply: return "ply";
    case YarnDetail::Fibre: return "fibre";
    case YarnDetail::Tube: break;
  }
  return "tube";
}

PlyLayout plyLayout(int plies, double yarnDiameter) {
  if (plies < 1 || plies > kMaxYarnPlies)
    throw InvalidParameterError("plies", "must be a whole number from 1 to " +
                                             std::to_string(kMaxYarnPlies) + ", got " +
                                             std::to_string(plies));
  if (!std::isfinite(yarnDiameter) || yarnDiameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0, got " +
                                                     numberText(yarnDiameter));
  if (plies == 1) return {1, yarnDiameter, 0.0};
  const double sine = std::sin(pi / static_cast<double>(plies));
  const double dp = yarnDiameter * sine / (1.0 + sine);
  return {plies, dp, dp / (2.0 * sine)};
}

double plyPhase(const PlyTwist& twist, int plies, int ply, double arcLength) {
  return twist.startPhase + 2.0 * pi * static_cast<double>(ply) / static_cast<double>(plies) +
         handedness(twist.direction) * 2.0 * pi * twist.turnsPerMm * arcLength;
}

std::vector<double> frameArcLengths(std::span<const Frame> frames) {
  std::vector<double> s(frames.size(), 0.0);
  for (size_t k = 1; k < frames.size(); ++k)
    s[k] = s[k - 1] + (frames[k].point - frames[k - 1].point).norm();
  return s;
}

PlyCentrelines plyCentrelines(std::span<const Frame> frames, std::span<const double> arcLength,
                              const PlyLayout& layout, const PlyTwist& twist) {
  if (frames.size() != arcLength.size() || frames.size() < 2)
    throw InvalidInputError("plyCentrelines needs an arc length per frame and at least two frames");
  const size_t n = frames.size();
  PlyCentrelines out;
  out.points.resize(idx(layout.plies));
  out.tangents.resize(idx(layout.plies));
  for (int k = 0; k < layout.plies; ++k) {
    std::vector<Vec3>& p = out.points[idx(k)];
    p.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double theta = plyPhase(twist, layout.plies, k, arcLength[i]);
      const Frame& f = frames[i];
      p[i] = f.point + layout.helixRadius * (std::cos(theta) * f.normal + std::sin(theta) * f.binormal);
    }
    std::vector<Vec3>& t = out.tangents[idx(k)];
    t.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 d = p[std::min(i + 1, n - 1)] - p[i == 0 ? 0 : i - 1];
      t[i] = d.norm() > 0.0 ? Vec3(d.normalized()) : frames[i].tangent;
    }
  }
  return out;
}

std::vector<Frame> straightYarnFrames(double lengthMm, int samples) {
  if (!std::isfinite(lengthMm) || lengthMm <= 0.0)
    throw InvalidParameterError("yarn_length", "must be a finite length in mm greater than 0, got " +
                                                   numberText(lengthMm));
  if (samples < 1) throw InvalidInputError("straightYarnFrames needs at least one sample");
  std::vector<Frame> frames(idx(samples) + 1);
  for (int k = 0; k <= samples; ++k)
    frames[idx(k)] = {Vec3(lengthMm * k / samples, 0.0, 0.0), Vec3::UnitX(), Vec3::UnitY(),
                      Vec3::UnitZ()};
  return frames;
}

std::vector<std::vector<Frame>> plyFrames(std::span<const Frame> frames, const PlyLayout& layout,
                                          const PlyTwist& twist) {
  const double yarnDiameter = layout.plies > 1 ? layout.plyDiameter + 2.0 * layout.helixRadius
                                               : layout.plyDiameter;
  const std::vector<double> s = frameArcLengths(frames);
  const PlyCentrelines lines = plyCentrelines(frames, s, layout, twist);
  std::vector<std::vector<Frame>> out;
  out.reserve(idx(layout.plies));
  for (int k = 0; k < layout.plies; ++k) {
    const auto& p = lines.points[idx(k)];
    // Each ply's own rotation-minimising frames, starting from the direction away from the yarn's
    // axis (perpendicular to the ply's tangent up to the helix angle; the RMF projects it).
    Vec3 outward = p.front() - frames.front().point;
    if (outward.norm() < 1e-12 * std::max(1.0, yarnDiameter)) outward = frames.front().normal;
    out.push_back(rotationMinimizingFrames(p, lines.tangents[idx(k)], outward));
  }
  return out;
}

std::vector<TriangleMesh> sweepPlies(std::span<const Frame> frames, const PlyLayout& layout,
                                     const PlyTwist& twist, const SweepOptions& options) {
  const double yarnDiameter = layout.plies > 1 ? layout.plyDiameter + 2.0 * layout.helixRadius
                                               : layout.plyDiameter;
  const SweepOptions ply = plyOptions(options, layout, yarnDiameter);
  std::vector<TriangleMesh> meshes;
  meshes.reserve(idx(layout.plies));
  for (const std::vector<Frame>& f : plyFrames(frames, layout, twist))
    meshes.push_back(sweepAlongFrames(f, layout.plyDiameter, ply));
  return meshes;
}

double courseLoopLength(const Fabric& fabric, int course, int slot) {
  const CoursePath& path = fabric.coursePath(course, slot);
  const int columns = path.columns();
  const int n = 32 * columns;
  double length = 0.0;
  for (int k = 0; k < n; ++k)
    length += (path.curve.point((k + 1.0) / n) - path.curve.point(static_cast<double>(k) / n)).norm();
  return length / columns;
}

CourseYarnFrames courseYarnFrames(const Fabric& fabric, int course, int slot, int perLoop,
                                  const ResolvedYarn& yarn) {
  const Yarn& y = fabric.courseYarn(course, slot);  // checks the course and slot
  const CoursePath& path = fabric.coursePath(course, slot);
  const int columns = path.columns();
  perLoop = std::clamp(perLoop, kMinSweepSamplesPerLoop, kMaxSweepSamplesPerLoop);
  const long samples = long{perLoop} * columns;  // a period's
  const std::vector<Frame> period = periodFrames(path.curve, static_cast<int>(samples));
  const long loops = fabric.wales();
  const long periods = (loops + columns - 1) / columns;
  const Vec3 shift = fabric.courseOrigin(course);
  const Vec3 drift = path.curve.drift();
  CourseYarnFrames out;
  out.frames.resize(idx(loops * perLoop + 1));
  for (long g = 0; g < loops * perLoop + 1; ++g) {
    const long j = std::min(g / samples, periods - 1);
    Frame f = period[idx(g - j * samples)];
    f.point += shift + static_cast<double>(j) * drift;
    out.frames[idx(g)] = f;
  }
  out.layout = plyLayout(yarn.plies, y.diameter);
  out.twist = PlyTwist{yarn.twistPerMetre / 1000.0, yarn.direction, courseStartPhase(course, yarn.plies)};
  out.loopLength = courseLoopLength(fabric, course, slot);
  return out;
}

std::vector<CourseMesh> sweepCoursePlies(const Fabric& fabric, int course, int slot,
                                         const SweepOptions& options, const ResolvedYarn& yarn) {
  options.validate();
  // Rings a loop: the asked ones, or kPlyRingsPerTurn a turn of the twist (one loop's centreline
  // is about its stitch length long).
  const double turnsPerLoop = yarn.twistPerMetre / 1000.0 * courseLoopLength(fabric, course, slot);
  const int perLoop =
      std::max(options.samplesPerLoop, static_cast<int>(std::ceil(kPlyRingsPerTurn * turnsPerLoop)));
  const CourseYarnFrames laid = courseYarnFrames(fabric, course, slot, perLoop, yarn);
  std::vector<CourseMesh> out;
  for (TriangleMesh& mesh : sweepPlies(laid.frames, laid.layout, laid.twist, options))
    out.push_back({course, fabric.courseYarnIndex(course, slot), std::move(mesh), slot});
  return out;
}

std::vector<CourseMesh> sweepFabricPlies(const Fabric& fabric, const SweepOptions& options) {
  options.validate();
  const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
  const auto pieces = courseYarnPieces(fabric);
  std::vector<std::vector<CourseMesh>> meshes(pieces.size());
  detail::forEachPiece(pieces.size(), [&](size_t p) {
    meshes[p] = sweepCoursePlies(fabric, pieces[p].first, pieces[p].second, options, yarn);
  });
  std::vector<CourseMesh> out;
  for (auto& piece : meshes)
    for (CourseMesh& m : piece) out.push_back(std::move(m));
  return out;
}

}  // namespace knitsim
