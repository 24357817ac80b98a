#include "knitsim/geometry/two_layer.hpp"

#include <algorithm>
#include <array>

#include "knitsim/errors.hpp"

namespace knitsim {

namespace {

size_t idx(long i) { return static_cast<size_t>(i); }

// Where a cell lies along x and which way the yarn passes it.
struct CellPlace {
  double x0 = 0.0;     // left edge
  double width = 0.0;  // W, or W/2 for a half column
  int direction = 1;
  [[nodiscard]] double start() const { return direction > 0 ? x0 : x0 + width; }
  [[nodiscard]] double end() const { return direction > 0 ? x0 + width : x0; }
};

CellPlace placeOf(const LayerLoop& l, double w) {
  CellPlace p;
  p.direction = l.direction >= 0 ? 1 : -1;
  p.width = l.half == 0 ? w : 0.5 * w;
  p.x0 = l.column * w;
  // The first half in the yarn's direction: the left half going right, the right half going left.
  const bool leftHalf = (l.half == 1) == (p.direction > 0);
  if (l.half != 0 && !leftHalf) p.x0 += 0.5 * w;
  return p;
}

}  // namespace

long TwoLayerBody::loopCount() const {
  long n = 0;
  for (const LayerCourse& c : courses) n += static_cast<long>(c.loops.size());
  return n;
}

StitchChart twoLayerChart(const TwoLayerBody& body) {
  const int columns = body.cellsPerCourse();
  std::vector<StitchType> cells;
  cells.reserve(idx(long{columns} * static_cast<long>(body.courses.size())));
  for (const LayerCourse& c : body.courses)
    for (const LayerLoop& l : c.loops)
      cells.push_back(l.type == StitchType::Tuck ? StitchType::Tuck
                      : l.back                   ? StitchType::Purl
                                                 : StitchType::Knit);
  return StitchChart(static_cast<int>(body.courses.size()), columns, std::move(cells));
}

double layerOffset(const TwoLayerBody& body, double yarnDiameter) {
  const bool tube = std::any_of(body.courses.begin(), body.courses.end(),
                                [](const LayerCourse& c) { return c.closed; });
  return (tube ? 0.6 : 0.5) * yarnDiameter;
}

std::vector<std::vector<CoursePath>> twoLayerCoursePaths(const TwoLayerBody& body,
                                                         const LoopParameters& loop,
                                                         double yarnDiameter) {
  const double w = loop.loopWidth;
  const double zs = layerOffset(body, yarnDiameter);
  std::vector<std::vector<CoursePath>> rows;
  rows.reserve(body.courses.size());
  for (size_t i = 0; i < body.courses.size(); ++i) {
    const LayerCourse& course = body.courses[i];
    const long n = static_cast<long>(course.loops.size());
    if (n == 0) throw InvalidParameterError("knitout", "course " + std::to_string(i) + " makes no loops");
    std::vector<CellPlace> places;
    places.reserve(idx(n));
    for (const LayerLoop& l : course.loops) places.push_back(placeOf(l, w));
    // One period is the whole course. A round of a tube is one turn of the yarn's helix: it ends
    // one course spacing above where it began, where the next round goes on (drift (0, C, 0)). An
    // open course ends where its copy one period on would begin.
    const Vec3 drift = course.closed ? Vec3(0.0, loop.courseSpacing, 0.0)
                                     : Vec3(places.back().end() - places.front().start(), 0.0, 0.0);

    // Built in a draft first: the curve comes last, from the points.
    struct Draft {
      std::vector<StitchType> cells;
      std::vector<Vec3> dataPoints;
      std::vector<double> parameters;
    } path;
    path.cells.reserve(idx(n));
    path.dataPoints.resize(idx(n) * kCellDataPoints);
    for (long k = 0; k < n; ++k) {
      const LayerLoop& l = course.loops[idx(k)];
      const LayerLoop& before = course.loops[idx((k + n - 1) % n)];
      const LayerLoop& after = course.loops[idx((k + 1) % n)];
      const CellPlace& place = places[idx(k)];
      // A loop of half a column (full rib) keeps the whole loop's width W, about the half
      // column's centre: each layer is then a jersey of pitch W, and only its sinker points (P0,
      // P9, P16) are drawn into the half column, where the yarn crosses to the other bed.
      const bool half = place.width < w;
      LoopParameters cellLoop = loop;
      const StitchType shape = l.type == StitchType::Tuck ? StitchType::Tuck
                               : l.back                   ? StitchType::Purl
                                                          : StitchType::Knit;
      path.cells.push_back(shape);
      // A tuck lies on its layer's inner side, behind the loop held with it.
      const auto cell = loopCellPoints(shape, cellLoop, l.held, l.back ? -1 : 1, zeroDisplacements());
      const double side = l.back ? -1.0 : 1.0;
      // 1 where the neighbour is on the same bed (the yarn stays on the layer), 0 where it goes
      // over to the other bed (it crosses z = 0 at the shared sinker point).
      const double stayBefore = before.back == l.back ? 1.0 : 0.0;
      const double stayAfter = after.back == l.back ? 1.0 : 0.0;
      for (int q = 0; q < kCellDataPoints; ++q) {
        Vec3 p = cell[idx(q)];
        if (place.direction < 0) p.x() = w - p.x();
        const bool sinker = q == 0 || q == 1 || q == kCellDataPoints - 1;
        if (!half) p.x() += place.x0;
        else if (sinker) p.x() = place.x0 + 0.5 * p.x();
        else p.x() += place.x0 + 0.25 * w - 0.5 * w;
        // q = 0 is P0 on the sinker line, q = 1 P9 just above it; q = 15 is P16, the last before
        // the next cell's P0. Elsewhere the loop lies on its layer.
        double blend = 1.0;
        if (q == 0) blend = stayBefore;
        else if (q == 1) blend = 0.5 * (1.0 + stayBefore);
        else if (q == kCellDataPoints - 1) blend = 0.5 * (1.0 + stayAfter);
        p.z() += side * zs * blend;
        path.dataPoints[idx(k) * kCellDataPoints + idx(q)] = p;
      }
    }
    // Parameters as coursePaths gives them: every cell an equal share, chord length within it.
    path.parameters.assign(path.dataPoints.size(), 0.0);
    for (long k = 0; k < n; ++k) {
      std::array<double, kCellDataPoints + 1> cum{};
      for (int q = 0; q < kCellDataPoints; ++q) {
        const size_t a = idx(k) * kCellDataPoints + idx(q);
        // Chords before the helix's climb (added below): a round's last point closes on its first.
        const Vec3 next = a + 1 < path.dataPoints.size() ? path.dataPoints[a + 1]
                          : course.closed                ? path.dataPoints[0]
                                                         : path.dataPoints[0] + drift;
        const double chord = (next - path.dataPoints[a]).norm();
        if (!(chord > 0.0))
          throw InvalidParameterError("knitout", "course " + std::to_string(i) + ", loop " +
                                                     std::to_string(k) +
                                                     ": two data points of the yarn coincide");
        cum[idx(q) + 1] = cum[idx(q)] + chord;
      }
      for (int q = 0; q < kCellDataPoints; ++q)
        path.parameters[idx(k) * kCellDataPoints + idx(q)] =
            (static_cast<double>(k) + cum[idx(q)] / cum.back()) / static_cast<double>(n);
    }
    // The helix climbs evenly along the yarn: each point rises by its share of the round, so a
    // loop and the loop pulled through it a round later rise alike and keep their interlacing.
    if (course.closed)
      for (size_t a = 0; a < path.dataPoints.size(); ++a)
        path.dataPoints[a].y() += path.parameters[a] * drift.y();
    PeriodicInterpolation fit = interpolatePeriodic(path.dataPoints, drift, path.parameters, 3);
    rows.emplace_back();
    rows.back().push_back(CoursePath{0, 0, std::move(path.cells), std::move(path.dataPoints),
                                     std::move(path.parameters), std::move(fit.curve)});
  }
  return rows;
}

}  // namespace knitsim
