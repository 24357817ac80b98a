#include "knitsim/mechanics/physical.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "knitsim/errors.hpp"
#include "knitsim/geometry/loop_length.hpp"
#include "knitsim/mechanics/relax_progress.hpp"
#include "knitsim/stitch/chart.hpp"
#include "projected_crossing.hpp"
#include "repeat_solver.hpp"

namespace knitsim {

namespace {

using VecX = Eigen::VectorXd;
using V3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The guards of the bending energy against folds and kinks (RepeatEnergy::bending): two samples
// one or two apart along a yarn whose tangents turn by more than 120° (cosine below this) cost,
// and so does a sample slower than kKinkSpeed of its cell's mean speed.
constexpr double kFoldCosine = -0.5;
constexpr double kKinkSpeed = 0.1;
constexpr double kPi = 3.14159265358979323846;

size_t idx(long i) { return static_cast<size_t>(i); }

long floorDiv(long a, long n) { return a >= 0 ? a / n : -((-a + n - 1) / n); }

// Cox-de Boor basis functions of a cubic and their first two derivatives on span s of a periodic
// knot vector (The NURBS Book A2.3 with U_j = knot(j - 3)).
void cubicBasis(const std::vector<double>& periodKnots, long s, double u,
                std::array<std::array<double, 4>, 3>& ders) {
  constexpr int p = 3;
  const long n = static_cast<long>(periodKnots.size());
  const auto knot = [&](long k) {
    const long q = floorDiv(k, n);
    return periodKnots[idx(k - q * n)] + static_cast<double>(q);
  };
  double ndu[p + 1][p + 1];
  double left[p + 1], right[p + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - knot(s + 1 - j);
    right[j] = knot(s + j) - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) ders[0][idx(j)] = ndu[j][p];
  double a[2][p + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= 2; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[idx(k)][idx(r)] = d;
      std::swap(s1, s2);
    }
  }
  ders[1][0] *= p, ders[1][1] *= p, ders[1][2] *= p, ders[1][3] *= p;
  for (double& v : ders[2]) v *= p * (p - 1);
}

// Gauss-Legendre nodes and weights on [0, 1].
void gaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(idx(n), 0.0);
  w.assign(idx(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = 0.0;
      for (int j = 1; j <= n; ++j) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
      }
      dp = n * (z * p0 - p1) / (z * z - 1.0);
      const double dz = p0 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[idx(i)] = 0.5 * (1.0 - z);
    w[idx(i)] = 1.0 / ((1.0 - z * z) * dp * dp);
  }
}

// The geometry stage draws a purl as the knit mirrored in z, so where a purl is pulled through a
// knit (or a knit through a purl) the new loop lies wholly behind (in front of) the old one: its
// legs pass the old head on the right side, but its sinker arcs pass the old legs on the same
// side too, and the two courses are not interlaced (a garter's courses would slide apart). The
// start of the physical relaxation moves the foot of such a loop to the other side of the old
// legs: z += (σ_below - σ)/2 · (T + d) · max(0, 1 - y / (0.3 H)), σ = +1 knit, -1 purl, which
// leaves the legs where they cross the old head (y ≈ H - C) as they were.
// The largest number of needle pitches a loop of `moves` is moved by (0 without moves).
int widestShift(const LoopMoves* moves) {
  int widest = 0;
  if (moves)
    for (const CellMove& m : moves->cells) widest = std::max(widest, std::abs(m.shift));
  return widest;
}

// The columns of row `below` whose loops are on needle j when the next row is knitted, wrapped
// into the repeat and the cell right below first: j itself without moves; with them every loop
// moved onto j (several for a stack, none for an eyelet's loop, whose needle a transfer emptied).
// A loop held under tucks is still on its own needle then: it moves with the tucks, later.
std::vector<int> parentColumns(const LoopMoves* moves, int widest, long below, long j) {
  if (!moves) return {static_cast<int>(j)};
  std::vector<int> from;
  const int columns = moves->columns;
  for (int k = 0; k <= widest; ++k)
    for (const long v : {j - k, j + k}) {
      const CellMove& m = moves->at(below, v);
      if ((m.held > 0 ? 0 : m.shift) == j - v)
        from.push_back(static_cast<int>(((v % columns) + columns) % columns));
      if (k == 0) break;
    }
  return from;
}

std::vector<std::vector<CoursePath>> interlacedStart(const StitchPattern& pattern, const LoopParameters& loop,
                                                     std::vector<std::vector<CoursePath>> paths,
                                                     const LoopMoves* moves) {
  const auto face = [](StitchType t) { return t == StitchType::Knit ? 1 : t == StitchType::Purl ? -1 : 0; };
  const int widest = widestShift(moves);
  for (int i = 0; i < pattern.rows(); ++i)
    for (CoursePath& path : paths[idx(i)]) {
      bool moved = false;
      for (int j = 0; j < path.columns(); ++j) {
        const int self = face(path.cells[idx(j)]);
        // A moved loop's child is on another needle: the face of the loop pulled through is that
        // of the loop moved onto this needle (none for an eyelet's loop).
        const std::vector<int> from = parentColumns(moves, widest, i - 1, j);
        if (from.empty()) continue;
        const int below = face(pattern.stitch(i - 1 + pattern.rows(), from.front()));
        if (self == 0 || below == 0 || self == below) continue;
        for (int k = 0; k < kCellDataPoints; ++k) {
          Vec3& p = path.dataPoints[idx(j) * kCellDataPoints + idx(k)];
          const double foot = std::max(0.0, 1.0 - p.y() / (0.3 * loop.loopHeight));
          p.z() += 0.5 * (below - self) * (loop.thickness + loop.yarnDiameter) * foot;
        }
        moved = true;
      }
      if (!moved) continue;
      path.curve = interpolatePeriodic(path.dataPoints, path.curve.drift(), path.parameters, 3).curve;
    }
  return paths;
}

// The geometry stage's floats fall from the sinker line as sin(π s)^0.3, with a vertical tangent
// at the cell corner where they leave a loop: a near-cusp whose bending gradient (2.5e8 in cross
// miss) is orders above the rest, so that every LBFGS line search from it fails. The physical
// relaxation starts its floats with a smooth fall instead: the same depth (T + d below the sinker
// line, behind the legs of any loop held there, a purl's too) reached within kFloatFall of a
// cell from each end of the run, with zero slope where the float leaves its loops.
constexpr double kFloatFall = 0.35;

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

std::vector<std::vector<CoursePath>> smoothFloats(const StitchPattern& pattern, const LoopParameters& loop,
                                                  std::vector<std::vector<CoursePath>> paths) {
  for (size_t i = 0; i < paths.size(); ++i)
    for (CoursePath& path : paths[i]) {
      // Colourwork floats pass the cell corners one diameter behind (stitch_geometry.cpp): kept.
      const double z0 = pattern.course(static_cast<long>(i)).colors.size() > 1 ? loop.yarnDiameter : 0.0;
      const int n = path.columns();
      bool moved = false;
      for (int j = 0; j < n; ++j) {
        if (path.cells[idx(j)] != StitchType::Miss) continue;
        // The run of misses this cell lies in (cyclic; a course always has a loop).
        int before = 0, after = 0;
        while (before < n && path.cells[idx(((j - before - 1) % n + n) % n)] == StitchType::Miss) ++before;
        while (after < n && path.cells[idx((j + after + 1) % n)] == StitchType::Miss) ++after;
        const double run = before + after + 1;
        const double bottom = loop.thickness + loop.yarnDiameter;
        Vec3* cell = &path.dataPoints[idx(j) * kCellDataPoints];
        for (int k = 0; k < kCellDataPoints; ++k) {
          const double along = before + static_cast<double>(k) / kCellDataPoints;  // cells from the run's start
          const double fall = smoothstep(std::min(along, run - along) / kFloatFall);
          cell[k].z() = -(z0 + (bottom - z0) * fall);
        }
        moved = true;
      }
      if (!moved) continue;
      for (int j = 0; j < n; ++j) {
        if (path.cells[idx(j)] != StitchType::Miss) continue;
        const Vec3* cell = &path.dataPoints[idx(j) * kCellDataPoints];
        // Chord length within the cell again, as the geometry stage parametrises it.
        const Vec3 next = idx(j + 1) < idx(n) ? cell[kCellDataPoints] : path.dataPoints[0] + path.curve.drift();
        std::array<double, kCellDataPoints + 1> cum{};
        for (int k = 0; k < kCellDataPoints; ++k)
          cum[idx(k) + 1] = cum[idx(k)] + ((k + 1 < kCellDataPoints ? cell[k + 1] : next) - cell[k]).norm();
        for (int k = 0; k < kCellDataPoints; ++k)
          path.parameters[idx(j) * kCellDataPoints + idx(k)] = (j + cum[idx(k)] / cum.back()) / n;
      }
      path.curve = interpolatePeriodic(path.dataPoints, path.curve.drift(), path.parameters, 3).curve;
    }
  return paths;
}

}  // namespace

double shortestStitchLength(double yarnDiameter) {
  return (2.0 * std::numbers::pi + 5.0) * yarnDiameter;
}

namespace mechanics {

RepeatEnergy::RepeatEnergy(const std::vector<std::vector<CoursePath>>& start, double scale,
                           std::vector<std::vector<double>> cellTargets, double yarnDiameter,
                           int samplesPerSpan, const LoopMoves* moves)
    : targets_(std::move(cellTargets)), rows_(static_cast<int>(start.size())), scale_(scale),
      diameter_(yarnDiameter) {
  if (samplesPerSpan < 1 || samplesPerSpan > 16)
    throw InvalidInputError("samples per span must be from 1 to 16");
  std::vector<double> gx, gw;
  gaussLegendre(samplesPerSpan, gx, gw);
  int offset = 0;
  for (int r = 0; r < rows_; ++r)
    for (const CoursePath& path : start[idx(r)]) {
      Yarn y;
      y.row = r;
      y.slot = path.slot;
      y.offset = offset;
      y.controls = path.curve.periodSize();
      y.knots = path.curve.periodKnots();
      y.columns = path.columns();
      startPaths_.push_back(path);
      if (path.curve.degree() != 3)
        throw InvalidInputError("the physical relaxation takes cubic yarn paths");
      offset += 3 * y.controls;
      yarns_.push_back(std::move(y));
    }
  if (targets_.size() != yarns_.size()) throw InvalidInputError("one list of cell targets per yarn");
  wIndex_ = offset;
  cIndex_ = offset + 1;
  start_.resize(offset + 2);
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    const Yarn& y = yarns_[yi];
    const auto& cp = startPaths_[yi].curve.periodControlPoints();
    for (int k = 0; k < y.controls; ++k)
      start_.segment<3>(y.offset + 3 * k) = cp[idx(k)] / scale_;
  }
  start_[wIndex_] = startPaths_.empty() ? 1.0 : startPaths_.front().curve.drift().x() / scale_;
  start_[cIndex_] = 1.0;  // set by the caller through the spacing below
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    Yarn& y = yarns_[yi];
    if (static_cast<int>(targets_[yi].size()) != y.columns)
      throw InvalidInputError("one cell target per column");
    y.first = static_cast<int>(samples_.size());
    const long n = y.controls;
    const int spansPerCell = static_cast<int>(n / y.columns);
    double arc = 0.0;
    for (long s = 0; s < n; ++s) {
      const double u0 = y.knots[idx(s)];
      const double u1 = s + 1 < n ? y.knots[idx(s + 1)] : y.knots[0] + 1.0;
      for (int q = 0; q < samplesPerSpan; ++q) {
        Basis b;
        b.yarn = static_cast<int>(yi);
        b.cell = static_cast<int>(s / spansPerCell);
        const double u = u0 + (u1 - u0) * gx[idx(q)];
        std::array<std::array<double, 4>, 3> ders{};
        cubicBasis(y.knots, s, u, ders);
        for (int k = 0; k < 4; ++k) {
          const long i = s - 3 + k;
          const long qd = floorDiv(i, n);
          b.control[idx(k)] = static_cast<int>(i - qd * n);
          b.shift[idx(k)] = static_cast<double>(qd);
          b.b0[idx(k)] = ders[0][idx(k)];
          b.b1[idx(k)] = ders[1][idx(k)];
          b.b2[idx(k)] = ders[2][idx(k)];
        }
        b.weight = (u1 - u0) * gw[idx(q)];
        b.u = u;
        samples_.push_back(b);
      }
    }
    y.count = static_cast<int>(samples_.size()) - y.first;
    // Arc length along the start curve, for the self-exclusion.
    std::vector<V3> d1;
    for (int i = y.first; i < y.first + y.count; ++i) {
      const Basis& b = samples_[idx(i)];
      V3 a = V3::Zero();
      for (int k = 0; k < 4; ++k)
        a += b.b1[idx(k)] * (start_.segment<3>(y.offset + 3 * b.control[idx(k)]) +
                             b.shift[idx(k)] * V3(start_[wIndex_], 0, 0));
      samples_[idx(i)].arc = arc + 0.5 * b.weight * a.norm();
      arc += b.weight * a.norm();
    }
    y.arcPeriod = arc;
    cellCount_ += y.columns;
  }
  // Two stretches of one yarn closer along it than this are neighbours, not a contact.
  selfExclusion_ = 3.0 * diameter_;
  buildSidePairs(moves);
}

