#include "knitsim/mechanics/relax.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/geometry/clearance.hpp"
#include "knitsim/geometry/loop_length.hpp"

namespace knitsim {

namespace {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

size_t idx(int i) {
  return static_cast<size_t>(i);
}

// The free coordinates: (x, y, z) of the first point of each mirror pair (its partner takes
// (-x, y, z)), then (y, z) of P4. A pair's coordinate is scaled by √2 so that |y|² is the sum of
// squared displacements over all 17 points.
constexpr int kVariables = 3 * static_cast<int>(kMirrorPairs.size()) + 2;
const double kPairScale = 1.0 / std::numbers::sqrt2;

// Without the symmetry (a yarn too thick for the symmetric loop, see relaxLoop): (x, y, z) of
// every point but the joints P0 and P8, in id order.
constexpr std::array<int, 15> kFreePoints = {1, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16};
constexpr int kFreeVariables = 3 * static_cast<int>(kFreePoints.size());

LoopDisplacements toDisplacements(const VecX& y, const LoopDisplacements& start) {
  LoopDisplacements d = start;
  if (y.size() == kFreeVariables) {
    for (size_t k = 0; k < kFreePoints.size(); ++k) {
      const Eigen::Index base = static_cast<Eigen::Index>(3 * k);
      d[idx(kFreePoints[k])] += Vec3(y[base], y[base + 1], y[base + 2]);
    }
    return d;
  }
  for (size_t p = 0; p < kMirrorPairs.size(); ++p) {
    const Eigen::Index base = static_cast<Eigen::Index>(3 * p);
    const Vec3 v = kPairScale * Vec3(y[base], y[base + 1], y[base + 2]);
    d[idx(kMirrorPairs[p][0])] += v;
    d[idx(kMirrorPairs[p][1])] += Vec3(-v.x(), v.y(), v.z());
  }
  d[4] += Vec3(0.0, y[kVariables - 2], y[kVariables - 1]);
  return d;
}

// Extents of one period's control points: the loop lies in their hull.
Vec3 hullExtent(const PeriodicCurve& curve) {
  Vec3 lo = curve.controlPoint(-curve.degree() - 1);
  Vec3 hi = lo;
  for (long k = -curve.degree() - 1; k <= curve.periodSize() + curve.degree(); ++k) {
    lo = lo.cwiseMin(curve.controlPoint(k));
    hi = hi.cwiseMax(curve.controlPoint(k));
  }
  return hi - lo;
}

// A close pair of yarn stretches: loop (0, 0) at u and course `course` at v (v's whole part is
// the wale), a local minimum of the distance between them.
struct NearPair {
  long course = 0;
  double u = 0.0;
  double v = 0.0;
  double distance = 0.0;
};

Vec3 courseShift(long course, double c) {
  return {0.0, static_cast<double>(course) * c, 0.0};
}

double pairDistance(const PeriodicCurve& curve, double c, const NearPair& p) {
  return (curve.point(p.u) - curve.point(p.v) - courseShift(p.course, c)).norm();
}

// Newton's method in v alone on |C(u) - C(v) - s|², u held.
void refineAlong(const PeriodicCurve& curve, const Vec3& shift, double maxStep, NearPair& p) {
  const Vec3 cu = curve.point(p.u);
  const auto f = [&](double v) { return (cu - curve.point(v) - shift).squaredNorm(); };
  double value = f(p.v);
  for (int iteration = 0; iteration < 30; ++iteration) {
    const auto cv = curve.derivatives(p.v, 2);
    const Vec3 d = cu - cv[0] - shift;
    const double g = -d.dot(cv[1]);
    const double hess = cv[1].squaredNorm() - d.dot(cv[2]);
    double step = hess > 0.0 ? -g / hess : -g / cv[1].squaredNorm();
    step = std::clamp(step, -maxStep, maxStep);
    double t = 1.0;
    double next = f(p.v + step);
    while (next > value && t > 1e-10) {
      t *= 0.5;
      next = f(p.v + t * step);
    }
    if (next > value) break;
    p.v += t * step;
    value = next;
    if (std::abs(t * step) < 1e-13) break;
  }
  p.distance = std::sqrt(value);
}

// The clearance constraints, discretised in u: for every sample u = a/n of loop (0, 0), each local
// minimum over v of the distance to the loops of courses >= 0 that is below `below`. Holding u on
// a fixed grid keeps the set of constraints the same from one step to the next (the 2-D local
// minima can merge and split as the points move, which makes the steps zig-zag). For course 0 the
// yarn meeting itself (u = v) is left out.
std::vector<NearPair> nearPairs(const PeriodicCurve& curve, double c, double below, long n) {
  const double w = curve.drift().x();
  const Vec3 extent = hullExtent(curve);
  const long courseReach =
      std::min<long>(8, static_cast<long>(std::floor((extent.y() + below) / c)));
  const long waleReach =
      std::min<long>(8, static_cast<long>(std::floor((extent.x() + below) / w)) + 1);
  const PeriodicSamples samples(curve, n);
  const double h = 1.0 / static_cast<double>(n);
  // The longest chord bounds how far a sampled distance can lie above the true minimum.
  double chord = 0.0;
  for (long k = 0; k < n; ++k) chord = std::max(chord, (samples.at(k + 1) - samples.at(k)).norm());
  const double threshold = below + chord;

  std::vector<NearPair> pairs;
  for (long i = 0; i <= courseReach; ++i) {
    const Vec3 shift = courseShift(i, c);
    const long bLo = -waleReach * n;
    const long bHi = (waleReach + 1) * n;
    for (long a = 0; a < n; ++a) {
      const Vec3 pa = samples.at(a) - shift;
      const auto f = [&](long b) { return (pa - samples.at(b)).norm(); };
      for (long b = bLo; b < bHi; ++b) {
        if (i == 0 && std::abs(a - b) <= 2) continue;
        const double value = f(b);
        if (value > threshold || f(b - 1) < value || f(b + 1) <= value) continue;
        NearPair p{i, static_cast<double>(a) * h, static_cast<double>(b) * h, value};
        refineAlong(curve, shift, 2.0 * h, p);
        if (i == 0 && std::abs(p.u - p.v) < 1.5 * h) continue;  // slid onto the diagonal
        if (p.distance < below) pairs.push_back(p);
      }
    }
  }
  return pairs;
}

// The step's subproblem, by Hildreth's row-action method on the dual:
//   min  (1 + σ)/2 · |x - x0|² + cap · Σ shortfall of (A x >= b)   (rows k < equalities: A x = b).
// The ℓ1 term makes it elastic: when the linearised constraints cannot all be met, the step goes
// as far towards them as the cap allows instead of diverging. x = x0 + Aᵀλ / (1 + σ) with λ in
// [0, cap] ([-cap, cap] on the equalities); `lambda` receives the multipliers.
VecX elasticLeastNorm(const MatX& a, const VecX& b, Eigen::Index equalities, const VecX& x0,
                      double sigma, double cap, VecX& lambda) {
  VecX x = x0;
  lambda = VecX::Zero(a.rows());
  const double scale = 1.0 + sigma;
  // The rows as contiguous columns, and their squared norms: the sweeps run over them thousands
  // of times.
  const MatX rows = a.transpose();
  const VecX norm2 = rows.colwise().squaredNorm().transpose();
  for (int sweep = 0; sweep < 5000; ++sweep) {
    double change = 0.0;
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      if (norm2[i] < 1e-300) continue;
      const auto row = rows.col(i);
      const double wanted = lambda[i] + scale * (b[i] - row.dot(x)) / norm2[i];
      const double next = std::clamp(wanted, i < equalities ? -cap : 0.0, cap);
      const double delta = next - lambda[i];
      if (delta == 0.0) continue;
      lambda[i] = next;
      x += (delta / scale) * row;
      change = std::max(change, std::abs(delta) * std::sqrt(norm2[i]) / scale);
    }
    // Converged to far below the steps' resolution (cap is the loop width).
    if (change < 1e-12 * cap) break;
  }
  return x;
}

// The exact clearance (knitsim/geometry/clearance.hpp) of an unbounded fabric of these loops.
double exactClearance(const LoopCenterline& centerline, double courseSpacing) {
  return centerlineClearance(centerline, courseSpacing, kUnboundedFabric, kUnboundedFabric)
      .distance;
}

// The loop and yarn a failure message names.
std::string loopText(const LoopParameters& loop, double d) {
  std::ostringstream text;
  text << "W " << loop.loopWidth << ", H " << loop.loopHeight << ", C " << loop.courseSpacing
       << ", T " << loop.thickness << ", d " << d << " mm, d/W " << d / loop.loopWidth;
  return text.str();
}

// The relaxation could not clear the yarn: a run-time failure (the loop cannot take a yarn this
// thick, it jams), which says how far it got.
[[noreturn]] void cannotClear(const LoopParameters& loop, double d, const std::string& why) {
  std::ostringstream msg;
  msg << "relax: " << why << " (" << loopText(loop, d)
      << "); the geometric clearing is known to work for d/W <= " << kRelaxMaxDiameterRatio
      << ", H/W " << kRelaxHeightRatio[0] << " to " << kRelaxHeightRatio[1] << ", C/H "
      << kRelaxSpacingRatio[0] << " to " << kRelaxSpacingRatio[1] << " and T/W "
      << kRelaxThicknessRatio[0] << " to " << kRelaxThicknessRatio[1] << " (docs/validation.md)";
  throw NumericalError(msg.str());
}

}  // namespace

