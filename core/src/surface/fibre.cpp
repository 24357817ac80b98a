#include "knitsim/surface/fibre.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "knitsim/errors.hpp"
#include "knitsim/spec/spec.hpp"
#include "parallel_pieces.hpp"

namespace knitsim {

namespace {

using std::numbers::pi;

double handedness(TwistDirection d) { return d == TwistDirection::Z ? 1.0 : -1.0; }

TwistDirection opposite(TwistDirection d) {
  return d == TwistDirection::Z ? TwistDirection::S : TwistDirection::Z;
}

// A small deterministic generator (splitmix64): the same numbers on every platform and standard
// library, unlike std::uniform_real_distribution.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  //! Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  //! Exponential with the given mean.
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }

 private:
  std::uint64_t state_;
};

std::uint64_t pieceSeed(int course, int slot) {
  const auto c = static_cast<std::uint64_t>(static_cast<std::uint32_t>(course));
  const auto k = static_cast<std::uint64_t>(static_cast<std::uint32_t>(slot));
  return std::uint64_t{0x6b6e697473696d} ^ (c << 20) ^ k;
}

// A unit vector at right angles to `t`.
Vec3 perpendicular(const Vec3& t) {
  const Vec3 a = std::abs(t.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return t.cross(a).normalized();
}

void pushPoint(FibreCurves& c, const Vec3& p, const Vec3& normal, double coverage) {
  c.points.push_back(p.cast<float>());
  c.normals.push_back(normal.cast<float>());
  c.coverage.push_back(static_cast<float>(std::clamp(coverage, 0.0, 1.0)));
}

// Closes the curve begun at `first`: its tangents by differences (central inside, one-sided at the
// ends), its normals made perpendicular to them. Curves of fewer than two points are dropped.
void finishCurve(FibreCurves& c, size_t first) {
  const size_t n = c.points.size() - first;
  if (n < 2) {
    c.points.resize(first);
    c.normals.resize(first);
    c.coverage.resize(first);
    return;
  }
  c.tangents.resize(c.points.size());
  for (size_t i = 0; i < n; ++i) {
    const Vec3f d = c.points[first + std::min(i + 1, n - 1)] - c.points[first + (i == 0 ? 0 : i - 1)];
    Vec3f t = d.norm() > 0.0F ? Vec3f(d.normalized()) : Vec3f::UnitX();
    c.tangents[first + i] = t;
    Vec3f& nrm = c.normals[first + i];
    Vec3f q = nrm - nrm.dot(t) * t;
    if (q.norm() < 1e-6F) q = perpendicular(t.cast<double>()).cast<float>();
    nrm = q.normalized();
  }
  c.first.push_back(static_cast<std::uint32_t>(first));
  c.count.push_back(static_cast<std::uint32_t>(n));
}

// Index of the first arc length >= s.
size_t lowerIndex(const std::vector<double>& arc, double s) {
  return static_cast<size_t>(std::lower_bound(arc.begin(), arc.end(), s) - arc.begin());
}

// The outer layer of one ply's fibres (ideal migration, see fibre.hpp) on its frames.
void plyFibres(FibreCurves& out, std::span<const Frame> ply, const std::vector<double>& arc,
               const FibreStructure& st, Random& random) {
  const double radius = 0.5 * st.plyDiameter;
  const double df = st.fibreDiameter;
  const double sigma = handedness(st.direction);
  const double lm = st.migrationPeriod;
  const double length = arc.back();
  // A fibre shows while sqrt(ρ²/R²) > 1 - df/R: ρ²/R² above u0, for (1 - u0) of each period.
  const double depth = std::min(1.0, df / radius);
  const double u0 = (1.0 - depth) * (1.0 - depth);
  const double half = 0.5 * (1.0 - u0) * lm;
  const int n = st.drawnFibresPerPly;
  for (int f = 0; f < n; ++f) {
    const double phase0 = 2.0 * pi * (f + random.uniform()) / n;
    const double migration = random.uniform();
    // Visits: ρ²/R² peaks at s = (k + migration) Lm.
    const long kFirst = static_cast<long>(std::floor(-half / lm - migration));
    const long kLast = static_cast<long>(std::ceil((length + half) / lm - migration));
    for (long k = kFirst; k <= kLast; ++k) {
      const double centre = (static_cast<double>(k) + migration) * lm;
      const double from = std::max(0.0, centre - half), to = std::min(length, centre + half);
      if (to <= from) continue;
      const size_t start = out.points.size();
      for (size_t i = lowerIndex(arc, from); i < arc.size() && arc[i] <= to; ++i) {
        const double s = arc[i];
        const double u = std::clamp(1.0 - 2.0 * std::abs(s - centre) / lm, 0.0, 1.0);
        const double rho = radius * std::sqrt(u) + 0.5 * df;
        const double phi = phase0 + sigma * 2.0 * pi * st.twistPerMm * s;
        const Frame& fr = ply[i];
        const Vec3 radial = std::cos(phi) * fr.normal + std::sin(phi) * fr.binormal;
        pushPoint(out, fr.point + rho * radial, radial, (rho - (radius - 0.5 * df)) / df);
      }
      finishCurve(out, start);
    }
  }
}

// Hairs along the yarn's frames: a Poisson process of `hairiness` a mm.
void yarnHairs(FibreCurves& out, std::span<const Frame> frames, const std::vector<double>& arc,
               const FibreStructure& st, Random& random) {
  if (!(st.hairiness > 0.0) || !(st.hairLengthMm > 0.0)) return;
  const double length = arc.back();
  const double envelope = 0.5 * st.yarnDiameter;
  const double alpha = std::atan(2.0 * pi * envelope * st.outsideTwistPerMm);  // surface helix
  const double sigma = handedness(st.outsideDirection);
  for (double s = random.exponential(1.0 / st.hairiness); s < length;
       s += random.exponential(1.0 / st.hairiness)) {
    const double psi = random.uniform(0.0, 2.0 * pi);
    const double hairLength = random.exponential(st.hairLengthMm);
    const double tilt = random.uniform(15.0, 60.0) * pi / 180.0;
    const double curl = random.uniform(0.0, 1.2);
    const double twirl = random.uniform(-1.0, 1.0);
    const bool backward = random.uniform() < 0.5;  // the leading or the trailing end of a fibre
    const double spin = random.uniform(0.0, 2.0 * pi);
    // The frame at s, between the two frames around it.
    const size_t hi = std::clamp<size_t>(lowerIndex(arc, s), 1, arc.size() - 1);
    const double span = arc[hi] - arc[hi - 1];
    const double w = span > 0.0 ? (s - arc[hi - 1]) / span : 0.0;
    const Frame& a = frames[hi - 1];
    const Frame& b = frames[hi];
    const Vec3 centre = (1.0 - w) * a.point + w * b.point;
    const Vec3 tangent = ((1.0 - w) * a.tangent + w * b.tangent).normalized();
    Vec3 normal = (1.0 - w) * a.normal + w * b.normal;
    normal = (normal - normal.dot(tangent) * tangent).normalized();
    const Vec3 binormal = tangent.cross(normal);
    const Vec3 radial = std::cos(psi) * normal + std::sin(psi) * binormal;
    const Vec3 around = -std::sin(psi) * normal + std::cos(psi) * binormal;
    Vec3 along = std::cos(alpha) * tangent + sigma * std::sin(alpha) * around;
    if (backward) along = -along;
    const Vec3 direction = std::cos(tilt) * along + std::sin(tilt) * radial;
    // The curl bends it in a plane through its direction, never back into the yarn.
    const Vec3 side0 = perpendicular(direction);
    const Vec3 side1 = direction.cross(side0);
    Vec3 bend = std::cos(spin) * side0 + std::sin(spin) * side1;
    if (bend.dot(radial) < 0.0) bend = -bend;
    const Vec3 twist = direction.cross(bend);
    const Vec3 base = centre + envelope * radial;
    const int steps = std::clamp(static_cast<int>(std::ceil(hairLength / 0.05)), 3, 24);
    const size_t start = out.points.size();
    for (int k = 0; k <= steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      // A bend and an S-shaped twirl out of its plane: hairs are crimped, not straight.
      const Vec3 p = base + hairLength * (t * direction + 0.5 * curl * t * t * bend +
                                          twirl * t * t * (1.0 - t) * twist);
      // Tips are thinner than the fibre: the coverage tapers to a quarter.
      pushPoint(out, p, radial, 1.0 - 0.75 * t);
    }
    finishCurve(out, start);
  }
}

}  // namespace