std::vector<std::vector<std::array<double, 2>>> RepeatEnergy::cellExtents(const std::vector<V3>& p, const V3& up,
                                                                          double& height) const {
  height = kInf;
  std::vector<std::vector<std::array<double, 2>>> extent(yarns_.size());
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    extent[yi].assign(idx(yarns_[yi].columns), {kInf, -kInf});
    for (int i = yarns_[yi].first; i < yarns_[yi].first + yarns_[yi].count; ++i) {
      auto& e = extent[yi][idx(samples_[idx(i)].cell)];
      const double h = p[idx(i)].dot(up);
      e[0] = std::min(e[0], h), e[1] = std::max(e[1], h);
    }
    for (int c = 0; c < yarns_[yi].columns; ++c) {
      const StitchType t = startPaths_[yi].cells[idx(c)];
      if (t == StitchType::Knit || t == StitchType::Purl)
        height = std::min(height, extent[yi][idx(c)][1] - extent[yi][idx(c)][0]);
    }
  }
  return extent;
}

std::vector<int> RepeatEnergy::legSamples(int yarn, int cell) const {
  const Yarn& y = yarns_[idx(yarn)];
  std::vector<int> legs;
  for (int i = y.first; i < y.first + y.count; ++i) {
    const double f = samples_[idx(i)].u * y.columns - cell;
    if (samples_[idx(i)].cell == cell && f > 0.1 && f < 0.9) legs.push_back(i);
  }
  return legs;
}

void RepeatEnergy::buildSidePairs(const LoopMoves* moves) {
  // The stitch graph's leg/head crossings: the legs of a knit or purl at (i, j) (its cell without
  // the tenth at each end, the feet) against the head of the loop it is pulled through, and of
  // every tuck held with that loop (the top 0.2126 of an ordinary loop's height, Table I's P3 ..
  // P5, of the lower cell in the start geometry), each with the side the conventions of
  // docs/patterns.md give the legs: +z for a knit, -z for a purl.
  std::vector<V3> p;
  positions(start_, p, 0);
  double height = kInf;  // an ordinary loop's height: the least y extent of a knit or purl cell
  const auto extent = cellExtents(p, V3::UnitY(), height);
  if (!std::isfinite(height)) return;
  // The yarn of repeat row r that makes a loop (knit, purl or tuck) in column c; -1 where all miss.
  const auto looper = [&](int r, int c) {
    for (size_t yi = 0; yi < yarns_.size(); ++yi)
      if (yarns_[yi].row == r && c < yarns_[yi].columns && startPaths_[yi].cells[idx(c)] != StitchType::Miss)
        return static_cast<int>(yi);
    return -1;
  };
  // With moved loops the heads a loop is pulled through are those that ended on its needle: the
  // loops of the row below whose shift takes them to column c (several for a stack, none for an
  // eyelet's loop); a loop's head samples are those of the cell it was made in.
  if (moves && (moves->rows != rows_ || (!yarns_.empty() && moves->columns != yarns_.front().columns)))
    throw InvalidInputError("the moves are not the repeat's cells");
  const int widest = widestShift(moves);
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    const Yarn& up = yarns_[yi];
    for (int c = 0; c < up.columns; ++c) {
      const StitchType t = startPaths_[yi].cells[idx(c)];
      if (t != StitchType::Knit && t != StitchType::Purl) continue;
      const int sigma = t == StitchType::Knit ? 1 : -1;
      const std::vector<int> legs = legSamples(static_cast<int>(yi), c);
      // Down the loops it is pulled through: the heads of the row below that ended on its needle,
      // and under a tuck (or where every yarn misses) the loop held on that needle in the row
      // below, up to kMaxHeldCourses courses down. A tuck moved with its held loop takes that
      // loop along (the needle's column, not this loop's).
      std::vector<int> columns;
      for (int k = 1; k <= kMaxHeldCourses + 1; ++k) {
        const int r = up.row - k;
        const int rr = static_cast<int>(r - floorDiv(r, rows_) * rows_);
        const int sy = static_cast<int>(floorDiv(r, rows_));  // the lower yarn's repeat in y
        if (k == 1) columns = parentColumns(moves, widest, rr, c);
        std::vector<int> next;
        for (const int v : columns) {
          const int from = looper(rr, v);
          if (from < 0) {  // every yarn misses: the loop below is held
            next.push_back(v);
            continue;
          }
          const Yarn& down = yarns_[idx(from)];
          const double top = extent[idx(from)][idx(v)][1];
          for (int i = down.first; i < down.first + down.count; ++i) {
            if (samples_[idx(i)].cell != v || p[idx(i)].y() < top - 0.2126 * height) continue;
            for (int a : legs) sides_.push_back({a, i, sy, sigma});
          }
          sideGroups_.push_back({static_cast<int>(yi), c, from, v, sy, sigma});
          if (startPaths_[idx(from)].cells[idx(v)] == StitchType::Tuck) next.push_back(v);
        }
        // No head ended here (an eyelet's loop), or loops that are no tucks: none further down.
        if (next.empty()) break;
        columns = std::move(next);
      }
    }
  }
}

void RepeatEnergy::pairSides(const std::vector<std::vector<std::vector<Parent>>>& parents, const V3& up) {
  // As buildSidePairs chooses them: a cell's legs are its samples without the tenth at each end,
  // a head the top 0.2126 of an ordinary loop's height of its cell, heights measured along `up`.
  if (parents.size() != yarns_.size()) throw InvalidInputError("one list of parents per yarn");
  sides_.clear();
  sideGroups_.clear();  // two layers: their own check of the fronts (two_layer_relax.cpp)
  std::vector<V3> p;
  positions(start_, p, 0);
  double height = kInf;
  const auto extent = cellExtents(p, up, height);
  if (!std::isfinite(height)) return;
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    const Yarn& leg = yarns_[yi];
    if (parents[yi].size() != idx(leg.columns)) throw InvalidInputError("one list of parents per cell");
    for (int c = 0; c < leg.columns; ++c) {
      const StitchType t = startPaths_[yi].cells[idx(c)];
      if (t != StitchType::Knit && t != StitchType::Purl) continue;
      const int sigma = t == StitchType::Knit ? 1 : -1;
      const std::vector<int> legs = legSamples(static_cast<int>(yi), c);
      for (const Parent& h : parents[yi][idx(c)]) {
        if (h.yarn < 0 || idx(h.yarn) >= yarns_.size() || h.cell < 0 || h.cell >= yarns_[idx(h.yarn)].columns)
          throw InvalidInputError("a parent is not a cell of the repeat");
        const Yarn& down = yarns_[idx(h.yarn)];
        const double top = extent[idx(h.yarn)][idx(h.cell)][1];
        for (int i = down.first; i < down.first + down.count; ++i) {
          if (samples_[idx(i)].cell != h.cell || p[idx(i)].dot(up) < top - 0.2126 * height) continue;
          for (const int a : legs) sides_.push_back({a, i, h.sy, sigma, h.sx.value_or(0), h.sx.has_value()});
        }
      }
    }
  }
}

namespace {
// std::round's value to the bit (its sign of zero included), without the library call: v minus
// its truncation is exact, so the half is decided as std::round decides it.
inline double roundHalfAway(double v) {
  if (!(std::abs(v) < 4.5e15)) return std::round(v);
  double r = static_cast<double>(static_cast<long long>(v));
  if (std::abs(v - r) >= 0.5) r += v < 0.0 ? -1.0 : 1.0;
  return std::copysign(r, v);
}
}  // namespace

inline void RepeatEnergy::addPoint(VecX& g, double& gw, double& gc, const Basis& b, const std::array<double, 4>& w,
                                   const V3& d, bool zeroth) const {
  const Yarn& y = yarns_[idx(b.yarn)];
  double* out = g.data();
  for (int k = 0; k < 4; ++k) {
    double* q = out + y.offset + 3 * b.control[idx(k)];
    const double wk = w[idx(k)];
    q[0] += wk * d.x(), q[1] += wk * d.y(), q[2] += wk * d.z();
    gw += wk * b.shift[idx(k)] * d.x();
  }
  if (zeroth) gc += y.row * d.y();
}