std::vector<Crossing> yarnCrossings(const LoopCenterline& centerline, double courseSpacing,
                                    int samplesPerLoop) {
  if (samplesPerLoop < 16)
    throw InvalidParameterError("samples_per_loop",
                                "must be at least 16, got " + std::to_string(samplesPerLoop));
  const PeriodicCurve& curve = centerline.curve;
  const double c = courseSpacing;
  const double w = curve.drift().x();
  const long n = samplesPerLoop;
  const PeriodicSamples samples(curve, n);
  const Vec3 extent = hullExtent(curve);
  const long courseReach = std::min<long>(8, static_cast<long>(std::floor(extent.y() / c)));
  const long waleReach = std::min<long>(8, static_cast<long>(std::floor(extent.x() / w)) + 1);
  const double h = 1.0 / static_cast<double>(n);

  std::vector<Crossing> crossings;
  for (long i = 0; i <= courseReach; ++i) {
    const Vec3 shift = courseShift(i, c);
    for (long a = 0; a < n; ++a) {
      const Vec2 p0 = samples.at(a).head<2>();
      const Vec2 p1 = samples.at(a + 1).head<2>();
      for (long b = -waleReach * n; b < (waleReach + 1) * n; ++b) {
        // Each crossing of a course with itself once: the later stretch is the other one.
        if (i == 0 && b <= a + 1) continue;
        const Vec2 q0 = (samples.at(b) + shift).head<2>();
        const Vec2 q1 = (samples.at(b + 1) + shift).head<2>();
        if (std::max(p0.x(), p1.x()) < std::min(q0.x(), q1.x()) ||
            std::max(q0.x(), q1.x()) < std::min(p0.x(), p1.x()) ||
            std::max(p0.y(), p1.y()) < std::min(q0.y(), q1.y()) ||
            std::max(q0.y(), q1.y()) < std::min(p0.y(), p1.y()))
          continue;
        // p0 + s (p1 - p0) = q0 + t (q1 - q0), with s and t in [0, 1).
        const Vec2 r = p1 - p0;
        const Vec2 e = q1 - q0;
        const double denom = r.x() * e.y() - r.y() * e.x();
        if (denom == 0.0) continue;
        const Vec2 g = q0 - p0;
        const double s = (g.x() * e.y() - g.y() * e.x()) / denom;
        const double t = (g.x() * r.y() - g.y() * r.x()) / denom;
        if (s < 0.0 || s >= 1.0 || t < 0.0 || t >= 1.0) continue;
        // Newton on the projected curves: C(u).xy = C(v).xy + shift.xy.
        double u = (static_cast<double>(a) + s) * h;
        double v = (static_cast<double>(b) + t) * h;
        for (int iteration = 0; iteration < 20; ++iteration) {
          const auto cu = curve.derivatives(u, 1);
          const auto cv = curve.derivatives(v, 1);
          const Vec2 f = (cu[0] - cv[0] - shift).head<2>();
          Eigen::Matrix2d j;
          j << cu[1].x(), -cv[1].x(), cu[1].y(), -cv[1].y();
          if (std::abs(j.determinant()) < 1e-300) break;
          const Vec2 step = -j.inverse() * f;
          u += std::clamp(step[0], -h, h);
          v += std::clamp(step[1], -h, h);
          if (step.norm() < 1e-14) break;
        }
        Crossing x;
        x.course = static_cast<int>(i);
        const double wale = std::floor(v);
        x.wale = static_cast<int>(wale);
        x.v = v - wale;
        x.u = u - std::floor(u);
        x.zGap = curve.point(u).z() - (curve.point(v) + shift).z();
        crossings.push_back(x);
      }
    }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& p, const Crossing& q) {
    if (p.course != q.course) return p.course < q.course;
    if (p.wale != q.wale) return p.wale < q.wale;
    return p.u < q.u;
  });
  return crossings;
}