std::size_t FibreCurves::segmentCount() const noexcept {
  std::size_t n = 0;
  for (const std::uint32_t c : count) n += c > 0 ? c - 1 : 0;
  return n;
}

void FibreCurves::append(const FibreCurves& other) {
  const auto base = static_cast<std::uint32_t>(points.size());
  if (points.empty()) width = other.width;
  points.insert(points.end(), other.points.begin(), other.points.end());
  tangents.insert(tangents.end(), other.tangents.begin(), other.tangents.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  coverage.insert(coverage.end(), other.coverage.begin(), other.coverage.end());
  for (const std::uint32_t f : other.first) first.push_back(base + f);
  count.insert(count.end(), other.count.begin(), other.count.end());
}

FibreStructure fibreStructure(const FabricSpec& spec, const ResolvedYarn& yarn, double yarnDiameter) {
  if (!std::isfinite(yarnDiameter) || yarnDiameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0");
  const PlyLayout layout = plyLayout(yarn.plies, yarnDiameter);
  FibreStructure st;
  st.fibresPerPly = yarn.fibresPerPly;
  st.drawnFibresPerPly = std::min(yarn.fibresPerPly, kMaxDrawnFibresPerPly);
  st.plyDiameter = layout.plyDiameter;
  st.yarnDiameter = yarnDiameter;
  st.fibreDiameter = layout.plyDiameter * std::sqrt(kFibrePackingFraction / st.drawnFibresPerPly);
  st.outsideTwistPerMm = yarn.twistPerMetre / 1000.0;
  st.outsideDirection = yarn.direction;
  if (yarn.plies > 1) {
    const YarnPreset& preset = yarnPreset(spec.yarnStructure.preset.empty() ? "ring-cotton"
                                                                            : spec.yarnStructure.preset);
    // The singles' own twist, on the singles' count: Z singles plied S and the other way round.
    const double singlesTex = yarn.tex / yarn.plies;
    st.twistPerMm = (preset.twistPerMetre > 0.0 ? preset.twistPerMetre
                     : singlesTex > 0.0 ? preset.singlesTwistFactor * std::sqrt(1000.0 / singlesTex)
                                        : 0.0) /
                    1000.0;
    st.direction = opposite(yarn.direction);
  } else {
    st.twistPerMm = yarn.twistPerMetre / 1000.0;
    st.direction = yarn.direction;
  }
  const double limit = std::tan(kMaxSurfaceHelixDegrees * pi / 180.0) / (pi * layout.plyDiameter);
  st.twistPerMm = std::min(st.twistPerMm, limit);
  // Without twist the fibres still migrate, over a period of the order of the ply's turn or 20 ply
  // diameters.
  st.migrationPeriod = st.twistPerMm > 0.0 ? kMigrationTurns / st.twistPerMm : 20.0 * layout.plyDiameter;
  st.hairiness = yarn.hairiness;
  st.hairLengthMm = yarn.hairLengthMm;
  return st;
}

YarnFibres fibresAlongFrames(std::span<const Frame> frames, const PlyLayout& layout,
                             const PlyTwist& plyTwist, const FibreStructure& structure,
                             std::uint64_t seed) {
  if (frames.size() < 2) throw InvalidInputError("fibresAlongFrames needs at least two frames");
  YarnFibres out;
  out.fibres.width = structure.fibreDiameter;
  out.hairs.width = structure.fibreDiameter;
  Random random(seed);
  const std::vector<std::vector<Frame>> plies = plyFrames(frames, layout, plyTwist);
  for (const std::vector<Frame>& ply : plies)
    plyFibres(out.fibres, ply, frameArcLengths(ply), structure, random);
  Random hairRandom(seed ^ 0x68616972ULL);
  yarnHairs(out.hairs, frames, frameArcLengths(frames), structure, hairRandom);
  return out;
}

int fibreSamplesPerLoop(const FibreStructure& structure, double plyTwistPerMm, double loopLength,
                        int samplesPerLoop) {
  const double fibreTurns = structure.twistPerMm * loopLength;
  const double plyTurns = plyTwistPerMm * loopLength;
  const double needed = std::max(kFibreSamplesPerTurn * fibreTurns, kPlyRingsPerTurn * plyTurns);
  return std::clamp(std::max(samplesPerLoop, static_cast<int>(std::ceil(needed))),
                    kMinSweepSamplesPerLoop, kMaxSweepSamplesPerLoop);
}

CourseFibres courseFibres(const Fabric& fabric, int course, int slot, const SweepOptions& options,
                          const ResolvedYarn& yarn) {
  options.validate();
  const Yarn& y = fabric.courseYarn(course, slot);
  const FibreStructure st = fibreStructure(fabric.spec(), yarn, y.diameter);
  const int perLoop = fibreSamplesPerLoop(st, yarn.twistPerMetre / 1000.0,
                                          courseLoopLength(fabric, course, slot), options.samplesPerLoop);
  const CourseYarnFrames laid = courseYarnFrames(fabric, course, slot, perLoop, yarn);
  CourseFibres out;
  out.course = course;
  out.slot = slot;
  out.yarn = fabric.courseYarnIndex(course, slot);
  out.fibres = fibresAlongFrames(laid.frames, laid.layout, laid.twist, st, pieceSeed(course, slot));
  return out;
}

std::vector<CourseFibres> fabricFibres(const Fabric& fabric, const SweepOptions& options) {
  options.validate();
  const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
  const auto pieces = courseYarnPieces(fabric);
  std::vector<CourseFibres> out(pieces.size());
  detail::forEachPiece(pieces.size(), [&](size_t p) {
    out[p] = courseFibres(fabric, pieces[p].first, pieces[p].second, options, yarn);
  });
  return out;
}

YarnFibres straightYarnFibres(const Fabric& fabric, double lengthMm) {
  const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
  const Yarn& y = fabric.courseYarn(0);
  const FibreStructure st = fibreStructure(fabric.spec(), yarn, y.diameter);
  const int samples = std::clamp(
      fibreSamplesPerLoop(st, yarn.twistPerMetre / 1000.0, lengthMm, 64), 2, 1 << 18);
  const std::vector<Frame> frames = straightYarnFrames(lengthMm, samples);
  const PlyTwist twist{yarn.twistPerMetre / 1000.0, yarn.direction, 0.0};
  return fibresAlongFrames(frames, plyLayout(yarn.plies, y.diameter), twist, st, pieceSeed(0, 0));
}

TriangleMesh fibreRibbons(const FibreCurves& curves) {
  TriangleMesh mesh;
  const size_t n = curves.points.size();
  mesh.positions.reserve(2 * n);
  mesh.normals.reserve(2 * n);
  mesh.uvs.reserve(2 * n);
  mesh.indices.reserve(6 * curves.segmentCount());
  const auto half = static_cast<float>(0.5 * curves.width);
  for (size_t c = 0; c < curves.curveCount(); ++c) {
    const std::uint32_t first = curves.first[c];
    const std::uint32_t count = curves.count[c];
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    for (std::uint32_t i = 0; i < count; ++i) {
      const size_t k = first + i;
      const Vec3f side = curves.tangents[k].cross(curves.normals[k]).normalized();
      const float u = count > 1 ? static_cast<float>(i) / static_cast<float>(count - 1) : 0.0F;
      for (const float sign : {-1.0F, 1.0F}) {
        mesh.positions.push_back(curves.points[k] + sign * half * side);
        mesh.normals.push_back(curves.normals[k]);
        mesh.uvs.emplace_back(u, sign < 0.0F ? 0.0F : 1.0F);
      }
    }
    // Counter-clockwise seen from the normal's side: (t, side, n) with side = t × n.
    for (std::uint32_t i = 0; i + 1 < count; ++i) {
      const std::uint32_t a = base + 2 * i;  // -side
      const std::uint32_t b = a + 1;         // +side
      const std::uint32_t c2 = a + 2;
      const std::uint32_t d = a + 3;
      mesh.indices.insert(mesh.indices.end(), {a, b, c2, b, d, c2});
    }
  }
  return mesh;
}

}  // namespace knitsim
