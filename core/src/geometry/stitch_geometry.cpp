#include "knitsim/geometry/stitch_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "knitsim/errors.hpp"

namespace knitsim {

namespace {

constexpr double kPi = std::numbers::pi;
// How far above the sinker line a float rises at its middle, as a fraction of H.
constexpr double kFloatRise = 0.08;

size_t idx(long i) { return static_cast<size_t>(i); }

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

namespace {

// A cable's loop (moved across others, not onto a stack): drawn so that its yarn keeps clear of
// its own legs, of the loop beside it leaning the same way, of the group it crosses and of the
// course above (docs/knitout.md gives the clearances).
// - The lean is mostly linear in height (a smoothstep alone leans twice as steeply at its middle,
//   where the two legs of a loop leaning two pitches came within 0.12·d), from just below where
//   the legs leave the parent's head up to P3 and P5; the leading leg (on the side the loop leans
//   to) starts a little earlier and the trailing one a little later, so that the trailing leg
//   does not pass just above the lower part of the leading one. Its head is a little narrower.
// - Its legs part in z while they lean, the leading leg forward and the trailing one back, so that
//   the parallel legs of one loop, and of two loops leaning side by side, alternate in depth. The
//   rear group's trailing legs come back to the knit's z before they pass over the feet of the
//   course above (which lie near z = 0), and of two loops leaning side by side the one behind in
//   the lean comes forward near its head, where its leading leg meets the other's trailing leg.
// - The front group rises over the rear one while they overlap; everything comes back to the
//   knit's z at the head, which the loop above passes in front of.
constexpr double kCableLeaveBelow = 0.066;  // the lean's start below the parent's head, of H
constexpr double kCableLegLead = 0.03;      // how much earlier (later) the leading (trailing) leg leans, of H
constexpr double kCableLinear = 0.6;        // the linear share of the lean (the rest a smoothstep)
constexpr double kCableNarrowing = 0.05;    // of the head's width per two pitches of lean
constexpr double kCableDepthIn = 0.07;      // the z offsets come in over this height above the start, of H
constexpr double kCableDepthOut = 0.73;     // and go out from this height
constexpr double kCableDepthGone = 0.975;   // to this one (Table I's head is P12, P4, P13: 0.923, 1)
constexpr double kCableTop = 0.6;           // the top of the lean, where the course above's feet begin
constexpr double kCableTopIn = 0.1;         // over which the top's offsets come in (or go out)
constexpr double kCableFrontRise = 2.1;     // the front group over the rear one, in d
constexpr double kCableLegApart = 0.44;     // each leg forward or back, in d
constexpr double kCableBehindForward = 1.0; // the loop behind in the lean near its head, in d

// A wider cable (three or more loops leaning side by side, or a lean of more than two pitches):
// its legs lean three or four pitches within about half of H, a few degrees from horizontal, so
// parallel legs of neighbouring loops lie close together in the fabric's plane and the depth
// offsets must hold wherever they lean (docs/knitout.md gives the clearances):
// - every leg leans alike (no earlier leading leg: a lead of 0.03·H, which parts one loop's legs,
//   puts a leading leg of three or four pitches over the next loop's trailing leg);
// - the z offsets are in by P1, below the lean's start (coming in over the lean, they left the
//   legs at one depth where they begin to cross each other), and held to the end of the lean,
//   going out over the head only;
// - near its top the rear group moves forward as a whole (its trailing legs back to the knit's z
//   over the feet of the course above, its leading legs as far again in front), so that its legs
//   still alternate in depth;
// - its cell's parameters are centripetal (the square root of the chord), which keeps the curve
//   close to the polyline of its points where the leg turns from standing to leaning (with chord
//   length it ran level there for more than a pitch, onto the next loop's leg).
constexpr double kWideDepthFrom = 0.04;    // the z offsets come in from P9's height
constexpr double kWideDepthFull = 0.2035;  // up to P1's, of H
constexpr double kWideParameterPower = 0.5;

bool wideCable(const CellMove& move) {
  return move.shift != 0 && move.ranks > 1 && !move.stacked && (move.abreast > 2 || std::abs(move.shift) > 2);
}

void moveWideCablePoint(Vec3& p, double fx, double fy, const CellMove& move, const LoopParameters& loop,
                        int side, double leave, double done) {
  const double w = loop.loopWidth, d = loop.yarnDiameter;
  const bool leading = (fx < 0.5) == (move.shift < 0);
  const double t = std::clamp((fy - leave) / (done - leave), 0.0, 1.0);
  const double lean = (1.0 - kCableLinear) * smoothstep(t) + kCableLinear * t;
  p.x() += move.shift * w * lean - kCableNarrowing * (fx - 0.5) * w * lean * std::abs(move.shift) / 2.0;

  const double gone = smoothstep((fy - done) / (kCableDepthGone - done));
  const double over = smoothstep((fy - kWideDepthFrom) / (kWideDepthFull - kWideDepthFrom)) * (1.0 - gone);
  const double top = smoothstep((fy - kCableTop) / kCableTopIn);
  double z = move.rank == 0 ? kCableFrontRise * over : 0.0;
  z += (leading ? kCableLegApart : -kCableLegApart) * over;
  if (move.rank > 0) z += kCableLegApart * top * (1.0 - gone);
  p.z() += side * d * z;
}

void moveCablePoint(Vec3& p, double fx, double fy, const CellMove& move, const LoopParameters& loop,
                    int side, double leave, double done) {
  if (wideCable(move)) return moveWideCablePoint(p, fx, fy, move, loop, side, leave, done);
  const double w = loop.loopWidth, d = loop.yarnDiameter;
  const bool leading = (fx < 0.5) == (move.shift < 0);
  const double start = leave + (leading ? -kCableLegLead : kCableLegLead);
  const double t = std::clamp((fy - start) / (done - start), 0.0, 1.0);
  const double lean = (1.0 - kCableLinear) * smoothstep(t) + kCableLinear * t;
  p.x() += move.shift * w * lean - kCableNarrowing * (fx - 0.5) * w * lean * std::abs(move.shift) / 2.0;

  const double gone = smoothstep((fy - kCableDepthOut) / (kCableDepthGone - kCableDepthOut));
  const double over = smoothstep((fy - leave) / kCableDepthIn) * (1.0 - gone);
  const double top = smoothstep((fy - kCableTop) / kCableTopIn);
  double z = move.rank == 0 ? kCableFrontRise * over : 0.0;
  z += leading ? kCableLegApart * over : -kCableLegApart * over * (move.rank > 0 ? 1.0 - top : 1.0);
  const int behind = move.shift > 0 ? move.alongside : move.abreast - 1 - move.alongside;
  if (move.abreast > 1 && behind % 2 == 0) z += kCableBehindForward * top * (1.0 - gone);
  p.z() += side * d * z;
}

}  // namespace

namespace {

// moveLoopPoints for a loop that may be held on its new needle: heldThere courses of tucks or
// misses there after it went over (a loop moved first and then held: coursePaths draws it that
// much taller).
void moveHeldLoopPoints(std::array<Vec3, kCellDataPoints>& points, const CellMove& move,
                        const LoopParameters& loop, StitchType type, int side, int heldThere) {
  if (move.shift == 0 && move.ranks <= 1) return;
  if (type == StitchType::Miss) throw InvalidInputError("moveLoopPoints: a miss makes a float, not a loop");
  const bool cable = move.shift != 0 && move.ranks > 1 && !move.stacked;
  // The legs cross the parent's head up to H - C above the loop's base: the lean starts a little
  // below (its first tenth hardly moves them) and is done at about P3 and P5 (0.7874), where the
  // loop above meets the head. A loop held k courses (H + kC tall) moves after them, with the
  // tucks above it: its legs stand on its own needle past its neighbours' heads and lean where a
  // loop of the tucks' course would, kC higher (so it does not cut through the heads beside it).
  // A loop moved first and then held on its new needle leans where an ordinary one would, as
  // high as an ordinary loop's P3 and P5, and stands on that needle above, as tall as the loops
  // held with it.
  // The loops that stay in such a stack, held too, go behind where that loop leans: in their own
  // course (a loop moved after they were held leans, and sinks, later).
  const bool early = heldThere > 0 || (move.shift == 0 && move.stacked && move.held > 0);
  const int late = early ? 0 : move.held;
  const double h = loop.loopHeight, height = h + (move.held + heldThere) * loop.courseSpacing;
  const double leave = (std::clamp(h - loop.courseSpacing - (cable ? kCableLeaveBelow : 0.08) * h, 0.0, 0.6 * h) +
                        late * loop.courseSpacing) / height;
  // A held loop's head, wider than the loop above's feet at their height, is over by the top of
  // the loop below the child (measured: the child's feet came within 0.28·d of it leaning to 0.7).
  const double top = (h + late * loop.courseSpacing) / height;
  const double done = leave + (late > 0 ? 0.5 : 0.7) * (top - leave);
  const double d = loop.yarnDiameter;
  for (int k = 0; k < kCellDataPoints; ++k) {
    const double fx = kTableI[idx(kPathOrder[idx(k)])][0];
    const double fy = kTableI[idx(kPathOrder[idx(k)])][1];
    Vec3& p = points[idx(k)];
    if (cable) {
      moveCablePoint(p, fx, fy, move, loop, side, leave, done);
      continue;
    }
    const double lean = smoothstep((fy - leave) / (done - leave));
    p.x() += move.shift * loop.loopWidth * lean;
    // Loops leaning over others overlap them from early in the lean to late in it: a plateau.
    const double over = std::min(1.0, 6.0 * lean * (1.0 - lean));
    // Of two loops leaning side by side the second lies half a diameter further out (front or
    // back) than the first, or their parallel legs would touch.
    if (move.abreast > 1 && move.alongside % 2 == 1) p.z() += (move.rank == 0 ? 0.5 : -0.5) * side * d * over;
    if (move.ranks <= 1) continue;
    if (move.stacked) {
      // Behind the first loop of the stack from halfway through the lean up to the head.
      const double back = smoothstep((fy - leave) / (0.5 * (done - leave)));
      // A tuck in a stack has a place of its own, behind the loop held with it (loopMoves): it
      // hangs behind it as it does unmoved, and goes back to its place from low down, where the
      // loop held with it goes back to its own.
      if (move.rank > 0 && type == StitchType::Tuck)
        p.z() = -side * std::max(-side * p.z(), move.rank * d * smoothstep(fy / 0.3));
      else if (move.rank > 0)
        p.z() = (1.0 - back) * p.z() - back * side * move.rank * d;
    } else if (move.rank == 0) {
      // Loops crossing others without a shift of their own: the front ones rise where they pass
      // over the others.
      p.z() += 1.5 * side * d * over;
    }
  }
}

}  // namespace

void moveLoopPoints(std::array<Vec3, kCellDataPoints>& points, const CellMove& move,
                    const LoopParameters& loop, StitchType type, int side) {
  moveHeldLoopPoints(points, move, loop, type, side, 0);
}

std::array<Vec3, kCellDataPoints> loopCellPoints(StitchType type, const LoopParameters& loop,
                                                 int held, int tuckSide,
                                                 const LoopDisplacements& displacements) {
  if (type == StitchType::Miss)
    throw InvalidInputError("loopCellPoints: a miss makes a float, not a loop");
  const double height = loop.loopHeight + held * loop.courseSpacing;
  std::array<Vec3, kCellDataPoints> points;
  for (int k = 0; k < kCellDataPoints; ++k) {
    const int id = kPathOrder[idx(k)];
    const double fx = kTableI[idx(id)][0];
    const double fy = kTableI[idx(id)][1];
    Vec3 p(fx * loop.loopWidth, fy * height, 0.0);
    // sin(π·fy) vanishes at the sinker base and the head; the exact zeros are kept exact, as in
    // loopDataPoint.
    const double wave = (fy == 0.0 || fy == 1.0) ? 0.0 : std::sin(kPi * fy);
    switch (type) {
      case StitchType::Knit:
        p.z() = loop.thickness * wave;
        p += displacements[idx(id)];
        break;
      case StitchType::Purl: {
        p.z() = -(loop.thickness * wave);
        Vec3 d = displacements[idx(id)];
        d.z() = -d.z();
        p += d;
        break;
      }
      case StitchType::Tuck:
        p.z() = -tuckSide * loop.thickness * std::sin(0.5 * kPi * fy);
        break;
      case StitchType::Miss:
        break;
    }
    points[idx(k)] = p;
  }
  return points;
}

std::vector<std::vector<CoursePath>> coursePaths(const StitchPattern& pattern,
                                                 const LoopParameters& loop,
                                                 const LoopDisplacements& displacements,
                                                 const LoopMoves* moves) {
  if (moves && (moves->rows != pattern.rows() || moves->columns != pattern.columns()))
    throw InvalidInputError("coursePaths: the moves' " + std::to_string(moves->rows) + " x " +
                            std::to_string(moves->columns) + " cells are not the pattern's " +
                            std::to_string(pattern.rows()) + " x " + std::to_string(pattern.columns()));
  const int columns = pattern.columns();
  const double w = loop.loopWidth;
  std::vector<std::vector<CoursePath>> rows(idx(pattern.rows()));
  for (int i = 0; i < pattern.rows(); ++i) {
    const PatternCourse& course = pattern.course(i);
    const double cornerDepth = course.colors.size() > 1 ? loop.yarnDiameter : 0.0;
    std::vector<CoursePath>& yarns = rows[idx(i)];
    yarns.reserve(course.colors.size());
    for (int slot = 0; slot < static_cast<int>(course.colors.size()); ++slot) {
      // Built in a draft first: the curve comes last, from the points.
      struct Draft {
        std::vector<StitchType> cells;
        std::vector<Vec3> dataPoints;
        std::vector<double> parameters;
      } path;
      path.cells.resize(idx(columns));
      for (int j = 0; j < columns; ++j) path.cells[idx(j)] = course.action(slot, j);
      path.dataPoints.resize(idx(columns) * kCellDataPoints);

      // Floats: runs of misses, found on the cyclic course (a run may wrap the repeat).
      std::vector<int> runStart(idx(columns), -1), runLength(idx(columns), 0);
      int firstNonMiss = -1;
      for (int j = 0; j < columns; ++j)
        if (path.cells[idx(j)] != StitchType::Miss) {
          firstNonMiss = j;
          break;
        }
      if (firstNonMiss < 0)
        throw InvalidParameterError("pattern", "course " + std::to_string(i) +
                                                   ": a yarn that no needle takes cannot be laid");
      for (int k = 1; k <= columns; ++k) {
        const int j = (firstNonMiss + k) % columns;
        if (path.cells[idx(j)] != StitchType::Miss) continue;
        int len = 0;
        while (path.cells[idx((j + len) % columns)] == StitchType::Miss) ++len;
        for (int r = 0; r < len; ++r) {
          runStart[idx((j + r) % columns)] = r;
          runLength[idx((j + r) % columns)] = len;
        }
        k += len - 1;
      }

      for (int j = 0; j < columns; ++j) {
        const StitchType type = path.cells[idx(j)];
        Vec3* out = &path.dataPoints[idx(j) * kCellDataPoints];
        const Vec3 corner(j * w, 0.0, 0.0);
        if (type == StitchType::Miss) {
          const double len = runLength[idx(j)];
          for (int k = 0; k < kCellDataPoints; ++k) {
            const double fx = static_cast<double>(k) / kCellDataPoints;
            const double s = (runStart[idx(j)] + fx) / len;
            // Down quickly and flat behind: the float passes behind the legs of a held purl too,
            // which lie as far back as -T.
            const double bow = std::sin(kPi * s);
            const double depth = std::pow(bow, 0.3);
            out[k] = corner + Vec3(fx * w, kFloatRise * loop.loopHeight * bow,
                                   -(cornerDepth + (loop.thickness + loop.yarnDiameter - cornerDepth) * depth));
          }
        } else {
          const int held = pattern.heldCourses(i, j);
          // A tuck lies on the side of the loop that pulls it through, on the needle it is moved to.
          const int to = moves ? j + moves->at(i, j).shift : j;
          const int side = pattern.nextLoopAbove(i, to) == StitchType::Purl ? -1 : 1;
          // A loop moved and not held on its own needle is pulled through in the next course, or,
          // when its new needle tucks or misses first (knitout::loopMoves), held there with them.
          const int heldThere = moves && moves->at(i, j).shift != 0 && moves->at(i, j).held == 0
                                    ? pattern.heldCourses(i, to) : 0;
          auto cell = loopCellPoints(type, loop, held + heldThere, side, displacements);
          if (moves)
            moveHeldLoopPoints(cell, moves->at(i, j), loop, type,
                               type == StitchType::Purl ? -1 : type == StitchType::Knit ? 1 : side, heldThere);
          for (int k = 0; k < kCellDataPoints; ++k) out[k] = corner + cell[idx(k)];
        }
      }

      // Parameters: every column an equal share, chord length within it (for one column this is
      // exactly the periodic chord-length parametrisation of the jersey loop).
      path.parameters.assign(path.dataPoints.size(), 0.0);
      const Vec3 drift(columns * w, 0.0, 0.0);
      for (int j = 0; j < columns; ++j) {
        std::array<double, kCellDataPoints + 1> cum{};
        for (int k = 0; k < kCellDataPoints; ++k) {
          const size_t a = idx(j) * kCellDataPoints + idx(k);
          const Vec3 next = (a + 1 < path.dataPoints.size()) ? path.dataPoints[a + 1]
                                                             : path.dataPoints[0] + drift;
          double chord = (next - path.dataPoints[a]).norm();
          if (moves && wideCable(moves->at(i, j))) chord = std::pow(chord, kWideParameterPower);
          if (!(chord > 0.0))
            throw InvalidParameterError("pattern", "course " + std::to_string(i) + ", wale " +
                                                       std::to_string(j) +
                                                       ": two data points of the yarn coincide");
          cum[idx(k) + 1] = cum[idx(k)] + chord;
        }
        const double total = cum.back();
        const double share = 1.0 / columns;
        const double start = static_cast<double>(j) / columns;
        for (int k = 0; k < kCellDataPoints; ++k)
          path.parameters[idx(j) * kCellDataPoints + idx(k)] = start + share * (cum[idx(k)] / total);
      }
      PeriodicInterpolation fit = interpolatePeriodic(path.dataPoints, drift, path.parameters, 3);
      yarns.push_back(CoursePath{slot, course.colors[idx(slot)], std::move(path.cells),
                                        std::move(path.dataPoints), std::move(path.parameters),
                                        std::move(fit.curve)});
    }
  }
  return rows;
}

}  // namespace knitsim