bool sameCrossingOrder(const std::vector<Crossing>& before, const std::vector<Crossing>& after) {
  if (before.size() != after.size()) return false;
  for (size_t k = 0; k < before.size(); ++k) {
    if (before[k].course != after[k].course || before[k].wale != after[k].wale ||
        before[k].firstInFront() != after[k].firstInFront())
      return false;
  }
  return true;
}

namespace {

// One evaluated iterate: what the merit function and the choice of the best need.
struct Iterate {
  VecX y;
  double clearance = 0.0;  // exact
  CenterlinePair closest;  // where it is
  double length = 0.0;
  double objective = 0.0;  // ½|y|²: half the sum of squared displacements
  [[nodiscard]] double shortfall(double goal) const { return std::max(0.0, goal - clearance); }
};

// The clearing of one loop: sequential elastic least-norm steps on the linearised clearance
// constraints (and the length), in two kinds of run. A pulled run minimises the movement (the
// least sum of squared displacements from the caller's start) under the constraints; a parting
// run seeks feasibility only (each step the least change that meets the linearised constraints)
// and stops at the first iterate that clears, from which a pulled run then takes back what
// movement it can. Every run feeds one record of the best iterate and of how far any got.
class Clearing {
 public:
  Clearing(const LoopParameters& loop, double yarnDiameter, const LoopDisplacements& start,
           const RelaxOptions& options, const std::vector<Crossing>& crossingsBefore,
           double lengthBefore, double clearanceBefore)
      : loop_(loop),
        c_(loop.courseSpacing),
        d_(yarnDiameter),
        target_(yarnDiameter * (1.0 + options.margin)),
        start_(start),
        crossingsBefore_(crossingsBefore),
        holdLength_(options.keepLoopLength),
        lengthBefore_(lengthBefore),
        lengthSlack_(options.loopLengthTolerance * lengthBefore),
        maxIterations_(options.maxIterations),
        bestClearanceReached(clearanceBefore) {}

