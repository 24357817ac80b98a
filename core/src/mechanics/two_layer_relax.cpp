#include "knitsim/mechanics/two_layer_relax.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "knitsim/errors.hpp"
#include "knitsim/geometry/interpolation.hpp"
#include "knitsim/geometry/loop_length.hpp"
#include "knitsim/mechanics/relax_progress.hpp"
#include "projected_crossing.hpp"
#include "repeat_solver.hpp"

namespace knitsim {

namespace {

using VecX = Eigen::VectorXd;
using mechanics::RepeatEnergy;
constexpr double kInf = std::numeric_limits<double>::infinity();

size_t idx(long i) {
  return static_cast<size_t>(i);
}

// The bending energy's weight in the clearing (a smoothing beside the anchor, see the header).
constexpr double kClearBending = 0.1;
// Samples a knot span of the polyline the crossings are found on.
constexpr int kCrossingSamples = 2;
// Contact samples a knot span of the physical relaxation (relaxTwoLayerPhysically).
constexpr int kPhysicalSamples = 8;

// A course made right to left as the same curve run left to right: its points in reverse order
// (the first the end of the course, P0 moved by the drift), its parameters 1 - t, its cells
// reversed. The periodic cubic through them is the same curve reversed (the interpolation is
// unique and its knots are the parameters).
CoursePath reversed(const CoursePath& p) {
  const size_t n = p.dataPoints.size();
  CoursePath r = p;
  r.dataPoints[0] = p.dataPoints[0] + p.curve.drift();
  r.parameters[0] = 0.0;
  for (size_t k = 1; k < n; ++k) {
    r.dataPoints[k] = p.dataPoints[n - k];
    r.parameters[k] = 1.0 - p.parameters[n - k];
  }
  std::reverse(r.cells.begin(), r.cells.end());
  r.curve = interpolatePeriodic(r.dataPoints, -p.curve.drift(), r.parameters, 3).curve;
  return r;
}

// The drawn order again, from points of the reversed course: P0 = Q0 - drift, P_j = Q_{N-j}.
std::vector<Vec3> unreversed(const std::vector<Vec3>& q, const Vec3& drawnDrift) {
  std::vector<Vec3> p;
  if (q.empty()) return p;
  p.reserve(q.size());
  p.push_back(q.front() - drawnDrift);
  for (auto it = q.rbegin(); it + 1 != q.rend(); ++it) p.push_back(*it);
  return p;
}

// A quarter turn about z, and back: a tube's drift (0, C, 0) along +x.
Vec3 turned(const Vec3& p) {
  return {p.y(), -p.x(), p.z()};
}
Vec3 turnedBack(const Vec3& p) {
  return {-p.y(), p.x(), p.z()};
}

bool samePoints(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if ((a[k] - b[k]).norm() > tol) return false;
  return true;
}

std::vector<int> divisors(int n) {
  std::vector<int> out;
  for (int k = 1; k <= n; ++k)
    if (n % k == 0) out.push_back(k);
  return out;
}

// The body as RepeatEnergy's repeat (see the header): rows × slots of paths, every one running
// along +x with the repeat's drift.
struct Repeat {
  bool tube = false;
  int rows = 1;   // p: courses (rounds) of the body in the repeat
  int cells = 0;  // q: cells of a flat course in the repeat (a tube: its round's)
  int bodyCells = 0;
  double spacing = 0.0;                           // C of the body (a tube: its round's climb)
  std::vector<std::vector<bool>> reversedCourse;  // [course][slot], flat bodies
  std::vector<std::vector<CoursePath>> start;
};

// The least repeat of `paths` (the drawn body or a relaxed one), or the one of `rows` × `cells`
// when given (the relaxed body measured on the repeat it was relaxed as).
Repeat repeatOf(const std::vector<std::vector<CoursePath>>& paths, double courseSpacing, double tol,
                int rows = 0, int cells = 0) {
  Repeat rep;
  const int m = static_cast<int>(paths.size());
  if (m == 0 || paths.front().empty()) throw InvalidInputError("a two-layer body has no courses");
  size_t closed = 0;
  for (const auto& row : paths)
    for (const CoursePath& p : row) closed += p.curve.drift().x() == 0.0 ? 1U : 0U;
  rep.tube = closed > 0;
  rep.bodyCells = paths.front().front().columns();
  for (const auto& row : paths)
    for (const CoursePath& p : row)
      if (p.columns() != rep.bodyCells || (p.curve.drift().x() == 0.0) != rep.tube)
        throw InvalidParameterError("relax",
                                    "a two-layer body mixes rounds of a tube and courses knitted "
                                    "flat, or its courses differ in length: it is not relaxed");
  if (rep.tube) {
    for (const auto& row : paths)
      if (row.size() != 1) throw InvalidParameterError("relax", "a tube's round has one yarn");
    rep.spacing = paths.front().front().curve.drift().y();
    // The fewest rounds after which the rounds recur (course coordinates: a round repeated is the
    // same points).
    if (rows == 0)
      for (const int p : divisors(m)) {
        bool recurs = true;
        for (int i = p; i < m && recurs; ++i)
          recurs = paths[idx(i)][0].cells == paths[idx(i % p)][0].cells &&
                   samePoints(paths[idx(i)][0].dataPoints, paths[idx(i % p)][0].dataPoints, tol);
        if (recurs) {
          rows = p;
          break;
        }
      }
    rep.rows = rows;
    rep.cells = rep.bodyCells;
    // The p rounds as one yarn, turned so that it climbs along +x.
    CoursePath joined = paths.front().front();
    joined.cells.clear();
    joined.dataPoints.clear();
    joined.parameters.clear();
    for (int j = 0; j < rows; ++j) {
      const CoursePath& r = paths[idx(j)][0];
      joined.cells.insert(joined.cells.end(), r.cells.begin(), r.cells.end());
      for (size_t k = 0; k < r.dataPoints.size(); ++k) {
        joined.dataPoints.push_back(turned(r.dataPoints[k] + Vec3(0.0, j * rep.spacing, 0.0)));
        joined.parameters.push_back((j + r.parameters[k]) / rows);
      }
    }
    const Vec3 drift = turned(Vec3(0.0, rows * rep.spacing, 0.0));
    joined.curve = interpolatePeriodic(joined.dataPoints, drift, joined.parameters, 3).curve;
    rep.start = {{std::move(joined)}};
    return rep;
  }
  rep.spacing = courseSpacing;
  std::vector<std::vector<CoursePath>> oriented(idx(m));
  rep.reversedCourse.resize(idx(m));
  for (int i = 0; i < m; ++i)
    for (const CoursePath& p : paths[idx(i)]) {
      const bool back = p.curve.drift().x() < 0.0;
      rep.reversedCourse[idx(i)].push_back(back);
      oriented[idx(i)].push_back(back ? reversed(p) : p);
    }
  const Vec3 span = oriented.front().front().curve.drift();
  for (const auto& row : oriented)
    for (const CoursePath& p : row)
      if ((p.curve.drift() - span).norm() > tol)
        throw InvalidParameterError("relax",
                                    "the courses of a two-layer body span different needles: it is "
                                    "not relaxed");
  if (rows == 0)
    for (const int p : divisors(m)) {
      bool recurs = true;
      for (int i = p; i < m && recurs; ++i) {
        const auto& a = oriented[idx(i)];
        const auto& b = oriented[idx(i % p)];
        recurs = a.size() == b.size();
        for (size_t s = 0; s < a.size() && recurs; ++s)
          recurs = a[s].cells == b[s].cells && samePoints(a[s].dataPoints, b[s].dataPoints, tol);
      }
      if (recurs) {
        rows = p;
        break;
      }
    }
  rep.rows = rows;
  // The fewest cells after which every course of the repeat recurs, moved by their span.
  const int n = rep.bodyCells;
  const auto recursAfter = [&](int q, Vec3& shift) {
    const CoursePath& first = oriented.front().front();
    shift = first.dataPoints[idx(long{kCellDataPoints} * q) % first.dataPoints.size()] -
            first.dataPoints[0];
    if (q == n) shift = span;
    if (std::abs(shift.y()) > tol || std::abs(shift.z()) > tol ||
        (shift * (static_cast<double>(n) / q) - span).norm() > tol)
      return false;
    for (int i = 0; i < rows; ++i)
      for (const CoursePath& p : oriented[idx(i)]) {
        for (int j = q; j < n; ++j)
          if (p.cells[idx(j)] != p.cells[idx(j - q)]) return false;
        for (size_t k = idx(long{kCellDataPoints} * q); k < p.dataPoints.size(); ++k)
          if ((p.dataPoints[k] - p.dataPoints[k - idx(long{kCellDataPoints} * q)] - shift).norm() >
              tol)
            return false;
      }
    return true;
  };
  Vec3 shift = span;
  if (cells == 0) {
    for (const int q : divisors(n))
      if (recursAfter(q, shift)) {
        cells = q;
        break;
      }
  } else if (!recursAfter(cells, shift)) {
    throw NumericalError("relax: the relaxed two-layer body is not tiled by its repeat");
  }
  rep.cells = cells;
  const double share = static_cast<double>(n) / cells;
  rep.start.resize(idx(rows));
  for (int i = 0; i < rows; ++i)
    for (const CoursePath& p : oriented[idx(i)]) {
      CoursePath r = p;
      const size_t points = idx(long{kCellDataPoints} * cells);
      r.cells.resize(idx(cells));
      r.dataPoints.resize(points);
      r.parameters.resize(points);
      for (double& t : r.parameters) t *= share;
      r.curve = interpolatePeriodic(r.dataPoints, shift, r.parameters, 3).curve;
      rep.start[idx(i)].push_back(std::move(r));
    }
  return rep;
}

// The repeat's relaxed data points, [row][slot], in mm, in the repeat's frame: its curves (the
// variables' control points, the start's knots, the drift x[wi]) at the start's parameters.
std::vector<std::vector<std::vector<Vec3>>> repeatPoints(const Repeat& rep, const VecX& x,
                                                         double scale) {
  std::vector<std::vector<std::vector<Vec3>>> out(rep.start.size());
  const Eigen::Index wi = x.size() - 2;
  const Vec3 drift(x[wi] * scale, 0.0, 0.0);
  Eigen::Index offset = 0;
  for (size_t r = 0; r < rep.start.size(); ++r)
    for (const CoursePath& p : rep.start[r]) {
      const int n = p.curve.periodSize();
      std::vector<Vec3> control(idx(n));
      for (int k = 0; k < n; ++k) control[idx(k)] = x.segment<3>(offset + 3 * k) * scale;
      offset += 3 * n;
      const PeriodicCurve curve(3, p.curve.periodKnots(), std::move(control), drift);
      std::vector<Vec3> points;
      points.reserve(p.parameters.size());
      for (const double t : p.parameters) points.push_back(curve.point(t));
      out[r].push_back(std::move(points));
    }
  return out;
}

// The body's courses from the repeat's relaxed points: tiled, turned back, and each course
// interpolated again through its points with its drawn parameters (C² cubics). `relaxedSpan`: a
// flat course's drift is the relaxed span (the physical relaxation's free period), not the drawn.
std::vector<std::vector<CoursePath>> bodyPaths(const Repeat& rep, const VecX& x, double scale,
                                               const std::vector<std::vector<CoursePath>>& drawn,
                                               bool relaxedSpan = false) {
  const auto points = repeatPoints(rep, x, scale);
  const Eigen::Index wi = x.size() - 2;
  std::vector<std::vector<CoursePath>> out = drawn;
  if (rep.tube) {
    const double climb = x[wi] * scale / rep.rows;  // the relaxed C
    const size_t perRound = idx(long{kCellDataPoints} * rep.cells);
    for (size_t i = 0; i < out.size(); ++i) {
      const size_t j = i % idx(rep.rows);
      CoursePath& p = out[i][0];
      for (size_t k = 0; k < perRound; ++k)
        p.dataPoints[k] = turnedBack(points[0][0][j * perRound + k]) -
                          Vec3(0.0, static_cast<double>(j) * climb, 0.0);
      p.curve = interpolatePeriodic(p.dataPoints, Vec3(0.0, climb, 0.0), p.parameters, 3).curve;
    }
    return out;
  }
  const Vec3 shift(x[wi] * scale, 0.0, 0.0);
  const size_t perRepeat = idx(long{kCellDataPoints} * rep.cells);
  for (size_t i = 0; i < out.size(); ++i)
    for (size_t s = 0; s < out[i].size(); ++s) {
      CoursePath& p = out[i][s];
      const auto& r = points[i % idx(rep.rows)][s];
      std::vector<Vec3> q(p.dataPoints.size());
      for (size_t k = 0; k < q.size(); ++k)
        q[k] = r[k % perRepeat] + static_cast<double>(k / perRepeat) * shift;
      const double span = x[wi] * scale * rep.bodyCells / rep.cells;
      const Vec3 drift = !relaxedSpan                ? p.curve.drift()
                         : rep.reversedCourse[i][s] ? Vec3(-span, 0.0, 0.0)
                                                    : Vec3(span, 0.0, 0.0);
      p.dataPoints = rep.reversedCourse[i][s] ? unreversed(q, drift) : q;
      p.curve = interpolatePeriodic(p.dataPoints, drift, p.parameters, 3).curve;
    }
  return out;
}

// Every crossing of the repeat's yarns in the xy projection, as RepeatEnergy::crossings finds
// them (each pair once: yarn a against yarn b >= a moved by (sx, sy) repeats; which is in front,
// and the knot-theory sign), but on a polyline of kCrossingSamples points a knot span and with a
// grid over the projection: RepeatEnergy::crossings compares every pair of samples of every pair
// of yarns, 20 s for a jacquard's repeat of 16 yarns. Positions ua, ub are polyline indices.
std::vector<RepeatEnergy::Crossing> crossingsOf(const std::vector<std::vector<CoursePath>>& start,
                                                double rowSpacing, double hrep) {
  struct Poly {
    std::vector<Vec3> points;  // one period and the next period's first point
  };
  std::vector<Poly> yarns;
  double wrep = 0.0;
  double xmin = kInf, xmax = -kInf, ymin = kInf, ymax = -kInf;
  for (size_t r = 0; r < start.size(); ++r)
    for (const CoursePath& p : start[r]) {
      Poly y;
      const long n = p.curve.periodSize();
      wrep = p.curve.drift().x();
      // Off the knots (at (k + 1/2)/K of each span), as RepeatEnergy's Gauss points are: the data
      // points of a jacquard's yarns meet at the cells' corners, exactly on each other in xy.
      for (long k = 0; k <= n * kCrossingSamples; ++k) {
        const long s = k / kCrossingSamples;
        const double f = (static_cast<double>(k % kCrossingSamples) + 0.5) / kCrossingSamples;
        const double u = p.curve.knot(s) + f * (p.curve.knot(s + 1) - p.curve.knot(s));
        y.points.push_back(p.curve.point(u) + Vec3(0.0, static_cast<double>(r) * rowSpacing, 0.0));
        xmin = std::min(xmin, y.points.back().x()), xmax = std::max(xmax, y.points.back().x());
        ymin = std::min(ymin, y.points.back().y()), ymax = std::max(ymax, y.points.back().y());
      }
      yarns.push_back(std::move(y));
    }
  std::vector<RepeatEnergy::Crossing> found;
  if (yarns.empty() || !(wrep > 0.0) || !(hrep > 0.0)) return found;
  const int rx = static_cast<int>(std::ceil((xmax - xmin) / wrep)) + 1;
  const int ry = static_cast<int>(std::ceil((ymax - ymin) / hrep)) + 1;
  // The grid: every segment of every yarn and image, by the cells its box covers.
  double longest = 0.0;
  for (const Poly& y : yarns)
    for (size_t i = 0; i + 1 < y.points.size(); ++i)
      longest = std::max(longest, (y.points[i + 1] - y.points[i]).head<2>().cwiseAbs().maxCoeff());
  const double cell = std::max(longest, 1e-9);
  struct Segment {
    int yarn, index, sx, sy;
  };
  std::map<std::pair<long, long>, std::vector<Segment>> grid;
  const auto key = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
  const auto shifted = [&](int yarn, int index, int sx, int sy, int end) {
    return Vec3(yarns[idx(yarn)].points[idx(index + end)] + Vec3(sx * wrep, sy * hrep, 0.0));
  };
  for (int b = 0; b < static_cast<int>(yarns.size()); ++b)
    for (int sx = -rx; sx <= rx; ++sx)
      for (int sy = -ry; sy <= ry; ++sy)
        for (int j = 0; j + 1 < static_cast<int>(yarns[idx(b)].points.size()); ++j) {
          const Vec3 p = shifted(b, j, sx, sy, 0), q = shifted(b, j, sx, sy, 1);
          // Only what can meet the unshifted repeat.
          if (std::max(p.x(), q.x()) < xmin - cell || std::min(p.x(), q.x()) > xmax + cell ||
              std::max(p.y(), q.y()) < ymin - cell || std::min(p.y(), q.y()) > ymax + cell)
            continue;
          for (long gx = key(std::min(p.x(), q.x())); gx <= key(std::max(p.x(), q.x())); ++gx)
            for (long gy = key(std::min(p.y(), q.y())); gy <= key(std::max(p.y(), q.y())); ++gy)
              grid[{gx, gy}].push_back({b, j, sx, sy});
        }
  std::vector<std::array<int, 5>> seen;  // (a, i, b, j·, image) pairs met in several cells
  for (int a = 0; a < static_cast<int>(yarns.size()); ++a)
    for (int i = 0; i + 1 < static_cast<int>(yarns[idx(a)].points.size()); ++i) {
      const Vec3 a0 = shifted(a, i, 0, 0, 0), a1 = shifted(a, i, 0, 0, 1);
      seen.clear();
      for (long gx = key(std::min(a0.x(), a1.x())); gx <= key(std::max(a0.x(), a1.x())); ++gx)
        for (long gy = key(std::min(a0.y(), a1.y())); gy <= key(std::max(a0.y(), a1.y())); ++gy) {
          const auto it = grid.find({gx, gy});
          if (it == grid.end()) continue;
          for (const Segment& sb : it->second) {
            const int b = sb.yarn, j = sb.index, sx = sb.sx, sy = sb.sy;
            if (b < a) continue;
            if (a == b && (sx < 0 || (sx == 0 && sy < 0))) continue;
            if (a == b && sx == 0 && sy == 0 && j <= i) continue;
            // Neighbours along one yarn (across the period's end too) share a point, no crossing.
            const long period = static_cast<long>(yarns[idx(a)].points.size()) - 1;
            if (a == b && sy == 0 && std::abs(i - (j + sx * period)) <= 1) continue;
            const std::array<int, 5> tag{b, j, sx, sy, 0};
            if (std::find(seen.begin(), seen.end(), tag) != seen.end()) continue;
            seen.push_back(tag);
            const Vec3 b0 = shifted(b, j, sx, sy, 0), b1 = shifted(b, j, sx, sy, 1);
            const auto c = mechanics::projectedCrossing(a0, a1, b0, b1);
            if (!c) continue;
            found.push_back({a, b, sx, sy, i + c->t, j + c->w, c->front, c->hand});
          }
        }
    }
  std::sort(found.begin(), found.end(), [](const auto& l, const auto& r) {
    return std::tie(l.a, l.b, l.sx, l.sy, l.ua) < std::tie(r.a, r.b, r.sx, r.sy, r.ua);
  });
  return found;
}

// The heads each knit cell of the repeat is pulled through (RepeatEnergy::pairSides): the loops
// last made on its needle of its bed in the courses below, down through any tucks held there (a
// course that leaves the needle holds its loop: interlock's parents are two courses down). The
// body's courses recur every rep.rows, so the courses below course 0 are the repeat's moved down
// a repeat (sy = -1 for a flat body; a tube's rounds are one helix along +x: sx = -1).
std::vector<std::vector<std::vector<RepeatEnergy::Parent>>> parentsOf(const Repeat& rep,
                                                                      const TwoLayerBody& body) {
  const int p = rep.rows, n = rep.bodyCells;
  const auto mod = [](int a, int m) { return ((a % m) + m) % m; };
  // The repeat's cell of loop k of course i (i < p), and its yarn.
  const auto cellOf = [&](int i, int k) {
    if (rep.tube) return i * n + k;
    return mod(rep.reversedCourse[idx(i)][0] ? n - 1 - k : k, rep.cells);
  };
  // The repeat's yarn of row i that carries `carrier` (a course of one yarn: that one; a
  // jacquard's course has a yarn per carrier, CoursePath::color).
  const auto yarnOf = [&](int i, int carrier) {
    int base = 0;
    for (int r = 0; r < i; ++r) base += static_cast<int>(rep.start[idx(r)].size());
    const auto& row = rep.start[idx(i)];
    if (row.size() == 1) return base;
    for (size_t s = 0; s < row.size(); ++s)
      if (row[s].color == carrier) return base + static_cast<int>(s);
    throw InvalidInputError("relax: a loop's carrier has no yarn in its course");
  };
  std::vector<std::vector<std::vector<RepeatEnergy::Parent>>> out;
  const auto parentsOfLoop = [&](int i, int k) {
    std::vector<RepeatEnergy::Parent> heads;
    const LayerLoop& l = body.courses[idx(i)].loops[idx(k)];
    for (int down = 1; down <= 2 * p; ++down) {
      const int j = i - down, jr = mod(j, p);
      const int wrap = (j - jr) / p;
      bool loopFound = false;
      const auto& below = body.courses[idx(jr)].loops;
      for (int kk = 0; kk < static_cast<int>(below.size()); ++kk) {
        const LayerLoop& b = below[idx(kk)];
        if (b.loop < 0 || b.back != l.back || b.column != l.column) continue;
        RepeatEnergy::Parent h;
        h.yarn = rep.tube ? 0 : yarnOf(jr, b.yarn);
        h.cell = cellOf(jr, kk);
        h.sy = rep.tube ? 0 : wrap;
        if (rep.tube) h.sx = wrap;
        heads.push_back(h);
        loopFound = loopFound || b.type != StitchType::Tuck;
      }
      if (loopFound) break;
    }
    return heads;
  };
  if (rep.tube) {
    out.emplace_back(idx(long{p} * n));
    for (int j = 0; j < p; ++j)
      for (int k = 0; k < n; ++k) out[0][idx(cellOf(j, k))] = parentsOfLoop(j, k);
    return out;
  }
  for (int r = 0; r < p; ++r)
    for (size_t s = 0; s < rep.start[idx(r)].size(); ++s) {
      out.emplace_back(idx(rep.cells));
      for (int c = 0; c < rep.cells; ++c) {
        const int k = rep.reversedCourse[idx(r)][s] ? n - 1 - c : c;
        // A jacquard's yarn makes only its own carrier's loops (it misses the others).
        if (rep.start[idx(r)].size() > 1 && body.courses[idx(r)].loops[idx(k)].yarn != rep.start[idx(r)][s].color)
          continue;
        out.back()[idx(c)] = parentsOfLoop(r, k);
      }
    }
  return out;
}

// Each cell's drawn yarn, measured by the energy's own quadrature (targets 1: stretch = ℓ - 1).
std::vector<std::vector<double>> drawnLengths(const Repeat& rep, double scale, double d, int samples) {
  std::vector<std::vector<double>> ones;
  for (const auto& row : rep.start)
    for (const CoursePath& p : row) ones.emplace_back(idx(p.columns()), 1.0);
  std::vector<std::vector<double>> targets;
  const RepeatEnergy probe(rep.start, scale, ones, d, samples);
  const VecX l = probe.stretch(probe.startVariables()).array() + 1.0;
  Eigen::Index k = 0;
  for (const auto& cellsOf : ones) {
    targets.emplace_back();
    for (size_t c = 0; c < cellsOf.size(); ++c) targets.back().push_back(l[k++]);
  }
  return targets;
}

// A tube's width laid flat: half the perimeter of the convex hull of its centrelines' cross-section
// (x, z of the drawn frame; y and z of the turned one).
double flatTubeWidth(const std::vector<Vec3>& points) {
  std::vector<std::pair<double, double>> q;
  q.reserve(points.size());
  for (const Vec3& v : points) q.emplace_back(v.y(), v.z());
  std::sort(q.begin(), q.end());
  q.erase(std::unique(q.begin(), q.end()), q.end());
  if (q.size() < 3) return 0.0;
  const auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> hull(2 * q.size());
  size_t k = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], q[i]) <= 0.0) --k;
    hull[k++] = q[i];
  }
  for (size_t i = q.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], q[i - 1]) <= 0.0) --k;
    hull[k++] = q[i - 1];
  }
  hull.resize(k - 1);
  double perimeter = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    perimeter += std::hypot(b.first - a.first, b.second - a.second);
  }
  return 0.5 * perimeter;
}

}  // namespace