std::string RepeatEnergy::legsOnTheWrongSide(const VecX& x, const VecX& start) const {
  if (sideGroups_.empty()) return {};
  std::vector<V3> p, p0;
  positions(x, p, 0);
  positions(start, p0, 0);
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  if (!(wrep > 0.0)) return "the repeat has no width";
  // Each cell's y extent at x; an ordinary loop's height: the least of a knit or purl cell at the
  // start, scaled by the repeat's y extent at x against the start's.
  double height = kInf, unused = kInf;
  (void)cellExtents(p0, V3::UnitY(), height);
  const auto extent = cellExtents(p, V3::UnitY(), unused);
  double lo = kInf, hi = -kInf, lo0 = kInf, hi0 = -kInf;
  for (size_t i = 0; i < p.size(); ++i)
    lo = std::min(lo, p[i].y()), hi = std::max(hi, p[i].y()), lo0 = std::min(lo0, p0[i].y()), hi0 = std::max(hi0, p0[i].y());
  if (!std::isfinite(height) || !(hi0 > lo0)) return {};
  height *= (hi - lo) / (hi0 - lo0);
  const auto cellName = [&](int yarn, int cell) {
    return "(row " + std::to_string(yarns_[idx(yarn)].row) + ", column " + std::to_string(cell) + ")";
  };
  for (const SideGroup& q : sideGroups_) {
    const Yarn& down = yarns_[idx(q.headYarn)];
    const std::vector<int> legs = legSamples(q.legYarn, q.legCell);
    std::vector<int> heads;
    // The head: from the cell's first sample in the band to its last, any dip between included.
    const double top = extent[idx(q.headYarn)][idx(q.headCell)][1];
    int first = -1, last = -1;
    for (int i = down.first; i < down.first + down.count; ++i)
      if (samples_[idx(i)].cell == q.headCell && p[idx(i)].y() >= top - 0.2126 * height) {
        if (first < 0) first = i;
        last = i;
      }
    for (int i = first; i >= 0 && i <= last; ++i) heads.push_back(i);
    if (legs.size() < 2 || heads.size() < 2) continue;
    // The head's image nearest the legs: sy repeats in y, and in x the whole repeats nearest the
    // difference of their mean positions.
    double legX = 0.0, headX = 0.0;
    for (const int a : legs) legX += p[idx(a)].x();
    for (const int b : heads) headX += p[idx(b)].x();
    legX /= static_cast<double>(legs.size());
    headX /= static_cast<double>(heads.size());
    const V3 shift(std::round((legX - headX) / wrep) * wrep, q.sy * hrep, 0.0);
    int found = 0, wrong = 0;
    for (size_t ka = 0; ka + 1 < legs.size(); ++ka) {
      if (legs[ka + 1] != legs[ka] + 1) continue;
      for (size_t kb = 0; kb + 1 < heads.size(); ++kb) {
        const auto crossing = projectedCrossing(p[idx(legs[ka])], p[idx(legs[ka + 1])], p[idx(heads[kb])] + shift,
                                                p[idx(heads[kb + 1])] + shift);
        if (!crossing) continue;
        ++found;
        if (crossing->front != q.sigma) ++wrong;
      }
    }
    // A tuck's head is held only by the loop pulled through it: legs that no longer cross it
    // have let it go (a compacted single pique's tucks slide out below their loops).
    if (found == 0 && startPaths_[idx(q.headYarn)].cells[idx(q.headCell)] == StitchType::Tuck)
      return "the legs of the " + std::string(q.sigma > 0 ? "knit " : "purl ") + cellName(q.legYarn, q.legCell) +
             " no longer cross the head of the tuck " + cellName(q.headYarn, q.headCell) +
             " that it is pulled through, in the front view";
    if (wrong > 0)
      return "the legs of the " + std::string(q.sigma > 0 ? "knit " : "purl ") + cellName(q.legYarn, q.legCell) +
             " pass " + (q.sigma > 0 ? "behind" : "in front of") + " the head of " +
             cellName(q.headYarn, q.headCell) + " that it is pulled through, at " + std::to_string(wrong) + " of " +
             std::to_string(found) + " crossings in the front view";
  }
  return {};
}