  [[nodiscard]] LoopCenterline centerlineOf(const VecX& vars) const {
    return loopCenterline(loop_, toDisplacements(vars, start_));
  }

  [[nodiscard]] Iterate evaluate(const VecX& vars) const {
    Iterate it;
    it.y = vars;
    const LoopCenterline centerline = centerlineOf(vars);
    it.closest = centerlineClearance(centerline, c_, kUnboundedFabric, kUnboundedFabric);
    it.clearance = it.closest.distance;
    it.length = loopLength(centerline);
    it.objective = 0.5 * vars.squaredNorm();
    return it;
  }

  [[nodiscard]] double lengthError(const Iterate& it) const {
    return holdLength_ ? std::abs(it.length - lengthBefore_) : 0.0;
  }
  [[nodiscard]] bool feasible(const Iterate& it) const {
    return it.clearance >= target_ && lengthError(it) <= lengthSlack_;
  }

  // Records `it`; true when it is feasible with the crossings kept.
  bool consider(const Iterate& it) {
    bestClearanceReached = std::max(bestClearanceReached, it.clearance);
    if (!feasible(it)) return false;
    if (!sameCrossingOrder(crossingsBefore_, yarnCrossings(centerlineOf(it.y), c_))) {
      clearedButCrossed = true;
      return false;
    }
    if (!best || it.objective < best->objective) best = it;
    return true;
  }