namespace mechanics {

bool sameFronts(const std::vector<RepeatEnergy::Crossing>& before,
                const std::vector<RepeatEnergy::Crossing>& after, double reach) {
  for (const RepeatEnergy::Crossing& c : before) {
    // The nearest crossing after of the same two yarns and images, near it along both (the lists
    // are sorted by yarns and images).
    const RepeatEnergy::Crossing* nearest = nullptr;
    double gap = reach;
    const auto key = std::tie(c.a, c.b, c.sx, c.sy);
    auto it = std::lower_bound(after.begin(), after.end(), c, [](const auto& l, const auto& r) {
      return std::tie(l.a, l.b, l.sx, l.sy) < std::tie(r.a, r.b, r.sx, r.sy);
    });
    for (; it != after.end() && std::tie(it->a, it->b, it->sx, it->sy) == key; ++it)
      if (const double g = std::max(std::abs(it->ua - c.ua), std::abs(it->ub - c.ub)); g <= gap)
        gap = g, nearest = &*it;
    if (nearest && nearest->sign != c.sign) return false;
  }
  return true;
}

}  // namespace mechanics

namespace {

// The end of one round of the lengths' augmented Lagrangian, shared by the clearing and the
// physical stages: x's stretch into `stretch`, the multipliers moved by it, and the penalty raised
// 4 times (up to 1e7) while the largest stretch does not fall below a quarter of the last round's,
// and only while it is at least `heldBelow` (0: whatever it is). Returns the largest stretch, also
// left in lastStretch.
double endLengthRound(const RepeatEnergy& energy, const VecX& x, VecX& stretch, VecX& multipliers,
                      double& penalty, double& lastStretch, double heldBelow) {
  stretch = energy.stretch(x);
  multipliers += penalty * stretch;
  const double worst = stretch.cwiseAbs().maxCoeff();
  if (worst > 0.25 * lastStretch && worst >= heldBelow) penalty = std::min(penalty * 4.0, 1e7);
  lastStretch = worst;
  return worst;
}

// relaxTwoLayer on the repeat of `rows` courses (0: the least that recurs).
PhysicalRelaxation clearTwoLayer(const TwoLayerBody& body,
                                 const std::vector<std::vector<CoursePath>>& drawn,
                                 const LoopParameters& loop, double yarnDiameter,
                                 const PhysicalRelaxOptions& options, int rows) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!std::isfinite(yarnDiameter) || yarnDiameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0");
  if (drawn.size() != body.courses.size())
    throw InvalidInputError("the drawn paths are not the body's courses");
  const double scale = loopLength(loop);  // the variables' unit: a Table I loop's yarn
  const double tol = 1e-9 * scale;
  Repeat rep = repeatOf(drawn, loop.courseSpacing, tol, rows);
  const double d = yarnDiameter / scale;
  const std::vector<std::vector<double>> targets = drawnLengths(rep, scale, d, options.samplesPerSpan);
  RepeatEnergy energy(rep.start, scale, targets, d, options.samplesPerSpan);
  energy.setThreads(options.threads);  // PhysicalRelaxOptions::threads: the same bits on either
  VecX x = energy.startVariables();
  const Eigen::Index wi = x.size() - 2, ci = x.size() - 1;
  if (rep.tube) {
    // Across the tube nothing repeats: a y period far wider than the tube.
    double lo = kInf, hi = -kInf;
    for (const Vec3& p : rep.start[0][0].dataPoints)
      lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
    x[ci] = (3.0 * (hi - lo) + 20.0 * yarnDiameter) / scale;
  } else {
    x[ci] = rep.spacing / scale;
  }
  PhysicalRelaxation report;
  report.yarnDiameter = yarnDiameter;
  report.stitchLength = scale;
  report.samplesPerSpan = options.samplesPerSpan;
  report.threads = energy.threads();
  // The body's width across its needles: not relaxed (held by the clearing; round a tube closed).
  report.repeatWidthBefore = body.columns * loop.loopWidth;
  report.courseSpacingBefore = rep.tube ? rep.spacing : loop.courseSpacing;
  report.clearanceBefore = energy.clearance(x, 2.0 * d) * scale;
  const double rowSpacing = rep.tube ? 0.0 : rep.spacing,
               hrep = rep.tube ? x[ci] * scale : rep.rows * rep.spacing;
  const auto crossingsBefore = crossingsOf(rep.start, rowSpacing, hrep);
  const double anchor = std::max(options.anchor, 1.0);
  report.anchor = anchor;
  // Yarns that clear d already are left as drawn (a bare --relax moves them only as far as it
  // takes).
  if (report.clearanceBefore >= yarnDiameter * (1.0 - options.clearanceMargin)) {
    report.paths = drawn;
    report.clearance = report.clearanceBefore;
    report.courseSpacing = loop.courseSpacing;
    report.crossingCount = static_cast<int>(crossingsBefore.size());
    report.converged = true;
    report.seconds = elapsed();
    return report;
  }