double RepeatEnergy::side(const VecX& x, VecX& g, double radius, double stiffness) const {
  // E = k c² max(0, m - σ Δz)², c = 1 - r²/ρ² over the pairs within ρ of each other in xy,
  // m = c ρ / 2. Pairs at least ρ apart in 3D on the required side give nothing (Δz ≥ ρ √c ≥ m),
  // so a state that keeps the conventions at clearance ρ feels no force from it.
  if (sides_.empty() || !(radius > 0.0)) return 0.0;
  const std::vector<V3>& p = samplesAt(x).p;
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  if (!(wrep > 0.0)) return kInf;
  const double r2max = radius * radius;
  // Every pair's term first (in parallel), then summed into e and g in the pairs' order.
  terms_.resize(sides_.size());
  split(sides_.size(), [&](size_t lo, size_t hi) {
    for (size_t k = lo; k < hi; ++k) {
      const SidePair& q = sides_[k];
      PairTerm& t = terms_[k];
      t.state = 0;
      V3 d = p[idx(q.a)] - p[idx(q.b)];
      d.y() -= q.sy * hrep;
      const double sx = q.fixedX ? q.sx : roundHalfAway(d.x() / wrep);  // else the nearest x image
      d.x() -= sx * wrep;
      const double r2 = d.x() * d.x() + d.y() * d.y();
      if (r2 >= r2max) continue;
      const double c = 1.0 - r2 / r2max;
      const double v = 0.5 * radius * c - q.sigma * d.z();
      if (v <= 0.0) continue;
      t.state = 1;
      t.e = stiffness * c * c * v * v;
      // dE/dc, and dc/d(dx, dy) = -2 (dx, dy) / ρ².
      const double dc = stiffness * (2.0 * c * v * v + c * c * v * radius);
      t.n = V3(-2.0 * d.x() / r2max * dc, -2.0 * d.y() / r2max * dc, -2.0 * stiffness * c * c * v * q.sigma);
      t.sx = sx;
    }
  });
  double e = 0.0, gw = g[wIndex_], gc = g[cIndex_];
  for (size_t k = 0; k < sides_.size(); ++k) {
    const PairTerm& t = terms_[k];
    if (t.state == 0) continue;
    const SidePair& q = sides_[k];
    e += t.e;
    addPoint(g, gw, gc, samples_[idx(q.a)], samples_[idx(q.a)].b0, t.n, true);
    addPoint(g, gw, gc, samples_[idx(q.b)], samples_[idx(q.b)].b0, -t.n, true);
    gw -= t.n.x() * t.sx;
    gc -= t.n.y() * q.sy * rows_;
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

double RepeatEnergy::anchor(const VecX& x, VecX& g, const VecX& reference, double stiffness) const {
  if (!(stiffness > 0.0)) return 0.0;
  const std::vector<V3>& p = samplesAt(x).p;
  Reference& r = reference_;
  if (r.x.size() != reference.size() ||
      std::memcmp(r.x.data(), reference.data(), sizeof(double) * idx(reference.size())) != 0) {
    r.x = reference;
    positions(reference, r.p, 0);
  }
  const std::vector<V3>& p0 = r.p;
  double e = 0.0, gw = g[wIndex_], gc = g[cIndex_];
  for (size_t i = 0; i < samples_.size(); ++i) {
    const V3 d = p[i] - p0[i];
    const double w = stiffness * samples_[i].weight;
    e += w * d.squaredNorm();
    addPoint(g, gw, gc, samples_[i], samples_[i].b0, 2.0 * w * d, true);
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

void RepeatEnergy::stickContacts(const VecX& x, double floor, double activation, double stiffness,
                                 double mu, double slip) {
  sticks_.clear();
  slip_ = slip;
  if (!std::isfinite(mu) || mu < 0.0) throw InvalidInputError("the friction coefficient must be finite and >= 0");
  if (!(mu > 0.0)) return;
  std::vector<V3> p;
  positions(x, p, 0);
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  const double width = activation - floor;
  for (const Pair& q : pairs(p, wrep, hrep, activation)) {
    const V3 d = p[idx(q.i)] - p[idx(q.j)] - V3(q.sx * wrep, q.sy * hrep, 0.0);
    const double s = (d.norm() - floor) / width;
    if (!(s > 0.0) || s >= 1.0) continue;
    // |dB/dr| of contact()'s barrier: the pair's normal force in this state.
    const double dr = stiffness / width * (2.0 * (1.0 - s) * std::log(s) - (1.0 - s) * (1.0 - s) / s);
    sticks_.push_back({q.i, q.j, q.sx, q.sy, d, mu * std::abs(dr)});
  }
}

double RepeatEnergy::friction(const VecX& x, VecX& g) const {
  if (sticks_.empty()) return 0.0;
  const std::vector<V3>& p = samplesAt(x).p;
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  const double eps2 = slip_ * slip_;
  double e = 0.0, gw = g[wIndex_], gc = g[cIndex_];
  for (const Stick& q : sticks_) {
    const V3 d = p[idx(q.i)] - p[idx(q.j)] - V3(q.sx * wrep, q.sy * hrep, 0.0);
    const V3 delta = d - q.d0;
    // The slip across the pair's normal now, n = d/|d|: across the normal of the reference
    // instead, a pair that turns (a loop tilting round the yarn it holds) would be pressed into
    // the barrier along its new normal by its own friction.
    const double dn = d.norm();
    const V3 n = d / dn;
    const V3 t = delta - delta.dot(n) * n;
    const double r = std::sqrt(t.squaredNorm() + eps2);
    e += q.muN * (r - slip_);
    // ∂E/∂Δ = μN/r (n·d0/|d|) t: from dt = P dΔ (1 - n·Δ/|d|) - n (Δᵀ P dΔ)/|d| with t ⊥ n, so
    // along t, across the normal now.
    const V3 f = q.muN / r * (n.dot(q.d0) / dn) * t;
    addPoint(g, gw, gc, samples_[idx(q.i)], samples_[idx(q.i)].b0, f, true);
    addPoint(g, gw, gc, samples_[idx(q.j)], samples_[idx(q.j)].b0, -f, true);
    gw -= f.x() * q.sx;
    gc -= f.y() * q.sy * rows_;
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

double RepeatEnergy::frictionForce() const noexcept {
  double sum = 0.0;
  for (const Stick& q : sticks_) sum += q.muN;
  return sum;
}

double RepeatEnergy::takeDown(const VecX& x, VecX& g, double force) const {
  // Each of the repeat's wales is rows·C long and pulled along it by F: the load's potential.
  const double wales = yarns_.empty() ? 0.0 : static_cast<double>(yarns_.front().columns);
  g[cIndex_] -= force * wales * rows_;
  return -force * wales * rows_ * x[cIndex_];
}

void RepeatEnergy::positions(const VecX& x, std::vector<V3>& p, int order) const {
  p.resize(samples_.size());
  const V3 drift(x[wIndex_], 0.0, 0.0);
  for (size_t i = 0; i < samples_.size(); ++i) {
    const Basis& b = samples_[i];
    const Yarn& y = yarns_[idx(b.yarn)];
    const auto& w = order == 0 ? b.b0 : order == 1 ? b.b1 : b.b2;
    V3 v = V3::Zero();
    for (int k = 0; k < 4; ++k)
      v += w[idx(k)] * (x.segment<3>(y.offset + 3 * b.control[idx(k)]) + b.shift[idx(k)] * drift);
    if (order == 0) v.y() += y.row * x[cIndex_];
    p[i] = v;
  }
}

void RepeatEnergy::addPoint(VecX& g, const Basis& b, const std::array<double, 4>& w, const V3& d) const {
  const Yarn& y = yarns_[idx(b.yarn)];
  for (int k = 0; k < 4; ++k) {
    g.segment<3>(y.offset + 3 * b.control[idx(k)]) += w[idx(k)] * d;
    g[wIndex_] += w[idx(k)] * b.shift[idx(k)] * d.x();
  }
  if (&w == &b.b0) g[cIndex_] += y.row * d.y();
}

// The second thread of an evaluation. A job is two parts, each claimed by whichever thread comes
// first (the caller claims too, so a second thread that the scheduler has not run yet costs
// nothing but its half's hand-over: the parts are then run one after the other by the caller).
// Either way each part computes the same values into its own slots.
struct RepeatEnergy::Worker {
  // Polls for the next job before it sleeps (a few microseconds: on shared cores a longer spin
  // takes the time of the thread it would help).
  static constexpr int kSpin = 2000;
  std::mutex m;
  std::condition_variable wake;
  void (*fn)(const void*, int) = nullptr;
  const void* context = nullptr;
  std::atomic<unsigned long long> claim{0};  // the job's generation · 4 + the parts claimed
  std::atomic<int> done{0};                  // parts of the job finished
  std::atomic<unsigned> posted{0};           // the job's generation
  bool stop = false;
  std::thread thread;

  Worker() : thread([this] { loop(); }) {}
  ~Worker() {
    {
      const std::lock_guard<std::mutex> lock(m);
      stop = true;
    }
    wake.notify_one();
    thread.join();
  }
  // The next part of job `gen`, or -1 when both are taken (or the job is over).
  int take(unsigned gen) {
    unsigned long long s = claim.load(std::memory_order_acquire);
    while ((s >> 2) == gen && (s & 3) < 2)
      if (claim.compare_exchange_weak(s, s + 1, std::memory_order_acq_rel)) return static_cast<int>(s & 3);
    return -1;
  }
  void work(unsigned gen) {
    for (int k = take(gen); k >= 0; k = take(gen)) {
      fn(context, k);
      done.fetch_add(1, std::memory_order_release);
    }
  }
  void loop() {
    unsigned seen = 0;
    for (;;) {
      // Spin a little first: the jobs of one evaluation follow each other closely.
      bool got = false;
      for (int i = 0; i < kSpin && !got; ++i) got = posted.load(std::memory_order_acquire) != seen;
      if (!got) {
        std::unique_lock<std::mutex> lock(m);
        wake.wait(lock, [&] { return stop || posted.load(std::memory_order_acquire) != seen; });
        if (stop) return;
      }
      seen = posted.load(std::memory_order_acquire);
      work(seen);
    }
  }
  template <class F>
  void run(const F& f) {
    const unsigned gen = posted.load(std::memory_order_relaxed) + 1;
    fn = [](const void* c, int part) { (*static_cast<const F*>(c))(part); };
    context = &f;
    done.store(0, std::memory_order_relaxed);
    claim.store(static_cast<unsigned long long>(gen) << 2, std::memory_order_release);
    {
      const std::lock_guard<std::mutex> lock(m);
      posted.store(gen, std::memory_order_release);
    }
    wake.notify_one();
    work(gen);
    for (int i = 0; done.load(std::memory_order_acquire) != 2; ++i)
      if (i > 100) std::this_thread::yield();
  }
};

void RepeatEnergy::setThreads(int threads) { threads_ = std::clamp(threads, 1, 2); }

template <class F>
void RepeatEnergy::split(size_t n, const F& f) const {
  // Below this many items the handing over costs more than the second half.
  constexpr size_t kSplitFrom = 256;
  const size_t half = n / 2;
  if (threads_ >= 2 && n >= kSplitFrom) {
    // Started when first needed: a repeat too small to split (jersey) never starts it.
    if (!worker_) worker_ = std::make_shared<Worker>();
    worker_->run([&](int part) { part == 0 ? f(size_t{0}, half) : f(half, n); });
  } else {
    f(size_t{0}, n);
  }
}

const RepeatEnergy::SampleCache& RepeatEnergy::samplesAt(const VecX& x) const {
  SampleCache& c = cache_;
  if (c.valid && c.x.size() == x.size() &&
      std::memcmp(c.x.data(), x.data(), sizeof(double) * idx(x.size())) == 0)
    return c;
  c.valid = false;
  c.x = x;
  const size_t n = samples_.size();
  c.p.resize(n), c.d1.resize(n), c.d2.resize(n), c.speed.resize(n), c.bendE.resize(n);
  c.bendA.resize(n), c.bendB.resize(n);
  const V3 drift(x[wIndex_], 0.0, 0.0);
  const double spacing = x[cIndex_];
  split(n, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      // As positions() for the three orders, each sample on its own.
      const Basis& b = samples_[i];
      const Yarn& y = yarns_[idx(b.yarn)];
      V3 v0 = V3::Zero(), v1 = V3::Zero(), v2 = V3::Zero();
      for (int k = 0; k < 4; ++k) {
        const V3 cp = x.segment<3>(y.offset + 3 * b.control[idx(k)]) + b.shift[idx(k)] * drift;
        v0 += b.b0[idx(k)] * cp;
        v1 += b.b1[idx(k)] * cp;
        v2 += b.b2[idx(k)] * cp;
      }
      v0.y() += y.row * spacing;
      c.p[i] = v0, c.d1[i] = v1, c.d2[i] = v2;
      c.speed[i] = v1.norm();
      // bending()'s terms of this sample.
      const V3& a = v1;
      const V3& bb2 = v2;
      const double aa = a.squaredNorm(), bb = bb2.squaredNorm(), ab = a.dot(bb2);
      // κ² |C'| = |a × b|² / |a|⁵.
      const double aae = aa;
      const double n5 = aae * aae * std::sqrt(aae);
      const double c2 = aa * bb - ab * ab;  // |a × b|²
      const double w = b.weight;
      c.bendE[i] = w * c2 / n5;
      c.bendA[i] = w * ((2.0 * bb * a - 2.0 * ab * bb2) / n5 - 5.0 * c2 * a / (n5 * aae));
      c.bendB[i] = w * (2.0 * aa * bb2 - 2.0 * ab * a) / n5;
    }
  });
  c.valid = true;
  return c;
}

double RepeatEnergy::bending(const VecX& x, VecX& g) const {
  const SampleCache& c = samplesAt(x);
  // The guards against folds and kinks: κ²|C'| of a yarn whose speed |C'| goes through 0 (a fold
  // back, or a kink where C' ∝ (u - u0)² turns) is not integrable, but sampled it stays finite:
  // a loose interlock's leg stalled next to a sample (interlockProgram at gauge 15, W 1.69 mm,
  // L 4.15 mm, at anchor 1/256: |C'| 3e-5 of the yarn's mean speed there, the sampled bending
  // a third lower, its gradient 1.9e4 and wrong, no step lowering the energy). So
  // - two samples one or two apart along a yarn whose tangents turn by more than 120° (cosine c
  //   below c0 = kFoldCosine; tube.k, full-rib.k and ke-interlock.k turn by at most 47° between
  //   two samples next to each other) cost (2π/d) (c0 - c)² / (1 + c): a hairpin of diameter d at
  //   150°, infinite at a full reversal between them;
  // - a sample slower than kKinkSpeed of its cell's mean v̄ (its target length over its
  //   parameters; the slowest point of those bodies is 0.31 of its yarn's mean) costs w v̄/d² (kKinkSpeed v̄/|C'| - 1)².
  // Both are 0 on those bodies' relaxations (the same iterations and results with them), and on
  // jersey's, the ribs' and cross miss's; they move garter by under 1 % and refold seed
  // (docs/validation.md section 7).
  std::vector<double> meanSpeed;
  std::vector<int> cellBase(yarns_.size());
  int cells = 0;
  for (size_t y = 0; y < yarns_.size(); ++y) cellBase[y] = cells, cells += yarns_[y].columns;
  meanSpeed.assign(idx(cells), 0.0);
  for (size_t y = 0; y < yarns_.size(); ++y) {
    const Yarn& yy = yarns_[y];
    const long spansPerCell = yy.controls / yy.columns;
    for (int cell = 0; cell < yy.columns; ++cell) {
      const long s0 = cell * spansPerCell, s1 = (cell + 1) * spansPerCell;
      const double u0 = yy.knots[idx(s0)];
      const double u1 = s1 < yy.controls ? yy.knots[idx(s1)] : yy.knots[0] + 1.0;
      meanSpeed[idx(cellBase[y] + cell)] = targets_[y][idx(cell)] / (u1 - u0);
    }
  }
  double e = 0.0, gw = g[wIndex_], gc = g[cIndex_];
  double* out = g.data();
  for (size_t i = 0; i < samples_.size(); ++i) {
    const Basis& b = samples_[i];
    const V3& a = c.d1[i];
    const double aa = a.squaredNorm();
    if (!(aa > 0.0)) {
      g[wIndex_] = gw, g[cIndex_] = gc;
      return kInf;
    }
    const Yarn& y = yarns_[idx(b.yarn)];
    const double na = c.speed[i];
    const double vbar = meanSpeed[idx(cellBase[idx(b.yarn)] + b.cell)];
    if (const double least = kKinkSpeed * vbar; na < least) {
      const double k = b.weight * vbar / (diameter_ * diameter_), q = least / na - 1.0;
      e += k * q * q;
      addPoint(g, gw, gc, b, b.b1, (-2.0 * k * q * least / (aa * na)) * a, false);
    }
    // The next two samples along the yarn (past the last the first: C' repeats with the period).
    for (int ahead = 1; ahead <= 2; ++ahead) {
      const size_t j = idx(y.first + (static_cast<int>(i) - y.first + ahead) % y.count);
      const V3& an = c.d1[j];
      const double nn = c.speed[j];
      const double cosine = a.dot(an) / (na * nn);
      if (!(cosine < kFoldCosine)) continue;
      if (!(1.0 + cosine > 0.0)) {
        g[wIndex_] = gw, g[cIndex_] = gc;
        return kInf;
      }
      const double k = 2.0 * kPi / diameter_, q = kFoldCosine - cosine;
      e += k * q * q / (1.0 + cosine);
      const double dc = -k * (2.0 * q / (1.0 + cosine) + q * q / ((1.0 + cosine) * (1.0 + cosine)));
      addPoint(g, gw, gc, b, b.b1, dc * (an / (na * nn) - cosine * a / aa), false);
      addPoint(g, gw, gc, samples_[j], samples_[j].b1, dc * (a / (na * nn) - cosine * an / (nn * nn)), false);
    }
    e += c.bendE[i];
    // addPoint with b1 and ga, then with b2 and gb: each control point's entries take the two in
    // that order either way (a sample's four control points are distinct), the period's entry
    // every b1 term before the b2 terms.
    const V3& ga = c.bendA[i];
    const V3& gb = c.bendB[i];
    const int offset = y.offset;
    for (int k = 0; k < 4; ++k) {
      double* q = out + offset + 3 * b.control[idx(k)];
      const double w1 = b.b1[idx(k)], w2 = b.b2[idx(k)];
      q[0] += w1 * ga.x(), q[1] += w1 * ga.y(), q[2] += w1 * ga.z();
      q[0] += w2 * gb.x(), q[1] += w2 * gb.y(), q[2] += w2 * gb.z();
    }
    for (int k = 0; k < 4; ++k) gw += b.b1[idx(k)] * b.shift[idx(k)] * ga.x();
    for (int k = 0; k < 4; ++k) gw += b.b2[idx(k)] * b.shift[idx(k)] * gb.x();
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

double RepeatEnergy::length(const VecX& x, VecX& g, const VecX& multipliers, double penalty) const {
  const SampleCache& cache = samplesAt(x);
  const std::vector<V3>& d1 = cache.d1;
  VecX ell = VecX::Zero(cellCount_);
  std::vector<int> cellBase(yarns_.size());
  int base = 0;
  for (size_t y = 0; y < yarns_.size(); ++y) cellBase[y] = base, base += yarns_[y].columns;
  for (size_t i = 0; i < samples_.size(); ++i)
    ell[cellBase[idx(samples_[i].yarn)] + samples_[i].cell] += samples_[i].weight * cache.speed[i];
  double e = 0.0;
  VecX dEdl(cellCount_);
  for (size_t y = 0; y < yarns_.size(); ++y)
    for (int c = 0; c < yarns_[y].columns; ++c) {
      const int k = cellBase[y] + c;
      const double t = targets_[y][idx(c)];
      const double gc = (ell[k] - t) / t;
      e += multipliers[k] * gc + 0.5 * penalty * gc * gc;
      dEdl[k] = (multipliers[k] + penalty * gc) / t;
    }
  double gw = g[wIndex_], gc = g[cIndex_];
  for (size_t i = 0; i < samples_.size(); ++i) {
    const Basis& b = samples_[i];
    const double s = dEdl[cellBase[idx(b.yarn)] + b.cell] * b.weight;
    addPoint(g, gw, gc, b, b.b1, s * d1[i] / cache.speed[i], false);
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

VecX RepeatEnergy::stretch(const VecX& x) const {
  std::vector<V3> d1;
  positions(x, d1, 1);
  VecX out = VecX::Zero(cellCount_);
  std::vector<int> cellBase(yarns_.size());
  int base = 0;
  for (size_t y = 0; y < yarns_.size(); ++y) cellBase[y] = base, base += yarns_[y].columns;
  for (size_t i = 0; i < samples_.size(); ++i)
    out[cellBase[idx(samples_[i].yarn)] + samples_[i].cell] += samples_[i].weight * d1[i].norm();
  for (size_t y = 0; y < yarns_.size(); ++y)
    for (int c = 0; c < yarns_[y].columns; ++c) {
      const int k = cellBase[y] + c;
      out[k] = (out[k] - targets_[y][idx(c)]) / targets_[y][idx(c)];
    }
  return out;
}

std::vector<RepeatEnergy::Pair> RepeatEnergy::pairs(const std::vector<V3>& p, double wrep,
                                                    double hrep, double cutoff) const {
  std::vector<Pair> out;
  if (!(wrep > 0.0) || !(hrep > 0.0) || !(cutoff > 0.0)) return out;
  // A grid periodic in x and y with cells at least `cutoff` wide; z is open.
  const int nx = std::max(1, static_cast<int>(std::min(1e4, std::floor(wrep / cutoff))));
  const int ny = std::max(1, static_cast<int>(std::min(1e4, std::floor(hrep / cutoff))));
  double zmin = kInf, zmax = -kInf;
  for (const V3& v : p) zmin = std::min(zmin, v.z()), zmax = std::max(zmax, v.z());
  const int nz = std::max(1, static_cast<int>(std::min(1e4, std::floor((zmax - zmin) / cutoff))) + 1);
  const double cx = wrep / nx, cy = hrep / ny;
  const size_t cells = idx(long{nx} * ny * nz);
  std::vector<int> head(cells + 1, 0), cellOf(p.size()), imgX(p.size()), imgY(p.size());
  std::vector<int> ix(p.size()), iy(p.size()), iz(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const double fx = std::floor(p[i].x() / wrep), fy = std::floor(p[i].y() / hrep);
    imgX[i] = static_cast<int>(fx), imgY[i] = static_cast<int>(fy);
    ix[i] = std::clamp(static_cast<int>((p[i].x() - fx * wrep) / cx), 0, nx - 1);
    iy[i] = std::clamp(static_cast<int>((p[i].y() - fy * hrep) / cy), 0, ny - 1);
    iz[i] = std::clamp(static_cast<int>((p[i].z() - zmin) / cutoff), 0, nz - 1);
    cellOf[i] = (ix[i] * ny + iy[i]) * nz + iz[i];
    ++head[idx(cellOf[i]) + 1];
  }
  for (size_t c = 0; c < cells; ++c) head[c + 1] += head[c];
  std::vector<int> order(p.size()), fill(head.begin(), head.end() - 1);
  for (size_t i = 0; i < p.size(); ++i) order[idx(fill[idx(cellOf[i])]++)] = static_cast<int>(i);
  const double cut2 = cutoff * cutoff;
  for (size_t i = 0; i < p.size(); ++i) {
    const Basis& bi = samples_[i];
    for (int dx = -1; dx <= 1; ++dx) {
      int gx = ix[i] + dx;
      const int wx = static_cast<int>(floorDiv(gx, nx));
      gx -= wx * nx;
      for (int dy = -1; dy <= 1; ++dy) {
        int gy = iy[i] + dy;
        const int wy = static_cast<int>(floorDiv(gy, ny));
        gy -= wy * ny;
        for (int dz = -1; dz <= 1; ++dz) {
          const int gz = iz[i] + dz;
          if (gz < 0 || gz >= nz) continue;
          const int c = (gx * ny + gy) * nz + gz;
          for (int k = head[idx(c)]; k < head[idx(c) + 1]; ++k) {
            const int j = order[idx(k)];
            const int sx = imgX[i] + wx - imgX[idx(j)];
            const int sy = imgY[i] + wy - imgY[idx(j)];
            // Each pair once: (i, j, s) and (j, i, -s) are the same.
            if (static_cast<size_t>(j) < i) continue;
            if (static_cast<size_t>(j) == i && (sx < 0 || (sx == 0 && sy <= 0))) continue;
            const V3 d = p[i] - p[idx(j)] - V3(sx * wrep, sy * hrep, 0.0);
            if (d.squaredNorm() >= cut2) continue;
            const Basis& bj = samples_[idx(j)];
            if (bi.yarn == bj.yarn && sy == 0) {
              const double sep = std::abs(bi.arc - bj.arc - sx * yarns_[idx(bi.yarn)].arcPeriod);
              if (sep < selfExclusion_) continue;
            }
            out.push_back({static_cast<int>(i), j, sx, sy});
          }
        }
      }
    }
  }
  return out;
}

const std::vector<RepeatEnergy::Pair>& RepeatEnergy::nearPairs(const std::vector<V3>& p, double wrep,
                                                                double hrep, double cutoff) const {
  // A pair's distance changes by at most the moves of its two samples plus its image multiples
  // times the change of the period: while that stays within the skin, every pair now within
  // `cutoff` was within cutoff + skin when the list was built (a Verlet list).
  NeighbourList& n = near_;
  bool rebuild = n.cutoff != cutoff || n.at.size() != p.size() || wrep < 0.5 * n.wrep || hrep < 0.5 * n.hrep;
  if (!rebuild) {
    double moved = 0.0;
    for (size_t i = 0; i < p.size(); ++i) moved = std::max(moved, (p[i] - n.at[i]).squaredNorm());
    rebuild = 2.0 * std::sqrt(moved) + n.kx * std::abs(wrep - n.wrep) + n.ky * std::abs(hrep - n.hrep) > n.skin;
  }
  if (!rebuild) return n.pairs;
  n.skin = 0.5 * cutoff;
  n.pairs = pairs(p, wrep, hrep, cutoff + n.skin);
  n.at = p;
  n.cutoff = cutoff;
  n.wrep = wrep;
  n.hrep = hrep;
  // |sx|·W is at most the samples' x extent plus the reach for a pair within it: bound |sx| for a
  // period down to half this one (a smaller period is rebuilt long before).
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  for (const V3& v : p) xlo = std::min(xlo, v.x()), xhi = std::max(xhi, v.x()), ylo = std::min(ylo, v.y()), yhi = std::max(yhi, v.y());
  n.kx = std::floor(2.0 * (xhi - xlo + 2.0 * (cutoff + n.skin)) / wrep) + 1.0;
  n.ky = std::floor(2.0 * (yhi - ylo + 2.0 * (cutoff + n.skin)) / hrep) + 1.0;
  if (!(wrep > 0.0) || !(hrep > 0.0)) n.cutoff = -1.0;  // never reused
  return n.pairs;
}

double RepeatEnergy::contact(const VecX& x, VecX& g, double floor, double activation,
                             double stiffness) const {
  const std::vector<V3>& p = samplesAt(x).p;
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  if (!(wrep > 0.0) || !(hrep > 0.0)) return kInf;
  const double width = activation - floor;
  double e = 0.0;
  const double reach2 = activation * activation;
  const std::vector<Pair> fresh = near_.on ? std::vector<Pair>{} : pairs(p, wrep, hrep, activation);
  const std::vector<Pair>& list = near_.on ? nearPairs(p, wrep, hrep, activation) : fresh;
  // Every pair's term first (in parallel), then summed into e and g in the pairs' order, up to
  // the first pair inside the floor as the energy is then infinite.
  terms_.resize(list.size());
  split(list.size(), [&](size_t lo, size_t hi) {
    for (size_t k = lo; k < hi; ++k) {
      const Pair& q = list[k];
      PairTerm& t = terms_[k];
      t.state = 0;
      const V3 d = p[idx(q.i)] - p[idx(q.j)] - V3(q.sx * wrep, q.sy * hrep, 0.0);
      if (d.squaredNorm() >= reach2) continue;
      const double r = d.norm();
      const double s = (r - floor) / width;
      if (!(s > 0.0)) {
        t.state = 2;
        continue;
      }
      if (s >= 1.0) continue;
      t.state = 1;
      t.e = -stiffness * (1.0 - s) * (1.0 - s) * std::log(s);
      const double dr = stiffness / width * (2.0 * (1.0 - s) * std::log(s) - (1.0 - s) * (1.0 - s) / s);
      t.n = d / r * dr;
    }
  });
  double gw = g[wIndex_], gc = g[cIndex_];
  for (size_t k = 0; k < list.size(); ++k) {
    const PairTerm& t = terms_[k];
    if (t.state == 0) continue;
    if (t.state == 2) {
      g[wIndex_] = gw, g[cIndex_] = gc;
      return kInf;
    }
    const Pair& q = list[k];
    e += t.e;
    addPoint(g, gw, gc, samples_[idx(q.i)], samples_[idx(q.i)].b0, t.n, true);
    addPoint(g, gw, gc, samples_[idx(q.j)], samples_[idx(q.j)].b0, -t.n, true);
    gw -= t.n.x() * q.sx;
    gc -= t.n.y() * q.sy * rows_;
  }
  g[wIndex_] = gw, g[cIndex_] = gc;
  return e;
}

double RepeatEnergy::sampledClearance(const VecX& x, double cutoff) const {
  std::vector<V3> p;
  positions(x, p, 0);
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  double best = cutoff;
  for (const Pair& q : pairs(p, wrep, hrep, cutoff))
    best = std::min(best, (p[idx(q.i)] - p[idx(q.j)] - V3(q.sx * wrep, q.sy * hrep, 0.0)).norm());
  return best;
}

std::array<V3, 3> RepeatEnergy::curvePoint(const VecX& x, int yarn, double u) const {
  const Yarn& y = yarns_[idx(yarn)];
  const double whole = std::floor(u - y.knots.front());
  const double t = u - whole;
  const auto it = std::upper_bound(y.knots.begin(), y.knots.end(), t);
  const long s = static_cast<long>(it - y.knots.begin()) - 1;
  std::array<std::array<double, 4>, 3> ders{};
  cubicBasis(y.knots, s, t, ders);
  const V3 drift(x[wIndex_], 0.0, 0.0);
  std::array<V3, 3> out{V3::Zero(), V3::Zero(), V3::Zero()};
  const long n = y.controls;
  for (int k = 0; k < 4; ++k) {
    const long i = s - 3 + k;
    const long q = floorDiv(i, n);
    const V3 cp = x.segment<3>(y.offset + 3 * (i - q * n)) + static_cast<double>(q) * drift;
    for (int o = 0; o < 3; ++o) out[idx(o)] += ders[idx(o)][idx(k)] * cp;
  }
  out[0] += whole * drift + V3(0.0, y.row * x[cIndex_], 0.0);
  return out;
}

double RepeatEnergy::clearance(const VecX& x, double cutoff) const {
  std::vector<V3> p;
  positions(x, p, 0);
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  const auto found = pairs(p, wrep, hrep, cutoff);
  double sampled = cutoff;
  for (const Pair& q : found)
    sampled = std::min(sampled, (p[idx(q.i)] - p[idx(q.j)] - V3(q.sx * wrep, q.sy * hrep, 0.0)).norm());
  double best = sampled;
  // Refine every pair near the sampled minimum: Newton on |A(u) - B(v) - shift|².
  for (const Pair& q : found) {
    const V3 shift(q.sx * wrep, q.sy * hrep, 0.0);
    if ((p[idx(q.i)] - p[idx(q.j)] - shift).norm() > sampled * 1.2 + 1e-12) continue;
    const Basis& bi = samples_[idx(q.i)];
    const Basis& bj = samples_[idx(q.j)];
    double u = bi.u, v = bj.u;
    const double step = 2.0 / static_cast<double>(yarns_[idx(bi.yarn)].count);
    double dist = kInf;
    for (int it = 0; it < 20; ++it) {
      const auto A = curvePoint(x, bi.yarn, u);
      const auto B = curvePoint(x, bj.yarn, v);
      const V3 d = A[0] - B[0] - shift;
      dist = std::min(dist, d.norm());
      const double gu = d.dot(A[1]), gv = -d.dot(B[1]);
      Eigen::Matrix2d h;
      h << A[1].dot(A[1]) + d.dot(A[2]), -A[1].dot(B[1]), -A[1].dot(B[1]), B[1].dot(B[1]) - d.dot(B[2]);
      Eigen::Vector2d delta = -h.ldlt().solve(Eigen::Vector2d(gu, gv));
      if (!delta.allFinite() || h.determinant() <= 0.0)
        delta = -Eigen::Vector2d(gu, gv) / (A[1].squaredNorm() + B[1].squaredNorm());
      delta = delta.cwiseMax(-step).cwiseMin(step);
      u += delta[0], v += delta[1];
      if (delta.norm() < 1e-14) break;
    }
    const auto A = curvePoint(x, bi.yarn, u);
    const auto B = curvePoint(x, bj.yarn, v);
    const double d = (A[0] - B[0] - shift).norm();
    // A pair of one yarn that slid together along it is no contact.
    if (bi.yarn == bj.yarn && q.sy == 0 &&
        std::abs(u - v - q.sx) * yarns_[idx(bi.yarn)].arcPeriod < selfExclusion_)
      continue;
    best = std::min({best, d, dist});
  }
  return best;
}

std::map<std::array<int, 3>, int> RepeatEnergy::linking(const std::vector<Crossing>& crossings) {
  // Per pair of yarn courses (a, b moved by sy repeats in y), summed over every x image: the
  // oriented crossing signs add up to twice the linking number per period, which no motion
  // changes that keeps the yarns from passing through each other. The crossings of one course's
  // yarn with itself (sy = 0) are left out: a loop may twist (a first Reidemeister move).
  std::map<std::array<int, 3>, int> sums;
  for (const Crossing& c : crossings) {
    if (c.a == c.b && c.sy == 0) continue;
    // The pair seen from b: both the front and the handedness flip, the oriented sign stays.
    const int sy = c.a == c.b ? std::abs(c.sy) : c.sy;
    sums[{c.a, c.b, sy}] += c.oriented;
  }
  std::erase_if(sums, [](const auto& kv) { return kv.second == 0; });
  return sums;
}

bool RepeatEnergy::crossingsKept(const std::vector<Crossing>& before, const std::vector<Crossing>& after) {
  return linking(before) == linking(after);
}

std::vector<RepeatEnergy::Crossing> RepeatEnergy::crossings(const VecX& x) const {
  std::vector<V3> p;
  positions(x, p, 0);
  const double wrep = x[wIndex_], hrep = rows_ * x[cIndex_];
  std::vector<Crossing> found;
  const auto point = [&](const Yarn& y, int k) {
    // Sample k of the yarn for any k: the next period is moved by the drift.
    const long q = floorDiv(k, y.count);
    return V3(p[idx(y.first + (k - q * y.count))] + static_cast<double>(q) * V3(wrep, 0, 0));
  };
  double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
  for (const V3& v : p) xmin = std::min(xmin, v.x()), xmax = std::max(xmax, v.x()),
                        ymin = std::min(ymin, v.y()), ymax = std::max(ymax, v.y());
  const int rx = static_cast<int>(std::ceil((xmax - xmin) / wrep)) + 1;
  const int ry = static_cast<int>(std::ceil((ymax - ymin) / hrep)) + 1;
  for (size_t a = 0; a < yarns_.size(); ++a)
    for (size_t b = a; b < yarns_.size(); ++b)
      for (int sx = -rx; sx <= rx; ++sx)
        for (int sy = -ry; sy <= ry; ++sy) {
          if (a == b && (sx < 0 || (sx == 0 && sy < 0))) continue;
          const Yarn& A = yarns_[a];
          const Yarn& B = yarns_[b];
          const V3 shift(sx * wrep, sy * hrep, 0.0);
          for (int i = 0; i < A.count; ++i) {
            const V3 a0 = point(A, i), a1 = point(A, i + 1);
            for (int j = 0; j < B.count; ++j) {
              if (a == b && sx == 0 && sy == 0 && j <= i) continue;
              const V3 b0 = point(B, j) + shift, b1 = point(B, j + 1) + shift;
              if (std::max(a0.x(), a1.x()) < std::min(b0.x(), b1.x()) ||
                  std::max(b0.x(), b1.x()) < std::min(a0.x(), a1.x()) ||
                  std::max(a0.y(), a1.y()) < std::min(b0.y(), b1.y()) ||
                  std::max(b0.y(), b1.y()) < std::min(a0.y(), a1.y()))
                continue;
              const auto c = projectedCrossing(a0, a1, b0, b1);
              if (!c) continue;
              found.push_back({static_cast<int>(a), static_cast<int>(b), sx, sy, i + c->t, j + c->w, c->front, c->hand});
            }
          }
        }
  std::sort(found.begin(), found.end(), [](const Crossing& l, const Crossing& r) {
    return std::tie(l.a, l.b, l.sx, l.sy, l.ua) < std::tie(r.a, r.b, r.sx, r.sy, r.ua);
  });
  return found;
}

std::vector<std::vector<CoursePath>> RepeatEnergy::paths(const VecX& x, double mmPerUnit) const {
  std::vector<std::vector<CoursePath>> rows(idx(rows_));
  const V3 drift(x[wIndex_] * mmPerUnit, 0.0, 0.0);
  // The whole fabric may have drifted (a translation costs nothing): put P0 of the first yarn's
  // first cell back at the origin, as the geometry stage has it.
  const V3 anchor = yarns_.empty() ? V3::Zero() : curvePoint(x, 0, 0.0)[0];
  for (size_t yi = 0; yi < yarns_.size(); ++yi) {
    const Yarn& y = yarns_[yi];
    CoursePath path = startPaths_[yi];
    std::vector<V3> control(idx(y.controls));
    for (int k = 0; k < y.controls; ++k)
      control[idx(k)] = (x.segment<3>(y.offset + 3 * k) - anchor) * mmPerUnit;
    path.curve = PeriodicCurve(3, y.knots, std::move(control), drift);
    for (size_t k = 0; k < path.dataPoints.size(); ++k)
      path.dataPoints[k] = path.curve.point(path.parameters[k]);
    rows[idx(y.row)].push_back(std::move(path));
  }
  return rows;
}

}  // namespace mechanics

namespace {

using mechanics::RepeatEnergy;

// One relaxation at options.samplesPerSpan. samplingGap: the largest shortfall of the refined
// clearance (on the curves) behind the sampled one at the end of a final stage, in units of d.
PhysicalRelaxation relaxSampled(const StitchPattern& pattern, const LoopParameters& loop,
                                double yarnDiameter, std::optional<double> stitchLength,
                                const PhysicalRelaxOptions& options, const LoopMoves* moves,
                                double& samplingGap) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  loop.validate();
  if (!std::isfinite(yarnDiameter) || yarnDiameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0");
  const double tableLength = loopLength(loop);
  const double L = stitchLength ? *stitchLength : tableLength;
  const double shortest = shortestStitchLength(yarnDiameter);
  if (!(L >= shortest)) {
    std::ostringstream msg;
    msg << "a loop of a " << yarnDiameter << " mm yarn needs at least " << shortest
        << " mm of yarn to close round the yarns it holds ((2π + 5)·d), got " << L << " mm";
    throw InvalidParameterError("stitch_length", msg.str());
  }
  // Start: the geometry stage's paths for these parameters.
  LoopParameters startLoop = loop;
  startLoop.yarnDiameter = yarnDiameter;
  const auto geometry = coursePaths(pattern, startLoop, zeroDisplacements(), moves);
  const auto start = interlacedStart(pattern, startLoop, smoothFloats(pattern, startLoop, geometry), moves);
  // Each cell's yarn: a knit or purl holds L; tucks, misses, held loops and moved loops their
  // length in the geometry stage (before the interlacing moves their feet and the floats are
  // smoothed) scaled by L over the Table I loop's. A moved loop's lean lengthens it: it keeps that
  // yarn (on a machine the transfer draws it from the loops beside; not modelled).
  std::vector<std::vector<double>> targets;
  for (const auto& row : geometry)
    for (const CoursePath& path : row) {
      std::vector<double> cells(idx(path.columns()), 0.0);
      const int n = path.curve.periodSize();
      const int spans = n / path.columns();
      // Cell lengths of the start curve by Gauss-Legendre per span.
      std::vector<double> gx, gw;
      gaussLegendre(8, gx, gw);
      for (int s = 0; s < n; ++s) {
        const double u0 = path.curve.periodKnots()[idx(s)];
        const double u1 = s + 1 < n ? path.curve.periodKnots()[idx(s + 1)] : 1.0 + path.curve.periodKnots()[0];
        for (size_t q = 0; q < gx.size(); ++q) {
          const auto d = path.curve.derivatives(u0 + (u1 - u0) * gx[q], 1);
          cells[idx(s / spans)] += (u1 - u0) * gw[q] * d[1].norm();
        }
      }
      for (double& c : cells) c *= L / tableLength / L;  // normalised by L
      targets.push_back(std::move(cells));
    }

  // In units of L: the start geometry divided by the Table I loop's length is the Table I shape
  // at length L (a knit cell's yarn is 1 long).
  RepeatEnergy energy(start, tableLength, targets, yarnDiameter / L, options.samplesPerSpan, moves);
  // The neighbour list sums the contact in another order, and seed's relaxation (not stationary
  // for most of its 90 000 iterations) ends elsewhere and fails with it: only for the anchor
  // continuation, whose anchored stages are far from such knife edges (docs/performance.md).
  energy.keepNeighbourList(options.anchorRelease > 0.0 && options.anchor > 0.0);
  energy.setThreads(options.threads);
  VecX x = energy.startVariables();
  const Eigen::Index wi = x.size() - 2, ci = x.size() - 1;
  x[ci] = loop.courseSpacing / tableLength;
  const VecX x0 = x;  // the start, for the leg/head crossings' height scale

  const double d = yarnDiameter / L;
  const double finalFloor = d * (1.0 - 0.5 * options.clearanceMargin);
  const double finalActivation = d * (1.0 + options.activation);
  PhysicalRelaxation report;
  report.yarnDiameter = yarnDiameter;
  report.samplesPerSpan = options.samplesPerSpan;
  report.threads = energy.threads();
  report.stitchLength = L;
  report.repeatWidthBefore = loop.loopWidth * pattern.columns();
  report.courseSpacingBefore = loop.courseSpacing;
  report.clearanceBefore = energy.sampledClearance(x, 2.0 * d) * L;
  const auto crossingsBefore = energy.crossings(x);

  VecX multipliers = VecX::Zero(energy.cellCount());
  double penalty = 2e3;  // raised while the stretch does not fall fast enough
  // Bending scale for the contact stiffness: the start's bending energy per sample.
  VecX g0 = VecX::Zero(x.size());
  const double bend0 = energy.bending(x, g0);
  double stiffness = 1e-3 * bend0 / std::max(1, energy.cellCount());
  // A leg half a diameter on the wrong side of a head costs about a cell's start bending energy.
  const double sideStiffness = 4.0 * bend0 / std::max(1, energy.cellCount()) / (0.25 * d * d);
  // The anchor: every yarn moved by d everywhere costs options.anchor times the start's bending.
  const VecX anchorAt = x;
  if (!std::isfinite(options.anchor) || options.anchor < 0.0)
    throw InvalidInputError("the anchor of the physical relaxation must be finite and at least 0");
  const double anchorStiffness = options.anchor * bend0 / (std::max(1, energy.yarnCount()) * d * d);
  if (!std::isfinite(options.anchorRelease) || options.anchorRelease < 0.0 || options.anchorRelease >= 1.0)
    throw InvalidInputError("the anchor release factor must be from 0 to below 1");
  double anchorNow = anchorStiffness;  // lowered stage by stage by the anchor continuation
  const bool releasing = anchorStiffness > 0.0 && options.anchorRelease > 0.0;
  if (!std::isfinite(options.friction) || options.friction < 0.0)
    throw InvalidInputError("the friction of the physical relaxation must be finite and at least 0");
  if (options.friction > 0.0 && !releasing)
    throw InvalidInputError("friction in the physical relaxation needs the anchor continuation "
                            "(anchor and anchorRelease above 0): its first stage is the state it holds");
  report.friction = options.friction;
  if (!std::isfinite(options.takeDown) || options.takeDown < 0.0)
    throw InvalidInputError("the take-down load of the physical relaxation must be finite and at least 0");
  if (options.takeDown > 0.0 && !releasing)
    throw InvalidInputError("a take-down load in the physical relaxation needs the anchor continuation "
                            "(anchor and anchorRelease above 0): its first stage is the loaded state");
  report.takeDown = options.takeDown;
  // The take-down: on through the first anchored stage (the fabric on the machine, its width held
  // at the needle pitch), off from the next (released).
  double loadNow = options.takeDown;
  const auto anchorValue = [&] { return anchorStiffness > 0.0 ? options.anchor * anchorNow / anchorStiffness : 0.0; };
  // The smallest anchor at which the continuation was stationary (for the error message).
  double anchoredValue = kInf;
  int stageStart = 0;
  report.anchor = options.anchor;
  double rmin = energy.sampledClearance(x, 2.0 * d);
  double floorNow = 0.0;
  int iterations = 0;
  // A stage of the anchor continuation as it ended, at x.
  const auto anchorStage = [&](const VecX& at, double gnorm, double clear, bool stationary) {
    AnchorStage a;
    a.anchor = anchorValue();
    a.repeatWidth = at[wi] * L;
    a.courseSpacing = at[ci] * L;
    double zlo = kInf, zhi = -kInf;
    for (const auto& row : energy.paths(at, L))
      for (const CoursePath& path : row)
        for (const Vec3& v : path.dataPoints) zlo = std::min(zlo, v.z()), zhi = std::max(zhi, v.z());
    a.thickness = zhi - zlo + yarnDiameter;
    VecX gb = VecX::Zero(at.size());
    a.bendingEnergy = energy.bending(at, gb);
    a.gradientNorm = gnorm;
    a.clearance = clear * L;
    a.maxStretch = energy.stretch(at).cwiseAbs().maxCoeff();
    a.iterations = iterations - stageStart;
    a.stationary = stationary;
    a.takeDown = loadNow;
    return a;
  };
  double gradientNorm = kInf;
  bool finalStage = false;
  double floorBoost = 0.0;  // raised when the refined clearance falls short of the sampled one
  VecX stretch = energy.stretch(x);
  double clearance = 0.0;
  const double accept = options.gradientTolerance * (1.0 + bend0);
  const double tolerance = 0.01 * accept;  // what LBFGS aims at
  // The best feasible state of the final stages (least gradient norm), for acceptFeasible.
  const double need = d * (1.0 - options.clearanceMargin);
  VecX feasible;
  double feasibleGradient = kInf, feasibleClearance = 0.0;
  const auto consider = [&](const VecX& at, double gnorm) {
    if (!(gnorm < feasibleGradient)) return;
    if (energy.stretch(at).cwiseAbs().maxCoeff() > options.feasibleStretch) return;
    if (!(at[wi] < 0.9 * pattern.columns())) return;  // the structure holds (see below)
    const double c = energy.clearance(at, 2.0 * d);
    if (c < need) return;
    if (!RepeatEnergy::crossingsKept(crossingsBefore, energy.crossings(at))) return;
    if (!energy.legsOnTheWrongSide(at, x0).empty()) return;
    feasible = at;
    feasibleGradient = gnorm;
    feasibleClearance = c;
  };
  bool boosted = false;   // the first final stage's floor raised by the gap between samples
  bool settled = false;   // acceptFeasible: a feasible state whose gradient no longer falls
  double halvedAt = kInf;  // the feasible gradient when it last halved
  int stalled = 0;         // final-stage rounds since
  for (int stage = 0; stage < options.maxStages && !settled; ++stage) {
    finalStage = rmin >= (finalFloor + floorBoost) * (1.0 + 1e-9);
    if (finalStage && !boosted && options.acceptFeasible) {
      // The contact acts between samples and the curves come closer between them than the
      // samples do: raise the final floor by that gap now, as measured at the start of the final
      // stage, rather than after a stationary point that falls short (a second final stage from
      // a stationary point of the wrong radius costs as much as the first). For a bare relax
      // only: the gap at the start is wider than at the end, so the yarns come out 2 to 4 %
      // clear of d, which would move the widths of --relax=physical by about 1 %.
      boosted = true;
      const double gap = rmin - energy.clearance(x, 2.0 * d);
      if (gap > 0.5 * options.clearanceMargin * d) floorBoost += gap;
      finalStage = rmin >= (finalFloor + floorBoost) * (1.0 + 1e-9);
    }
    double floor, activation;
    if (finalStage) {
      floor = finalFloor + floorBoost;
      activation = finalActivation + floorBoost;
    } else {
      floor = std::max(floorNow, std::min(finalFloor + floorBoost, 0.97 * rmin));
      activation = std::min(finalActivation + floorBoost, std::max(1.3 * rmin, floor * 1.2));
      if (options.quickContinuation) activation = finalActivation + floorBoost;
      if (activation <= floor * 1.001) activation = floor * 1.05;
    }
    floorNow = floor;
    mechanics::RepeatObjective f(energy);
    f.floor = floor, f.activation = activation, f.stiffness = stiffness, f.penalty = penalty;
    f.maxMove = 0.3 * floor, f.multipliers = &multipliers;
    f.sideStiffness = sideStiffness;
    if (anchorNow > 0.0) f.anchorAt = &anchorAt, f.anchorStiffness = anchorNow;
    f.friction = energy.frictionPairCount() > 0;
    // The load pulls the wales from the final radius on (before, the contact is still making
    // room); the width is held at the start's, the needle pitch, all the while it is on.
    if (loadNow > 0.0) {
      f.held = {wi};
      if (finalStage) f.takeDown = loadNow;
    }
    // The anchor continuation's last stage, without the anchor, may slide on along a soft mode
    // for longer than the anchored ones: three times the rounds (the iteration cap still holds).
    const int rounds = finalStage ? (releasing && anchorNow == 0.0 ? 48 : 16) : 1;
    double lastStretch = kInf;
    for (int round = 0; round < rounds; ++round) {
      f.best.resize(0);
      f.bestEnergy = kInf;
      f.penalty = penalty;
      const int budget = std::min(options.maxIterations - iterations, finalStage ? 3000 : options.stageIterations);
      // The anchor continuation's anchored stages only lead the way to the unanchored one: they
      // stop at the acceptance gradient (half of it), not 100 times below.
      const bool quick = options.quickContinuation && !finalStage;
      const bool leading = releasing && anchorNow > 0.0 && finalStage;
      const mechanics::StageResult r =
          mechanics::minimize(f, x, budget, quick ? accept : leading ? 0.5 * accept : tolerance, 20);
      iterations += r.iterations;
      gradientNorm = r.gradientNorm;
      stretch = energy.stretch(x);
      multipliers += penalty * stretch;
      const double worst = stretch.cwiseAbs().maxCoeff();
      if (worst > 0.25 * lastStretch) penalty = std::min(penalty * 4.0, 1e7);
      lastStretch = worst;
      reportRelaxProgress({.method = "physical", .stage = report.stages + 1, .finalStage = finalStage,
                           .radiusFraction = floor / d, .iterations = iterations,
                           .maxIterations = options.maxIterations, .energy = f.bestEnergy,
                           .gradientNorm = r.gradientNorm, .gradientTolerance = accept,
                           .maxStretch = worst, .seconds = elapsed()});
      if (!finalStage) break;
      if (options.acceptFeasible) consider(x, r.gradientNorm);
      // A bare --relax asks for yarns that clear: once a feasible state is in hand, four rounds
      // that do not halve its gradient end the search (the report says feasible, not converged).
      if (feasible.size() == x.size()) {
        if (feasibleGradient < 0.5 * halvedAt) halvedAt = feasibleGradient, stalled = 0;
        else if (++stalled >= 4) {
          settled = true;
          break;
        }
      }
      if (stretch.cwiseAbs().maxCoeff() < options.maxStretch && r.gradientNorm <= 0.5 * accept)
        break;
      if (iterations >= options.maxIterations) break;
    }
    ++report.stages;
    const double before = rmin;
    rmin = energy.sampledClearance(x, 2.0 * d);
    if (finalStage) {
      clearance = energy.clearance(x, 2.0 * d);
      if (clearance < need) samplingGap = std::max(samplingGap, (rmin - clearance) / d);
      // Clear but not holding the lengths (a start whose near-cusp LBFGS cannot leave): another
      // final stage at the same floor, its multipliers carried on.
      if (clearance >= need && stretch.cwiseAbs().maxCoeff() >= 5e-3 && !settled &&
          iterations < options.maxIterations)
        continue;
      if (clearance >= need && releasing && anchorNow > 0.0 && iterations < options.maxIterations) {
        // The anchor continuation: record this stage, then lower the anchor and go on from here,
        // so that the relaxation follows the minimum nearest the start.
        const bool stationary = gradientNorm <= accept && stretch.cwiseAbs().maxCoeff() < 5e-3 &&
                                x[wi] < 0.9 * pattern.columns() &&
                                RepeatEnergy::crossingsKept(crossingsBefore, energy.crossings(x)) &&
                                energy.legsOnTheWrongSide(x, x0).empty();
        report.anchorStages.push_back(anchorStage(x, gradientNorm, clearance, stationary));
        // Not stationary at this anchor: the minimum followed from the start is lost (it moved
        // away or vanished as the anchor was lowered). Going on would be the jump to a far state
        // that the continuation is there to avoid.
        if (!stationary) break;
        // Friction holds the contacts of the first stationary anchored state: the loops as the
        // needles left them (the anchor standing in for the needles and sinkers), a contact
        // equilibrium of the yarn held there, with the normal forces that holding gives. The
        // drawn start is no such state (its yarns interpenetrate or stand apart), and a later
        // stage has already slid, frictionless, part of the way the friction is there to resist.
        if (options.friction > 0.0 && energy.frictionPairCount() == 0) {
          // Elastic within a twentieth of d, as the free-edge relaxation's friction.
          energy.stickContacts(x, floor, activation, stiffness, options.friction, 0.05 * d);
          report.frictionPairs = energy.frictionPairCount();
          report.frictionForce = energy.frictionForce();
        }
        // The fabric off the machine: the load removed and the width free from the next stage.
        loadNow = 0.0;
        anchoredValue = anchorValue();
        anchorNow *= options.anchorRelease;
        if (anchorNow < options.anchorReleaseFloor * anchorStiffness) anchorNow = 0.0;
        stageStart = iterations;
        continue;
      }
      if (clearance >= need) break;
      floorBoost += (need - clearance) + 0.25 * options.clearanceMargin * d;
      continue;
    }
    // Too soft a contact makes no room: stiffen it.
    if (rmin < before * 1.02) stiffness *= 4.0;
    if (iterations >= options.maxIterations) break;
  }
  // Re-evaluate the multipliers' final state: the energy terms as reported.
  VecX g = VecX::Zero(x.size());
  report.anchor = anchorValue();
  report.contactEnergy = energy.contact(x, g, floorNow, finalActivation + floorBoost, stiffness);
  report.bendingEnergy = energy.bending(x, g);
  report.lengthEnergy = energy.length(x, g, multipliers, penalty);
  if (energy.frictionPairCount() > 0) report.frictionEnergy = energy.friction(x, g);
  report.gradientNorm = gradientNorm;
  report.iterations = iterations;
  report.clearance = (finalStage ? clearance : rmin) * L;
  report.maxStretch = stretch.cwiseAbs().maxCoeff();
  report.repeatWidth = x[wi] * L;
  report.courseSpacing = x[ci] * L;
  const auto crossingsAfter = energy.crossings(x);
  report.crossingCount = static_cast<int>(crossingsAfter.size());
  report.seconds = elapsed();
  const bool clear = finalStage && clearance >= d * (1.0 - options.clearanceMargin);
  const bool held = report.maxStretch < 5e-3;
  // The linking numbers, and each loop's legs on their side of the heads they are pulled through
  // (a loop slid round a tuck's head keeps them: a compacted single pique).
  const std::string wrongSide = energy.legsOnTheWrongSide(x, x0);
  const bool linked = RepeatEnergy::crossingsKept(crossingsBefore, crossingsAfter);
  const bool same = linked && wrongSide.empty();
  // Interlooped courses hold each other only all together (pairwise their linking numbers are
  // zero: a course can be unravelled): a structure that is not held straightens its yarn.
  const bool holds = report.repeatWidth < 0.9 * L * pattern.columns();
  const bool small = gradientNorm <= accept;
  report.gradientTolerance = accept;
  // The anchor continuation's last stage, recorded unless it broke off at an anchored one.
  const bool brokeOff = releasing && anchorNow > 0.0 && !report.anchorStages.empty() &&
                        !report.anchorStages.back().stationary;
  if (releasing && !brokeOff)
    report.anchorStages.push_back(anchorStage(x, gradientNorm, report.clearance / L, clear && held && same && small && holds));
  if (!(clear && held && same && small && holds) && options.acceptFeasible && feasible.size() == x.size()) {
    // Not a stationary point, but the yarns clear d, every cell holds its length to
    // feasibleStretch and the crossings are kept: returned as Feasible, not as converged.
    x = feasible;
    g.setZero(x.size());
    // At the unboosted final radius, which every state of a final stage clears.
    report.contactEnergy = energy.contact(x, g, finalFloor, finalActivation, stiffness);
    report.bendingEnergy = energy.bending(x, g);
    report.lengthEnergy = energy.length(x, g, multipliers, penalty);
    if (energy.frictionPairCount() > 0) report.frictionEnergy = energy.friction(x, g);
    report.gradientNorm = feasibleGradient;
    report.clearance = feasibleClearance * L;
    report.maxStretch = energy.stretch(x).cwiseAbs().maxCoeff();
    report.repeatWidth = x[wi] * L;
    report.courseSpacing = x[ci] * L;
    report.crossingCount = static_cast<int>(energy.crossings(x).size());
    // A feasible state whose gradient passed the test too is a stationary point after all.
    report.converged = feasibleGradient <= accept;
    report.accepted = report.converged ? RelaxAcceptance::Stationary : RelaxAcceptance::Feasible;
    report.paths = energy.paths(x, L);
    report.seconds = elapsed();
    return report;
  }
  if (!(clear && held && same && small && holds)) {
    std::ostringstream msg;
    msg << "the physical relaxation did not converge after " << iterations << " iterations in "
        << report.stages << " stages: gradient norm " << gradientNorm << " (tolerance "
        << accept << "), clearance " << report.clearance << " mm of d = "
        << yarnDiameter << " mm, stretch " << report.maxStretch << " (at most 0.005)"
        << (holds ? "" : ", and the yarns straightened (the structure does not hold together)")
        << (linked ? "" : ", and the crossing order changed (" + std::to_string(crossingsBefore.size()) +
                              " crossings before, " + std::to_string(crossingsAfter.size()) + " after)")
        << (wrongSide.empty() ? "" : ", and " + wrongSide);
    if (releasing) {
      msg << "; the anchor continuation was ";
      if (std::isfinite(anchoredValue)) msg << "stationary down to anchor " << anchoredValue << " and ";
      msg << (brokeOff ? "not stationary at anchor " : "ended at anchor ") << report.anchor;
    }
    throw NumericalError(msg.str());
  }
  report.converged = true;
  report.accepted = RelaxAcceptance::Stationary;
  report.paths = energy.paths(x, L);
  return report;
}

// A repeat of one knit or one purl cell: plain jersey, either face.
bool plainJersey(const StitchPattern& pattern) {
  if (pattern.isColorwork() || pattern.rows() != 1 || pattern.columns() != 1) return false;
  const StitchType t = pattern.stitch(0, 0);
  return t == StitchType::Knit || t == StitchType::Purl;
}

}  // namespace

double jammedJerseyStitchLength(double yarnDiameter) { return kJerseyJamRatio * yarnDiameter; }

PhysicalRelaxation relaxPhysical(const StitchPattern& pattern, const LoopParameters& loop,
                                 double yarnDiameter, std::optional<double> stitchLength,
                                 const PhysicalRelaxOptions& options, const LoopMoves* moves) {
  const auto t0 = std::chrono::steady_clock::now();
  loop.validate();
  const double L = stitchLength ? *stitchLength : loopLength(loop);
  if (!moves && plainJersey(pattern) && std::isfinite(yarnDiameter) && L >= shortestStitchLength(yarnDiameter) &&
      L < jammedJerseyStitchLength(yarnDiameter)) {
    std::ostringstream msg;
    msg << "jersey of a " << yarnDiameter << " mm yarn jams below " << jammedJerseyStitchLength(yarnDiameter)
        << " mm of yarn a stitch (" << kJerseyJamRatio
        << "·d: the loops cannot hold a shorter length and clear the yarn), got " << L << " mm";
    throw InvalidParameterError("stitch_length", msg.str());
  }
  double gap = 0.0;
  try {
    return relaxSampled(pattern, loop, yarnDiameter, stitchLength, options, moves, gap);
  } catch (const NumericalError&) {
    // The contact acts between samples, and where the yarn's parameter has stretched the curves
    // come closer between samples than the samples do (tight jersey at d/L 0.0725: 6 % of d).
    // Such a failure of a jersey is the sampling's, not the fabric's: once more with twice the
    // samples. Not for other patterns: their failures are traced to other causes (held loops
    // sliding without friction), and seed with 8 samples reaches a folded state, 15·d thick.
    if (moves || !plainJersey(pattern) || gap <= 0.01 || options.samplesPerSpan >= 8) throw;
  }
  PhysicalRelaxOptions finer = options;
  finer.samplesPerSpan = std::min(8, 2 * options.samplesPerSpan);
  double ignored = 0.0;
  PhysicalRelaxation report = relaxSampled(pattern, loop, yarnDiameter, stitchLength, finer, moves, ignored);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

nlohmann::json physicalRelaxationToJson(const PhysicalRelaxation& r) {
  nlohmann::json out{{"method", "physical"},
                        {"bending_energy", r.bendingEnergy},
                        {"contact_energy", r.contactEnergy},
                        {"length_energy", r.lengthEnergy},
                        {"gradient_norm", r.gradientNorm},
                        {"iterations", r.iterations},
                        {"stages", r.stages},
                        {"seconds", r.seconds},
                        {"gradient_tolerance", r.gradientTolerance},
                        {"converged", r.converged},
                        {"accepted", r.accepted == RelaxAcceptance::Stationary ? "stationary" : "feasible"},
                        {"anchor", r.anchor},
                        {"repeat_width_mm", r.repeatWidth},
                        {"course_spacing_mm", r.courseSpacing},
                        {"repeat_width_before_mm", r.repeatWidthBefore},
                        {"course_spacing_before_mm", r.courseSpacingBefore},
                        {"clearance_before_mm", r.clearanceBefore},
                        {"clearance_mm", r.clearance},
                        {"max_stretch", r.maxStretch},
                        {"crossings", r.crossingCount},
                        {"samples_per_span", r.samplesPerSpan},
                        {"stitch_length_mm", r.stitchLength},
                        {"yarn_diameter_mm", r.yarnDiameter}};
  if (!r.anchorStages.empty()) {
    nlohmann::json stages = nlohmann::json::array();
    for (const AnchorStage& a : r.anchorStages) {
      stages.push_back({{"anchor", a.anchor}, {"repeat_width_mm", a.repeatWidth},
                        {"course_spacing_mm", a.courseSpacing}, {"thickness_mm", a.thickness},
                        {"bending_energy", a.bendingEnergy}, {"gradient_norm", a.gradientNorm},
                        {"clearance_mm", a.clearance}, {"max_stretch", a.maxStretch},
                        {"iterations", a.iterations}, {"stationary", a.stationary}});
      if (a.takeDown > 0.0) stages.back()["take_down"] = a.takeDown;
    }
    out["anchor_stages"] = std::move(stages);
  }
  if (r.friction > 0.0) {
    out["friction"] = r.friction;
    out["friction_energy"] = r.frictionEnergy;
    out["friction_pairs"] = r.frictionPairs;
    out["friction_force"] = r.frictionForce;
  }
  if (r.takeDown > 0.0) out["take_down"] = r.takeDown;
  return out;
}

}  // namespace knitsim