  // One run from y0; pull: least movement, otherwise parting (feasibility, see the class).
  void run(const VecX& y0, bool pull) {
    constexpr long kSamples = 96;
    const double band = 1.5 * target_;  // pairs this close are linearised: they may become active
    const double fdStep = 1e-6 * loop_.loopWidth;
    const double radius = 0.5 * d_;  // the linearisation holds for moves small beside d
    const double cap = loop_.loopWidth;  // per constraint; far above a feasible step's multipliers
    // ℓ1 exact penalty: once the weights exceed the steps' multipliers, a step of the linearised
    // problem decreases it, so the line search can refuse steps that make things worse. A
    // parting run has no objective: its merit is the shortfall and the length error alone.
    double clearanceWeight = pull ? 0.0 : 1.0;
    double lengthWeight = pull ? 0.0 : 1.0;
    const auto merit = [&](const Iterate& it) {
      return (pull ? it.objective : 0.0) + clearanceWeight * it.shortfall(target_) +
             lengthWeight * lengthError(it);
    };
    double sigma = 1.0;
    // What the steps aim for: a little above the target, so that the iterates reach it rather
    // than creep up on it (a parting run further: the pulled run after it gives it back);
    // raised when the sampled constraints miss the exact pair.
    double goal = target_ + (pull ? 2e-4 : 1e-2) * d_;
    int goalRaises = 0;
    int stalls = 0;
    Iterate current = evaluate(y0);
    double rise = 0.25 * std::max(target_ - current.clearance, 1e-3 * d_);
    if (consider(current) && !pull) return;
    for (int iteration = 0; iteration < maxIterations_; ++iteration) {
      ++iterations;
      const PeriodicCurve curve = centerlineOf(current.y).curve;
      std::vector<NearPair> pairs = nearPairs(curve, c_, band, kSamples);
      // The exact closest pair too: the sampled grid can miss it by a little.
      if (std::isfinite(current.closest.distance))
        pairs.push_back({current.closest.course, current.closest.u, current.closest.v,
                         current.clearance});
      const Eigen::Index equalities = holdLength_ ? 1 : 0;
      const auto m = static_cast<Eigen::Index>(pairs.size()) + equalities;
      VecX g(m);
      if (holdLength_) g[0] = current.length;
      for (size_t k = 0; k < pairs.size(); ++k)
        g[static_cast<Eigen::Index>(k) + equalities] = pairs[k].distance;
      // Distances are minima over (u, v): their derivative is the partial one at the minimiser.
      const Eigen::Index variables = current.y.size();
      MatX jacobian(m, variables);
      for (Eigen::Index j = 0; j < variables; ++j) {
        VecX moved = current.y;
        moved[j] += fdStep;
        const LoopCenterline perturbed = centerlineOf(moved);
        if (holdLength_) jacobian(0, j) = (loopLength(perturbed) - g[0]) / fdStep;
        for (size_t k = 0; k < pairs.size(); ++k) {
          const auto row = static_cast<Eigen::Index>(k) + equalities;
          jacobian(row, j) = (pairDistance(perturbed.curve, c_, pairs[k]) - g[row]) / fdStep;
        }
      }
      // Linearised: g + J (y' - y) >= goal (length: = the length before). Pulled: least |y'|,
      // damped towards y (σ: a Levenberg-Marquardt weight that grows when steps fail); parting:
      // least |y' - y|.
      // A parting run asks each step for a clearance a little above the current one (the
      // linearisation of a thick yarn's many pairs, asked for d at once, has no solution near
      // y, and the elastic step it gives runs to the radius without gaining anything).
      const double stepGoal = pull ? goal : std::min(goal, current.clearance + rise);
      VecX rhs = VecX::Constant(m, stepGoal) - g + jacobian * current.y;
      if (holdLength_) rhs[0] = lengthBefore_ - g[0] + jacobian.row(0).dot(current.y);
      VecX lambda;
      const VecX x0 = pull ? VecX((sigma / (1.0 + sigma)) * current.y) : current.y;
      const VecX next =
          elasticLeastNorm(jacobian, rhs, equalities, x0, pull ? sigma : 0.0, cap, lambda);
      VecX delta = next - current.y;
      if (delta.norm() > radius) delta *= radius / delta.norm();
      if (pull) {
        double inequalitySum = 0.0;
        for (Eigen::Index k = equalities; k < m; ++k) inequalitySum += lambda[k];
        clearanceWeight = std::max(clearanceWeight, 2.0 * inequalitySum + 1e-3 * loop_.loopWidth);
        if (holdLength_)
          lengthWeight =
              std::max(lengthWeight, 2.0 * std::abs(lambda[0]) + 1e-3 * loop_.loopWidth);
      }

      // Backtracking on the merit function: only a step that improves it is taken.
      const double before = merit(current);
      bool accepted = false;
      bool cleared = false;
      double t = 1.0;
      for (int halving = 0; halving < 6; ++halving, t *= 0.5) {
        const Iterate trial = evaluate(current.y + t * delta);
        cleared = consider(trial);
        if (merit(trial) < before) {
          current = trial;
          accepted = true;
          break;
        }
      }
      if (!pull && cleared) return;  // parted: the pulled run takes it from here
      if (accepted && t == 1.0) {
        sigma = std::max(0.25 * sigma, 1e-4);
        rise = std::min(2.0 * rise, 0.5 * d_);
      } else {
        sigma = std::min(4.0 * sigma, 1e8);
        rise = std::max(0.5 * rise, 1e-4 * d_);
      }
      // Stalled: the merit function has stopped falling (the steps only trade rounding).
      const double gain = accepted ? before - merit(current) : 0.0;
      stalls = gain <= 1e-9 * std::max(before, 1e-3 * d_ * d_) ? stalls + 1 : 0;
      if (stalls >= 3 && feasible(current)) break;
      if (stalls >= 3) {
        // Converged on the sampled constraints but not on the exact clearance: ask for more.
        if (goalRaises >= 5) break;
        ++goalRaises;
        stalls = 0;
        goal += std::max(target_ - current.clearance, 1e-4 * d_);
        sigma = 1.0;
      }
    }
  }