  VecX g0 = VecX::Zero(x.size());
  const double bend0 = energy.bending(x, g0);
  const double bendingWeight = kClearBending;
  const double cells = std::max(1, energy.cellCount());
  // The clearing's barrier starts stiff against its anchor: it makes room in a stage or two.
  double stiffness = 0.3 * bend0 / cells;
  const VecX anchorAt = x;
  const double anchorStiffness = anchor * bend0 / (std::max(1, energy.yarnCount()) * d * d);
  VecX multipliers = VecX::Zero(energy.cellCount());
  double penalty = 2e3;
  const double finalFloor = d * (1.0 - 0.5 * options.clearanceMargin);
  const double finalActivation = d * (1.0 + options.activation);
  const double need = d * (1.0 - options.clearanceMargin);
  const double accept = options.gradientTolerance * (1.0 + bendingWeight * bend0);
  double rmin = energy.sampledClearance(x, 2.0 * d);
  double floorNow = 0.0, floorBoost = 0.0, gradientNorm = kInf, clearance = 0.0;
  int iterations = 0;
  bool finalStage = false;
  VecX stretch = energy.stretch(x);
  for (int stage = 0; stage < options.maxStages; ++stage) {
    finalStage = rmin >= (finalFloor + floorBoost) * (1.0 + 1e-9);
    double floor = finalStage ? finalFloor + floorBoost
                              : std::max(floorNow, std::min(finalFloor + floorBoost, 0.97 * rmin));
    double activation = finalActivation + floorBoost;
    if (!finalStage) activation = std::max(activation, floor * 1.05);
    if (activation <= floor * 1.001) activation = floor * 1.05;
    floorNow = floor;
    mechanics::RepeatObjective f(energy);
    f.floor = floor, f.activation = activation, f.stiffness = stiffness, f.penalty = penalty;
    f.maxMove = 0.3 * floor, f.bending = bendingWeight, f.multipliers = &multipliers;
    if (anchor > 0.0) f.anchorAt = &anchorAt, f.anchorStiffness = anchorStiffness;
    f.held = {wi, ci};
    const int rounds = finalStage ? 16 : 1;
    double lastStretch = kInf;
    for (int round = 0; round < rounds; ++round) {
      f.best.resize(0);
      f.bestEnergy = kInf;
      f.penalty = penalty;
      const int budget =
          std::min(options.maxIterations - iterations, finalStage ? 3000 : options.stageIterations);
      // The clearing asks for a feasible state, not a deep minimum: LBFGS stops at the acceptance
      // gradient, and the rounds update the lengths' multipliers.
      const mechanics::StageResult r = mechanics::minimize(f, x, budget, accept, 0);
      iterations += r.iterations;
      gradientNorm = r.gradientNorm;
      const double worst = endLengthRound(energy, x, stretch, multipliers, penalty, lastStretch, 0.0);
      reportRelaxProgress({.method = "clear",
                           .stage = report.stages + 1,
                           .finalStage = finalStage,
                           .radiusFraction = floor / d,
                           .iterations = iterations,
                           .maxIterations = options.maxIterations,
                           .energy = f.bestEnergy,
                           .gradientNorm = gradientNorm,
                           .gradientTolerance = accept,
                           .maxStretch = worst,
                           .seconds = elapsed()});
      if (!finalStage) break;
      if (worst < options.maxStretch && gradientNorm <= accept) break;
      if (iterations >= options.maxIterations) break;
    }
    ++report.stages;
    const double before = rmin;
    rmin = energy.sampledClearance(x, 2.0 * d);
    if (finalStage) {
      clearance = energy.clearance(x, 2.0 * d);
      if (clearance >= need && stretch.cwiseAbs().maxCoeff() < options.maxStretch) break;
      if (clearance < need) floorBoost += (need - clearance) + 0.25 * options.clearanceMargin * d;
      // The curves keep closer than the samples by more than 2 % of d: more samples would be
      // needed, not a thicker contact (the search ends; the message says how far it got).
      if (floorBoost > 0.02 * d) break;
      if (iterations >= options.maxIterations) break;
      continue;
    }
    if (rmin < before * 1.02) stiffness *= 4.0;
    if (iterations >= options.maxIterations) break;
  }
  VecX g = VecX::Zero(x.size());
  report.contactEnergy = energy.contact(x, g, floorNow, finalActivation + floorBoost, stiffness);
  report.bendingEnergy = energy.bending(x, g);
  report.lengthEnergy = energy.length(x, g, multipliers, penalty);
  report.gradientNorm = gradientNorm;
  report.gradientTolerance = accept;
  report.iterations = iterations;
  report.repeatWidth = report.repeatWidthBefore;
  report.courseSpacing = loop.courseSpacing;

  // The result as Fabric will have it, measured again on its own curves.
  report.paths = bodyPaths(rep, x, scale, drawn);
  const Repeat check =
      repeatOf(report.paths, loop.courseSpacing, 1e-6 * scale, rep.rows, rep.cells);
  const RepeatEnergy measured(check.start, scale, targets, d, options.samplesPerSpan);
  VecX y = measured.startVariables();
  y[y.size() - 1] = x[ci];
  report.clearance = measured.clearance(y, 2.0 * d) * scale;
  report.maxStretch = measured.stretch(y).cwiseAbs().maxCoeff();
  const auto crossingsAfter = crossingsOf(check.start, rowSpacing, hrep);
  report.crossingCount = static_cast<int>(crossingsAfter.size());
  report.seconds = elapsed();
  const bool clear = report.clearance >= yarnDiameter * (1.0 - options.clearanceMargin);
  const bool held = report.maxStretch < 5e-3;
  // Every crossing still there keeps its front, and the linking numbers are kept (crossings of
  // a tube's two layers appear and vanish in pairs as they slide over each other).
  const bool kept = RepeatEnergy::crossingsKept(crossingsBefore, crossingsAfter) &&
                    mechanics::sameFronts(crossingsBefore, crossingsAfter);
  report.converged = gradientNorm <= accept;
  report.accepted = report.converged ? RelaxAcceptance::Stationary : RelaxAcceptance::Feasible;
  if (!(clear && held && kept)) {
    std::ostringstream msg;
    msg << "relax: the two-layer fabric of " << body.source << " was not cleared after "
        << iterations << " iterations in " << report.stages << " stages: clearance "
        << report.clearance << " mm of d = " << yarnDiameter << " mm, stretch " << report.maxStretch
        << " (at most 0.005)"
        << (kept ? ""
                 : ", and a crossing changed its front (" + std::to_string(crossingsBefore.size()) +
                       " crossings before, " + std::to_string(crossingsAfter.size()) + " after)");
    throw NumericalError(msg.str());
  }
  return report;
}

}  // namespace