  // The variables of a z move of the data points (id order; mirror pairs take the first's).
  [[nodiscard]] static VecX zMove(const std::array<double, kLoopDataPointCount>& dz) {
    VecX y = VecX::Zero(kVariables);
    for (size_t p = 0; p < kMirrorPairs.size(); ++p)
      y[static_cast<Eigen::Index>(3 * p + 2)] = dz[idx(kMirrorPairs[p][0])] / kPairScale;
    y[kVariables - 1] = dz[4];
    return y;
  }

 private:
  const LoopParameters& loop_;
  double c_;
  double d_;
  double target_;
  const LoopDisplacements& start_;
  const std::vector<Crossing>& crossingsBefore_;
  bool holdLength_;
  double lengthBefore_;
  double lengthSlack_;
  int maxIterations_;

 public:
  std::optional<Iterate> best;  // feasible, crossings kept, least movement
  double bestClearanceReached;  // the largest exact clearance of any iterate
  bool clearedButCrossed = false;
  int iterations = 0;
};

}  // namespace

RelaxationReport relaxLoop(const LoopParameters& loop, double yarnDiameter,
                           const LoopDisplacements& start, const RelaxOptions& options) {
  loop.validate();
  if (!std::isfinite(yarnDiameter) || yarnDiameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0");
  if (!std::isfinite(options.margin) || options.margin < 0.0 || options.margin > 0.5)
    throw InvalidParameterError("relax", "margin must be from 0 to 0.5");
  if (!(options.loopLengthTolerance >= 1e-9 && options.loopLengthTolerance <= 0.01))
    throw InvalidParameterError("relax", "the loop length tolerance must be from 1e-9 to 0.01");
  const double c = loop.courseSpacing;
  const double w = loop.loopWidth;
  const double d = yarnDiameter;

  RelaxationReport report;
  report.targetClearance = d * (1.0 + options.margin);
  report.displacements = start;
  const LoopCenterline original = loopCenterline(loop, start);
  const std::vector<Crossing> crossingsBefore = yarnCrossings(original, c);
  report.crossingCount = static_cast<int>(crossingsBefore.size());
  report.clearanceBefore = exactClearance(original, c);
  report.clearanceAfter = report.clearanceBefore;
  const double lengthBefore = loopLength(original);
  report.loopLengthBefore = lengthBefore;
  report.loopLengthAfter = lengthBefore;
  if (report.clearanceBefore >= d) return report;  // nothing to resolve
  std::ostringstream before;
  before << "the clearance is " << report.clearanceBefore << " mm";
  // A point and its copy one course up are C apart, whatever the points do: d >= C never clears.
  if (d >= c)
    cannotClear(loop, d, "the yarn is thicker than the course spacing, " + before.str());
  // Far beyond the range (d/W 0.35 already lengthens the loop by a third): not worth the steps.
  if (d >= 0.5 * w)
    cannotClear(loop, d, "the yarn is thicker than half the loop width, " + before.str());

  Clearing clearing(loop, d, start, options, crossingsBefore, lengthBefore,
                    report.clearanceBefore);
  // A yarn up to W/4: keep the mirror symmetry and start from a small push along
  // z = a·sin(2π·y/H), heads (upper legs) back and lower legs forward, which separates course i
  // and i+1 where they have equal z, y = (H + C)/2 (at equal z a z move has no first-order
  // effect); clear with least movement.
  if (d < kRelaxSymmetricDiameterRatio * w) {
    std::array<double, kLoopDataPointCount> dz{};
    for (int id = 0; id < kLoopDataPointCount; ++id)
      dz[idx(id)] = 0.05 * d * std::sin(2.0 * std::numbers::pi * kTableI[idx(id)][1]);
    clearing.run(Clearing::zMove(dz), true);
  }
  // Thicker, or when that failed: the symmetric loop cannot take it. A leg and its mirror
  // images (x mirrored about W/2 and about 0) have the same y and z, which keeps each leg in a
  // band of width W/2 - d; course 1's lower leg goes from behind course 0's leg (at its sinker)
  // to in front of course 0's head, so somewhere beside course 0's upper leg it has the same z,
  // and there the two, both in the band, are at most W/2 - d apart: d <= W/4. So the mirror
  // symmetry goes (P0 and P8 stay, every other point moves freely), and the start parts what
  // the symmetry held together: the right half of the loop a little in front of the left half
  // (z + 0.5·d·(2·x/W - 1)), and course 0's upper legs (P3, P5) back and course 1's lower legs
  // (P1, P7) forward by g = sqrt(d² - W²/16) in all, as the knit's legs lie in front of the head
  // they pass through. From there a parting run seeks a clearing position and a pulled run
  // takes back what movement it can.
  if (!clearing.best) {
    const double g = std::sqrt(std::max(d * d - w * w / 16.0, 0.0625 * d * d));
    VecX y = VecX::Zero(kFreeVariables);
    for (size_t k = 0; k < kFreePoints.size(); ++k) {
      const int id = kFreePoints[k];
      double dz = 0.5 * d * (2.0 * kTableI[idx(id)][0] - 1.0);
      if (id == 1 || id == 7) dz += 0.5 * g;
      if (id == 3 || id == 5) dz -= 0.5 * g;
      y[static_cast<Eigen::Index>(3 * k + 2)] = dz;
    }
    clearing.run(y, false);
    if (clearing.best) clearing.run(clearing.best->y, true);
  }

  if (!clearing.best) {
    std::ostringstream why;
    why << "moving the data points did not clear the yarn: the best clearance reached is "
        << clearing.bestClearanceReached << " mm for a target of " << report.targetClearance
        << " mm, after " << clearing.iterations << " steps";
    if (clearing.clearedButCrossed)
      why << " (an iterate that cleared it changed which yarn is in front at a crossing)";
    if (options.keepLoopLength)
      why << "; the loop length is held at " << lengthBefore << " mm (a stitch length given), l/d "
          << lengthBefore / d;
    cannotClear(loop, d, why.str());
  }

  const Iterate& best = *clearing.best;
  const LoopDisplacements moved = toDisplacements(best.y, start);
  report.iterations = clearing.iterations;
  report.clearanceAfter = best.clearance;
  report.loopLengthAfter = best.length;
  report.displacements = moved;
  double sum = 0.0;
  for (int id = 0; id < kLoopDataPointCount; ++id) {
    const double length = (moved[idx(id)] - start[idx(id)]).norm();
    sum += length * length;
    report.maxDisplacement = std::max(report.maxDisplacement, length);
    if (length > 1e-9) report.movedPoints.push_back(id);
  }
  report.rmsDisplacement = std::sqrt(sum / kLoopDataPointCount);
  return report;
}

nlohmann::json relaxationToJson(const RelaxationReport& r) {
  using nlohmann::json;
  json displacements = json::array();
  for (const Vec3& d : r.displacements) displacements.push_back({d.x(), d.y(), d.z()});
  return json{{"target_clearance_mm", r.targetClearance},
              {"clearance_before_mm", r.clearanceBefore},
              {"clearance_after_mm", r.clearanceAfter},
              {"max_displacement_mm", r.maxDisplacement},
              {"rms_displacement_mm", r.rmsDisplacement},
              {"moved_points", r.movedPoints},
              {"displacements_mm", displacements},
              {"loop_length_before_mm", r.loopLengthBefore},
              {"loop_length_after_mm", r.loopLengthAfter},
              {"crossings", r.crossingCount},
              {"iterations", r.iterations}};
}

}  // namespace knitsim