PhysicalRelaxation relaxTwoLayer(const TwoLayerBody& body,
                                 const std::vector<std::vector<CoursePath>>& drawn,
                                 const LoopParameters& loop, double yarnDiameter,
                                 const PhysicalRelaxOptions& options) {
  return clearTwoLayer(body, drawn, loop, yarnDiameter, options, 0);
}

PhysicalRelaxation relaxTwoLayerPhysically(const TwoLayerBody& body,
                                           const std::vector<std::vector<CoursePath>>& drawn,
                                           const LoopParameters& loop, double yarnDiameter,
                                           const PhysicalRelaxOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (body.jacquard)
    throw InvalidParameterError("relax", "the double-bed jacquard of " + body.source +
                                             " is cleared by a bare --relax (anchored to the drawn "
                                             "yarns), not relaxed physically: use --relax, not "
                                             "--relax=physical");
  if (!std::isfinite(options.anchorRelease) || options.anchorRelease < 0.0 || options.anchorRelease >= 1.0)
    throw InvalidInputError("the anchor release factor must be from 0 to below 1");
  const double scale = loopLength(loop);
  const double tol = 1e-9 * scale;
  // The last courses' loops have none pulled through them (a body without a cast-on its first
  // ones too): drawn as held no course (LayerLoop::held), they differ from the rest, and a body
  // whose courses recur only inside (interlock: every loop held a course) would otherwise be one
  // repeat of all its courses. Relaxed as the repeat of the courses inside; every course of the
  // body is then drawn from it.
  int rows = repeatOf(drawn, loop.courseSpacing, tol).rows;
  for (int trim = 1; trim <= 2 && rows == static_cast<int>(drawn.size()); ++trim) {
    if (drawn.size() < idx(3 * trim)) break;
    const std::vector<std::vector<CoursePath>> inside(drawn.begin(), drawn.end() - trim);
    const int p = repeatOf(inside, loop.courseSpacing, tol).rows;
    if (2 * p <= static_cast<int>(inside.size())) rows = p;
  }
  const Repeat drawnRep = repeatOf(drawn, loop.courseSpacing, tol, rows);
  // The start: the drawn yarns cleared (relaxTwoLayer), which does the radius continuation, at
  // the samples of the relaxation (its stretches of one yarn more than 3·d apart along it are
  // those of the clearing: at a tube's edge, where the yarn turns between the layers, a pair
  // just past 3·d is close).
  PhysicalRelaxOptions clearing = options;
  clearing.anchor = std::max(1.0, options.anchor);
  clearing.samplesPerSpan = std::max(options.samplesPerSpan, kPhysicalSamples);
  const PhysicalRelaxation cleared = clearTwoLayer(body, drawn, loop, yarnDiameter, clearing, rows);
  const Repeat rep =
      repeatOf(cleared.paths, loop.courseSpacing, 1e-6 * scale, drawnRep.rows, drawnRep.cells);
  const double d = yarnDiameter / scale;
  // Table I's spans are up to 3·d long (the sinker's P0 to P9, the head's P4 to P13): with 4
  // contact samples a span a leg crossing a head comes 0.15·d closer between the samples than at
  // them (tube.k), where the loops are free to draw together. 8 samples.
  const int samples = std::max(options.samplesPerSpan, kPhysicalSamples);
  const std::vector<std::vector<double>> targets = drawnLengths(drawnRep, scale, d, samples);
  RepeatEnergy energy(rep.start, scale, targets, d, samples);
  energy.pairSides(parentsOf(rep, body), rep.tube ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
  energy.keepNeighbourList(true);
  energy.setThreads(options.threads);
  VecX x = energy.startVariables();
  const Eigen::Index wi = x.size() - 2, ci = x.size() - 1;
  if (rep.tube) {
    double lo = kInf, hi = -kInf;
    for (const Vec3& p : rep.start[0][0].dataPoints) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
    x[ci] = (3.0 * (hi - lo) + 20.0 * yarnDiameter) / scale;
  } else {
    x[ci] = rep.spacing / scale;
  }
  // The crossings of the repeat at x (in the repeat's frame).
  const auto crossingsAt = [&](const VecX& at) {
    return crossingsOf(energy.paths(at, scale), rep.tube ? 0.0 : at[ci] * scale,
                       rep.tube ? at[ci] * scale : rep.rows * at[ci] * scale);
  };
  const Repeat drawnCheck = drawnRep;
  const auto crossingsBefore =
      crossingsOf(drawnCheck.start, rep.tube ? 0.0 : rep.spacing, rep.tube ? x[ci] * scale : rep.rows * rep.spacing);
  // The body's width (a tube's laid flat) and course spacing of the repeat at x, in mm.
  const auto widthAt = [&](const VecX& at) {
    if (!rep.tube) return at[wi] * scale * rep.bodyCells / rep.cells;
    std::vector<Vec3> points;
    for (const auto& row : energy.paths(at, scale))
      for (const CoursePath& p : row) points.insert(points.end(), p.dataPoints.begin(), p.dataPoints.end());
    return flatTubeWidth(points);
  };
  const auto spacingAt = [&](const VecX& at) { return rep.tube ? at[wi] * scale / rep.rows : at[ci] * scale; };
  const auto thicknessAt = [&](const VecX& at) {
    double lo = kInf, hi = -kInf;
    for (const auto& row : energy.paths(at, scale))
      for (const CoursePath& p : row)
        for (const Vec3& v : p.dataPoints) lo = std::min(lo, v.z()), hi = std::max(hi, v.z());
    return hi - lo + yarnDiameter;
  };

  PhysicalRelaxation report;
  report.yarnDiameter = yarnDiameter;
  report.stitchLength = scale;
  report.samplesPerSpan = samples;
  report.threads = energy.threads();
  {
    const RepeatEnergy drawnEnergy(drawnRep.start, scale, targets, d, samples);
    VecX x0 = drawnEnergy.startVariables();
    x0[x0.size() - 1] = x[ci];
    report.clearanceBefore = drawnEnergy.clearance(x0, 2.0 * d) * scale;
    report.repeatWidthBefore = rep.tube ? body.columns * loop.loopWidth : widthAt(x);
  }
  report.courseSpacingBefore = rep.tube ? rep.spacing : loop.courseSpacing;

  VecX g0 = VecX::Zero(x.size());
  const double bend0 = energy.bending(x, g0);
  const double cells = std::max(1, energy.cellCount());
  // The contact 30 times stiffer than relaxPhysical's: at rest a pair pressed together sits where
  // the barrier's force meets the load, further from the floor the stiffer the barrier, where its
  // curvature (load² / stiffness) is lower and a line search still sees the energy fall. With
  // the length penalty held once the lengths are (below), tube.k is stationary at either
  // stiffness (80 560 iterations at relaxPhysical's, 42 436 here; W and C the same to 1 %).
  double stiffness = 0.03 * bend0 / cells;
  // As relaxPhysical's: a leg half a diameter on the wrong side of a head costs about a cell's
  // start bending energy.
  const double sideStiffness = 4.0 * bend0 / cells / (0.25 * d * d);
  const double anchor = options.anchor > 0.0 ? options.anchor : 1.0;
  const double anchorStiffness = anchor * bend0 / (std::max(1, energy.yarnCount()) * d * d);
  const double release = options.anchorRelease > 0.0 ? options.anchorRelease : 1.0 / 16.0;
  double anchorNow = anchorStiffness;
  const VecX anchorAt = x;
  VecX multipliers = VecX::Zero(energy.cellCount());
  double penalty = 2e3;
  const double finalFloor = d * (1.0 - 0.5 * options.clearanceMargin);
  const double finalActivation = d * (1.0 + options.activation);
  const double need = d * (1.0 - options.clearanceMargin);
  const double accept = options.gradientTolerance * (1.0 + bend0);
  double rmin = energy.sampledClearance(x, 2.0 * d);
  double floorNow = 0.0, floorBoost = 0.0, gradientNorm = kInf, clearance = 0.0;
  int iterations = cleared.iterations, stageStart = iterations;
  report.stages = cleared.stages;
  bool stationary = false;
  for (int stage = 0; stage < options.maxStages; ++stage) {
    // The cleared start clears the final floor, but for the sampling: a short radius
    // continuation where it does not.
    const double floor = std::max(floorNow, std::min(finalFloor + floorBoost, 0.97 * rmin));
    const bool atRadius = floor >= (finalFloor + floorBoost) * (1.0 - 1e-9);
    double activation = finalActivation + floorBoost;
    if (activation <= floor * 1.001) activation = floor * 1.05;
    floorNow = floor;
    mechanics::RepeatObjective f(energy);
    f.floor = floor, f.activation = activation, f.stiffness = stiffness, f.penalty = penalty;
    f.maxMove = 0.3 * floor, f.multipliers = &multipliers, f.sideStiffness = sideStiffness;
    if (anchorNow > 0.0) f.anchorAt = &anchorAt, f.anchorStiffness = anchorNow;
    if (rep.tube) f.held = {ci};  // round the tube nothing repeats
    const int rounds = !atRadius ? 1 : anchorNow > 0.0 ? 16 : 48;
    double lastStretch = kInf;
    for (int round = 0; round < rounds; ++round) {
      f.best.resize(0);
      f.bestEnergy = kInf;
      f.penalty = penalty;
      const int budget = std::min(options.maxIterations - iterations, 3000);
      // LBFGS stops at half the acceptance gradient: near the minimum the barrier's few tight
      // pairs make the gradient at the lowest energy found swing about the tolerance (tube.k:
      // 0.2 to 1.5 against 0.38 over 90 000 iterations, the energy the same to 6 digits), so a
      // deeper aim only costs iterations.
      const mechanics::StageResult r = mechanics::minimize(f, x, budget, 0.5 * accept, 20);
      iterations += r.iterations;
      gradientNorm = r.gradientNorm;
      // The penalty raised while the lengths do not follow, not once they are held: an ever
      // stiffer length term (up to 1e7) over the final stage's rounds only stalls LBFGS.
      VecX stretch;
      const double worst = endLengthRound(energy, x, stretch, multipliers, penalty, lastStretch, options.maxStretch);
      reportRelaxProgress({.method = "physical",
                           .stage = report.stages + 1,
                           .finalStage = atRadius,
                           .radiusFraction = floor / d,
                           .iterations = iterations,
                           .maxIterations = options.maxIterations,
                           .energy = f.bestEnergy,
                           .gradientNorm = gradientNorm,
                           .gradientTolerance = accept,
                           .maxStretch = worst,
                           .seconds = elapsed()});
      if (!atRadius) break;
      if (worst < options.maxStretch && gradientNorm <= 0.5 * accept) break;
      if (iterations >= options.maxIterations) break;
    }
    ++report.stages;
    const double before = rmin;
    rmin = energy.sampledClearance(x, 2.0 * d);
    if (!atRadius) {
      if (rmin < before * 1.02) stiffness *= 4.0;
      if (iterations >= options.maxIterations) break;
      continue;
    }
    clearance = energy.clearance(x, 2.0 * d);
    const double worst = energy.stretch(x).cwiseAbs().maxCoeff();
    if (clearance < need && floorBoost < 0.02 * d && iterations < options.maxIterations) {
      floorBoost += (need - clearance) + 0.25 * options.clearanceMargin * d;
      continue;
    }
    stationary = gradientNorm <= accept && worst < 5e-3 && clearance >= need &&
                 RepeatEnergy::crossingsKept(crossingsBefore, crossingsAt(x));
    AnchorStage a;
    a.anchor = anchor * anchorNow / anchorStiffness;
    a.repeatWidth = widthAt(x);
    a.courseSpacing = spacingAt(x);
    a.thickness = thicknessAt(x);
    VecX gb = VecX::Zero(x.size());
    a.bendingEnergy = energy.bending(x, gb);
    a.gradientNorm = gradientNorm;
    a.clearance = clearance * scale;
    a.maxStretch = worst;
    a.iterations = iterations - stageStart;
    a.stationary = stationary;
    report.anchorStages.push_back(a);
    stageStart = iterations;
    // Not stationary at this anchor: the minimum followed from the start is lost; going on would
    // be the jump to a far state that the continuation is there to avoid.
    if (!stationary || anchorNow == 0.0 || iterations >= options.maxIterations) break;
    anchorNow *= release;
    if (anchorNow < options.anchorReleaseFloor * anchorStiffness) anchorNow = 0.0;
  }
  VecX g = VecX::Zero(x.size());
  report.anchor = anchor * anchorNow / anchorStiffness;
  report.contactEnergy = energy.contact(x, g, floorNow, finalActivation + floorBoost, stiffness);
  report.bendingEnergy = energy.bending(x, g);
  report.lengthEnergy = energy.length(x, g, multipliers, penalty);
  report.gradientNorm = gradientNorm;
  report.gradientTolerance = accept;
  report.iterations = iterations;
  report.repeatWidth = widthAt(x);
  report.courseSpacing = spacingAt(x);

  // The result as Fabric will have it, measured again on its own curves.
  report.paths = bodyPaths(rep, x, scale, drawn, true);
  const Repeat check = repeatOf(report.paths, report.courseSpacing, 1e-6 * scale, rep.rows, rep.cells);
  const RepeatEnergy measured(check.start, scale, targets, d, samples);
  VecX y = measured.startVariables();
  y[y.size() - 1] = x[ci];
  report.clearance = measured.clearance(y, 2.0 * d) * scale;
  report.maxStretch = measured.stretch(y).cwiseAbs().maxCoeff();
  const auto crossingsAfter =
      crossingsOf(check.start, rep.tube ? 0.0 : report.courseSpacing, rep.tube ? x[ci] * scale : rep.rows * report.courseSpacing);
  report.crossingCount = static_cast<int>(crossingsAfter.size());
  report.seconds = elapsed();
  const bool clear = report.clearance >= yarnDiameter * (1.0 - options.clearanceMargin);
  const bool held = report.maxStretch < 5e-3;
  const bool kept = RepeatEnergy::crossingsKept(crossingsBefore, crossingsAfter);
  report.converged = stationary && anchorNow == 0.0 && clear && held && kept;
  report.accepted = RelaxAcceptance::Stationary;
  if (!report.converged) {
    std::ostringstream msg;
    msg << "the physical relaxation of the two-layer fabric of " << body.source
        << " did not converge after " << iterations << " iterations: gradient norm " << gradientNorm
        << " (tolerance " << accept << ") at anchor " << report.anchor << ", clearance "
        << report.clearance << " mm of d = " << yarnDiameter << " mm, stretch " << report.maxStretch
        << " (at most 0.005)"
        << (kept ? "" : ", and the linking changed (" + std::to_string(crossingsBefore.size()) +
                            " crossings before, " + std::to_string(crossingsAfter.size()) + " after)");
    throw NumericalError(msg.str());
  }
  return report;
}

}  // namespace knitsim
