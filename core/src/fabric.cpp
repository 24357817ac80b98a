#include "knitsim/fabric.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/geometry/two_layer.hpp"
#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/mechanics/two_layer_relax.hpp"

namespace knitsim {

namespace {

size_t idx(long i) { return static_cast<size_t>(i); }

double largestDiameter(const FabricSpec& spec) {
  double d = spec.courseYarnDiameters.empty() ? spec.loop.yarnDiameter : 0.0;
  for (double c : spec.courseYarnDiameters) d = std::max(d, c);
  return d;
}

std::optional<RelaxationReport> relaxed(const FabricSpec& spec) {
  if (!spec.relax || spec.relaxMode != RelaxMode::Clear) return std::nullopt;
  // The stitch length is the yarn fed per needle: given, the relaxation holds the loop length.
  RelaxOptions options;
  options.keepLoopLength = spec.stitchLength.has_value();
  return relaxLoop(spec.loop, largestDiameter(spec), spec.dataPointDisplacements, options);
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

Rgb parseHexColor(const std::string& field, const std::string& text) {
  const auto bad = [&] {
    return InvalidParameterError(field, "colour must be #rrggbb or #rgb in hexadecimal, got '" + text + "'");
  };
  if (text.size() != 4 && text.size() != 7) throw bad();
  if (text[0] != '#') throw bad();
  std::array<int, 3> c{};
  const bool shortForm = text.size() == 4;
  for (size_t k = 0; k < 3; ++k) {
    if (shortForm) {
      const int h = hexDigit(text[1 + k]);
      if (h < 0) throw bad();
      c[k] = h * 17;
    } else {
      const int hi = hexDigit(text[1 + 2 * k]);
      const int lo = hexDigit(text[2 + 2 * k]);
      if (hi < 0 || lo < 0) throw bad();
      c[k] = hi * 16 + lo;
    }
  }
  return {static_cast<float>(c[0]) / 255.0F, static_cast<float>(c[1]) / 255.0F,
          static_cast<float>(c[2]) / 255.0F};
}

std::string toHex(const Rgb& color) {
  const auto byte = [](float v) {
    return static_cast<unsigned>(std::lround(std::clamp(v, 0.0F, 1.0F) * 255.0F));
  };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(color.r), byte(color.g), byte(color.b));
  return buf;
}

void FabricSpec::validate() const {
  loop.validate();
  machine.validate();  // gauge, machine_diameter, feeders, rpm, efficiency, needles
  if (courses < 1 || courses > kMaxCourses)
    throw InvalidParameterError("courses", "must be a whole number from 1 to " +
                                               std::to_string(kMaxCourses) + ", got " +
                                               std::to_string(courses));
  if (wales < 1 || wales > kMaxWales)
    throw InvalidParameterError("wales", "must be a whole number from 1 to " +
                                             std::to_string(kMaxWales) + ", got " +
                                             std::to_string(wales));
  if (long{courses} * wales > kMaxLoops)
    throw InvalidParameterError("courses", "courses × wales must be at most " +
                                               std::to_string(kMaxLoops) + ", got " +
                                               std::to_string(long{courses} * wales));
  // A kilometre: far past any fabric, and small enough that every point of the fabric stays finite
  // in the float meshes (at most 10⁵ wales of 1 m beyond it).
  constexpr double kMaxOriginMm = 1e6;
  if (!origin.allFinite() || origin.cwiseAbs().maxCoeff() > kMaxOriginMm) {
    std::ostringstream msg;
    msg << "must be three finite numbers from -" << kMaxOriginMm << " to " << kMaxOriginMm
        << " mm, got " << origin.x() << "," << origin.y() << "," << origin.z();
    throw InvalidParameterError("origin", msg.str());
  }
  if (courseColors.size() > idx(kMaxYarns))
    throw InvalidParameterError("colors", "at most " + std::to_string(kMaxYarns) + " colours");
  if (courseYarnDiameters.size() > idx(kMaxYarns))
    throw InvalidParameterError("yarn_diameters",
                                "at most " + std::to_string(kMaxYarns) + " diameters");
  if (stitchLength && (!std::isfinite(*stitchLength) || *stitchLength <= 0.0)) {
    std::ostringstream msg;
    msg << "must be a finite length in mm greater than 0, got " << *stitchLength;
    throw InvalidParameterError("stitch_length", msg.str());
  }
  if (yarnCount && (!std::isfinite(yarnCount->value) || yarnCount->value <= 0.0))
    throw InvalidParameterError("yarn_count", "must be a finite count greater than 0, got " +
                                                  toString(*yarnCount));
  if (yarnCount && (yarnCount->plies < 1 || yarnCount->plies > kMaxPlies ||
                    !std::isfinite(yarnCount->tex())))
    throw InvalidParameterError("yarn_count", "the plies must be from 1 to " +
                                                  std::to_string(kMaxPlies) + ", got " +
                                                  std::to_string(yarnCount->plies));
  if (!std::isfinite(fibreDensity) || fibreDensity <= 0.0) {
    std::ostringstream msg;
    msg << "must be a finite density in g/cm³ greater than 0, got " << fibreDensity;
    throw InvalidParameterError("fibre_density", msg.str());
  }
  // The boundary belongs to the physical relaxation.
  if (explicitKeys.contains("boundary") && !(relax && relaxMode == RelaxMode::Physical))
    throw InvalidParameterError("boundary", std::string("applies to the physical relaxation only: give "
                                            "--relax=physical with --boundary ") +
                                                (relaxBoundary == RelaxBoundary::Free ? "free" : "periodic"));
  if (relax && relaxMode == RelaxMode::Physical && relaxBoundary == RelaxBoundary::Free &&
      (courses < 2 || wales < 2 || long{courses} * wales > kMaxFreeLoops))
    throw InvalidParameterError(courses < 2 || (wales >= 2 && courses >= wales) ? "courses" : "wales",
                                "--boundary free relaxes the whole fabric: 2 × 2 to " +
                                    std::to_string(kMaxFreeLoops) + " loops (courses × wales), got " +
                                    std::to_string(courses) + " × " + std::to_string(wales));
  for (const Vec3& d : dataPointDisplacements)
    if (!d.allFinite())
      throw InvalidParameterError("data_point_displacements", "must be finite vectors in mm");
  for (double d : courseYarnDiameters) {
    if (!std::isfinite(d) || d <= 0.0) {
      std::ostringstream msg;
      msg << "each diameter must be a finite length in mm greater than 0, got " << d;
      throw InvalidParameterError("yarn_diameters", msg.str());
    }
    // Each yarn of the cycle within the range LoopParameters takes for d.
    LoopParameters yarn = loop;
    yarn.yarnDiameter = d;
    try {
      yarn.validate();
    } catch (const InvalidParameterError& e) {
      throw InvalidParameterError("yarn_diameters", e.what());
    }
  }
  static_cast<void>(resolveYarnStructure(*this));  // plies, twist, ... (yarn_structure.hpp)
}

namespace {

// The colours a colour chart indexes: a PNG names its own; a digit chart indexes the spec's
// colours (one undyed yarn if none).
int colorCountOf(const FabricSpec& spec, const ColorChart& colors) {
  return !colors.palette.empty() ? static_cast<int>(colors.palette.size())
                                 : static_cast<int>(std::max<size_t>(1, spec.courseColors.size()));
}

// The stitch stage's checks, beside FabricSpec::validate's ranges.
StitchPattern patternOf(const FabricSpec& spec) {
  if (spec.maxFloat < 1 || spec.maxFloat > 1000)
    throw InvalidParameterError("max_float", "must be a whole number of needles from 1 to 1000, got " +
                                                 std::to_string(spec.maxFloat));
  // A knitout program's cast-on (not drawn) holds the loops that its body's first course misses.
  checkKnittable(spec.pattern, spec.courses, !spec.knitoutFile.empty());
  if (!spec.colorwork) return StitchPattern(spec.pattern);
  return StitchPattern(spec.pattern, &*spec.colorwork, colorCountOf(spec, *spec.colorwork));
}

// What the two-layer geometry does not do yet, refused by the option that asks for it.
void checkTwoLayer(const FabricSpec& spec) {
  const std::string what = "the two-layer fabric of " + spec.knitoutFile;
  // Relaxed physically as a periodic repeat (knitsim/mechanics/two_layer_relax.hpp); a jacquard's
  // yarns missing between the layers have no crossing sides, so it is only cleared, and the free
  // boundary is a chart's.
  if (spec.relax && spec.relaxMode == RelaxMode::Physical && spec.twoLayer->jacquard)
    throw InvalidParameterError("relax", "the double-bed jacquard of " + spec.knitoutFile +
                                             " is cleared by a bare --relax (anchored to the drawn yarns), "
                                             "not relaxed physically: use --relax, not --relax=physical");
  if (spec.relax && spec.relaxMode == RelaxMode::Physical && spec.relaxBoundary == RelaxBoundary::Free)
    throw InvalidParameterError("boundary", what + " is relaxed as a periodic repeat: leave out --boundary free");
  // A jacquard's colour chart comes from its carriers, not from a file.
  if (spec.colorwork && !spec.colorworkFile.empty())
    throw InvalidParameterError("colorwork", what + " takes no colourwork: leave out --colorwork");
  if (spec.wales != spec.twoLayer->cellsPerCourse())
    throw InvalidParameterError("wales", what + " is drawn as knitted, " +
                                             std::to_string(spec.twoLayer->cellsPerCourse()) +
                                             " loops a course: leave out -n/--wales (got " +
                                             std::to_string(spec.wales) + ")");
  for (const Vec3& d : spec.dataPointDisplacements)
    if (d != Vec3::Zero())
      throw InvalidParameterError("data_point_displacements", what + " takes no displacements");
}

bool sameLoop(const LoopParameters& a, const LoopParameters& b);

// The cleared two-layer body: the one carried in the spec when it was made for this loop and yarn
// (a copy of a relaxed Fabric's spec, the renderer's), else relaxTwoLayer of the drawn paths.
std::shared_ptr<const RelaxedRepeat> relaxedTwoLayer(const FabricSpec& spec,
                                                     const std::vector<std::vector<CoursePath>>& drawn) {
  const double d = largestDiameter(spec);
  const bool physical = spec.relaxMode == RelaxMode::Physical;
  if (const auto& r = spec.relaxedRepeat)
    if ((sameLoop(r->input, spec.loop) || sameLoop(r->output, spec.loop)) && r->yarnDiameter == d && r->stitchLength == spec.stitchLength &&
        (r->report.anchor > 0.0) == !physical && r->report.paths.size() == drawn.size())
      return r;
  auto made = std::make_shared<RelaxedRepeat>();
  made->input = spec.loop;
  made->yarnDiameter = d;
  made->stitchLength = spec.stitchLength;
  PhysicalRelaxOptions options;
  if (spec.stitchLength) options.maxStretch = 5e-4;  // the yarn fed per needle, held to 0.05 %
  if (!physical) {
    made->report = relaxTwoLayer(*spec.twoLayer, drawn, spec.loop, d, options);
    made->output = spec.loop;  // W and C held
    return made;
  }
  options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0, options.anchorReleaseFloor = 1e-3;
  made->report = relaxTwoLayerPhysically(*spec.twoLayer, drawn, spec.loop, d, options);
  made->output = spec.loop;  // the relaxed W (the body's width over its needles) and C
  made->output.loopWidth = made->report.repeatWidth / spec.twoLayer->columns;
  made->output.courseSpacing = made->report.courseSpacing;
  return made;
}

}  // namespace

Fabric::Fabric(FabricSpec spec)
    : spec_((spec.validate(), std::move(spec))), pattern_(patternOf(spec_)) {
  if (spec_.twoLayer) {
    // Two layers: the paths come from the program's body, not from the chart's cells.
    checkTwoLayer(spec_);
    paths_ = twoLayerCoursePaths(*spec_.twoLayer, spec_.loop, largestDiameter(spec_));
    if (spec_.relax) {
      spec_.relaxedRepeat = relaxedTwoLayer(spec_, paths_);
      spec_.loop = spec_.relaxedRepeat->output;
      physical_ = spec_.relaxedRepeat->report;
      paths_ = physical_->paths;
    } else {
      spec_.relaxedRepeat.reset();
    }
  } else if (spec_.loopMoves && spec_.relax && spec_.relaxMode == RelaxMode::Physical) {
    // Its repeat is the whole body wrapped round: a free relaxation of that is no fabric's.
    throw InvalidParameterError("relax", "the moved loops of " + spec_.knitoutFile +
                                             " are cleared by a bare --relax (anchored to the drawn "
                                             "loops), not relaxed freely: use --relax, not "
                                             "--relax=physical");
  } else if (spec_.relax && spec_.relaxMode == RelaxMode::Physical &&
             spec_.relaxBoundary == RelaxBoundary::Free) {
    relaxFreely();
  } else if (spec_.relaxesPhysically(pattern_.isJersey())) {
    relaxPhysically();
  } else {
    spec_.relaxedRepeat.reset();
    relaxation_ = relaxed(spec_);
    const LoopDisplacements& moved =
        relaxation_ ? relaxation_->displacements : spec_.dataPointDisplacements;
    paths_ = coursePaths(pattern_, spec_.loop, moved, spec_.loopMoves.get());
    if (pattern_.isJersey()) {
      dataPoints_ = loopDataPoints(spec_.loop, moved);
      centerline_ = loopCenterline(spec_.loop, moved);
    }
  }

  if (pattern_.isColorwork()) {
    // One yarn per colour of the chart: a PNG's own colours, or the spec's colours that the digits
    // index; diameters cycle over the colours.
    const ColorChart& chart = *spec_.colorwork;
    const size_t count = idx(colorCountOf(spec_, chart));
    if (count > idx(kMaxYarns))
      throw InvalidParameterError("colorwork", "at most " + std::to_string(kMaxYarns) + " colours");
    for (size_t k = 0; k < count; ++k) {
      Yarn y;
      y.color = !chart.palette.empty()        ? chart.palette[k]
                : spec_.courseColors.empty() ? kDefaultYarnColor
                                              : spec_.courseColors[k];
      y.diameter = spec_.courseYarnDiameters.empty()
                       ? spec_.loop.yarnDiameter
                       : spec_.courseYarnDiameters[k % spec_.courseYarnDiameters.size()];
      yarns_.push_back(y);
    }
  } else {
    // One yarn per (colour, diameter) pair of the stripe cycle: course i takes entry i mod cycle.
    const size_t colors = std::max<size_t>(1, spec_.courseColors.size());
    const size_t diameters = std::max<size_t>(1, spec_.courseYarnDiameters.size());
    const size_t cycle = std::lcm(colors, diameters);
    if (cycle > idx(kMaxYarns))
      throw InvalidParameterError("colors", "the colour and diameter cycles combine into more than " +
                                                std::to_string(kMaxYarns) + " yarns");
    for (size_t k = 0; k < cycle; ++k) {
      Yarn y;
      y.color = spec_.courseColors.empty() ? kDefaultYarnColor : spec_.courseColors[k % colors];
      y.diameter = spec_.courseYarnDiameters.empty() ? spec_.loop.yarnDiameter
                                                     : spec_.courseYarnDiameters[k % diameters];
      yarns_.push_back(y);
    }
    stripeCycle_ = static_cast<int>(cycle);
  }
  // A jacquard's yarns miss between its two layers, hidden: not the floats of a chart.
  if (!spec_.twoLayer) longFloats_ = pattern_.longFloats(courses(), wales(), spec_.maxFloat);
}

namespace {

bool sameLoop(const LoopParameters& a, const LoopParameters& b) {
  return a.loopWidth == b.loopWidth && a.loopHeight == b.loopHeight &&
         a.yarnDiameter == b.yarnDiameter && a.courseSpacing == b.courseSpacing &&
         a.thickness == b.thickness;
}

// A carried relaxation fits this spec when it was made for the same loop (before or after, the
// spec of a relaxed Fabric holds the relaxed loop), yarn, stitch length and stitch repeat.
bool fits(const RelaxedRepeat& r, const FabricSpec& spec, const StitchPattern& pattern, double d) {
  if (!(sameLoop(r.input, spec.loop) || sameLoop(r.output, spec.loop))) return false;
  if (r.yarnDiameter != d || r.stitchLength != spec.stitchLength) return false;
  // A merely feasible state (a bare --relax on a pattern) is no answer to --relax=physical.
  if (r.report.accepted == RelaxAcceptance::Feasible && spec.relaxMode == RelaxMode::Physical) return false;
  if (static_cast<int>(r.report.paths.size()) != pattern.rows()) return false;
  for (int i = 0; i < pattern.rows(); ++i) {
    const auto& row = r.report.paths[idx(i)];
    if (row.size() != pattern.course(i).colors.size()) return false;
    for (const CoursePath& p : row) {
      if (p.columns() != pattern.columns()) return false;
      for (int j = 0; j < p.columns(); ++j)
        if (p.cells[idx(j)] != pattern.course(i).action(p.slot, j)) return false;
    }
  }
  return true;
}

// The periodic relaxation's options for this spec and pattern.
PhysicalRelaxOptions physicalOptions(const FabricSpec& spec, const StitchPattern& pattern) {
  // A bare --relax asks for yarns that clear: a feasible state is enough there (and says so).
  PhysicalRelaxOptions options;
  options.acceptFeasible = spec.relaxMode == RelaxMode::Clear;
  // A tuck's loop stretches along its course as it relaxes, and 4 samples a knot span then let
  // a yarn slip between two samples of it (single pique lost its crossings so): twice as many.
  for (int i = 0; i < pattern.rows(); ++i)
    for (int j = 0; j < pattern.columns(); ++j) {
      const StitchType t = pattern.stitch(i, j);
      if (t == StitchType::Tuck) options.samplesPerSpan = 8;
      // Held loops slide freely without friction and the free relaxation of a chart with tucks
      // or misses reaches no stationary point and breaks the conventions: a bare --relax there
      // clears the start, anchored to it (docs/validation.md section 7).
      if ((t == StitchType::Tuck || t == StitchType::Miss) && spec.relaxMode == RelaxMode::Clear)
        options.anchor = 1.0;
      // --relax=physical there: anchored first, then the anchor lowered 16 times a stage down to
      // none, following the minimum nearest the start instead of jumping to a far, compacted one
      // (cross miss reaches a stationary point of the free fabric so; single pique loses it).
      // Its stages add to the iterations: a 4 × 4-cell cross miss takes 116 000.
      if ((t == StitchType::Tuck || t == StitchType::Miss) && spec.relaxMode == RelaxMode::Physical) {
        options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0, options.anchorReleaseFloor = 1e-3;
        options.maxIterations = 200000;
      }
    }
  // Moved loops (a knitout body, wrapped round as its repeat): cleared near where they are drawn.
  if (spec.loopMoves) options.anchor = 1.0, options.quickContinuation = true;
  // A given stitch length is the yarn fed per needle: held to 0.05 % a cell.
  if (spec.stitchLength) options.maxStretch = 5e-4;
  return options;
}


// The spec's charts tiled to the whole m × n fabric, as one repeat.
StitchPattern wholeFabricPattern(const FabricSpec& spec) {
  const int m = spec.courses, n = spec.wales;
  std::vector<StitchType> cells;
  cells.reserve(idx(long{m} * n));
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) cells.push_back(spec.pattern.at(i, j));
  const StitchChart stitches(m, n, std::move(cells));
  if (!spec.colorwork) return StitchPattern(stitches);
  ColorChart colors = *spec.colorwork;
  colors.rows = m, colors.columns = n;
  colors.cells.clear();
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) colors.cells.push_back(spec.colorwork->at(i, j));
  return StitchPattern(stitches, &colors, colorCountOf(spec, colors));
}

}  // namespace

LoopParameters relaxedLoop(const FabricSpec& spec, const StitchPattern& pattern,
                           const PhysicalRelaxation& r) {
  const auto extent = [](const std::vector<std::vector<CoursePath>>& rows, int axis) {
    double e = 0.0;
    for (const auto& row : rows)
      for (const CoursePath& p : row) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Vec3& v : p.dataPoints) lo = std::min(lo, v[axis]), hi = std::max(hi, v[axis]);
        e = std::max(e, hi - lo);
      }
    return e;
  };
  const auto before = coursePaths(pattern, spec.loop, zeroDisplacements(), spec.loopMoves.get());
  LoopParameters out = spec.loop;
  out.loopWidth = r.repeatWidth / pattern.columns();
  out.courseSpacing = r.courseSpacing;
  out.loopHeight = spec.loop.loopHeight * extent(r.paths, 1) / extent(before, 1);
  out.thickness = spec.loop.thickness * extent(r.paths, 2) / extent(before, 2);
  return out;
}

void Fabric::relaxPhysically() {
  const double d = largestDiameter(spec_);
  std::shared_ptr<const RelaxedRepeat> carried = spec_.relaxedRepeat;
  // Moved loops are not in the chart (a cable crossing either way has the same cells): a carried
  // relaxation cannot be told to fit them, so they are relaxed again.
  if (!carried || spec_.loopMoves || !fits(*carried, spec_, pattern_, d)) {
    auto made = std::make_shared<RelaxedRepeat>();
    made->input = spec_.loop;
    made->yarnDiameter = d;
    made->stitchLength = spec_.stitchLength;
    const PhysicalRelaxOptions options = physicalOptions(spec_, pattern_);
    try {
      made->report = relaxPhysical(pattern_, spec_.loop, d, spec_.stitchLength, options, spec_.loopMoves.get());
    } catch (const NumericalError& e) {
      // A chart whose anchor continuation broke off (single pique): say what does work for it.
      if (spec_.relaxMode != RelaxMode::Physical || !(options.anchorRelease > 0.0)) throw;
      throw NumericalError(std::string(e.what()) +
                           "; a bare --relax (\"relax\": \"clear\") clears this chart, anchored to its "
                           "drawn loops");
    }
    made->output = relaxedLoop(spec_, pattern_, made->report);
    carried = std::move(made);
  }
  spec_.relaxedRepeat = carried;
  spec_.loop = carried->output;
  physical_ = carried->report;
  paths_ = carried->report.paths;
  if (pattern_.isJersey()) {
    const CoursePath& path = paths_[0][0];
    LoopCenterline c{path.curve, {}};
    for (int k = 0; k < kCellDataPoints; ++k) c.dataParameters[idx(k)] = path.parameters[idx(k)];
    c.dataParameters[kCellDataPoints] = 1.0;
    centerline_ = c;
    std::array<Vec3, kLoopDataPointCount> points{};
    for (int k = 0; k < kCellDataPoints; ++k) points[idx(kPathOrder[idx(k)])] = path.dataPoints[idx(k)];
    points[8] = path.dataPoints[0] + path.curve.drift();
    dataPoints_ = points;
  }
}

void Fabric::relaxFreely() {
  const double d = largestDiameter(spec_);
  FreeRelaxOptions options;
  options.repeat = physicalOptions(spec_, pattern_);
  auto made = std::make_shared<FreeRelaxation>(relaxFree(pattern_, spec_.loop, d, spec_.stitchLength,
                                                         spec_.courses, spec_.wales, options));
  // The periodic repeat it started from, carried so that a copy of the spec with the periodic
  // boundary (the renderer's one-loop view) does not relax it again.
  auto repeat = std::make_shared<RelaxedRepeat>();
  repeat->input = spec_.loop;
  repeat->yarnDiameter = d;
  repeat->stitchLength = spec_.stitchLength;
  repeat->report = made->repeat;
  repeat->output = relaxedLoop(spec_, pattern_, made->repeat);
  spec_.relaxedRepeat = repeat;
  // The courses' paths are in course coordinates, course i's sinker line i·C up, C the tiled
  // start's: the repeat's loop, whose W and C are the interior's (the edges curl).
  spec_.loop = repeat->output;
  pattern_ = wholeFabricPattern(spec_);
  paths_ = made->paths;
  free_ = std::move(made);
}

void Fabric::checkCell(int course, int wale) const {
  if (course < 0 || course >= courses() || wale < 0 || wale >= wales())
    throw InvalidInputError("stitch (" + std::to_string(course) + ", " + std::to_string(wale) +
                            ") is outside the " + std::to_string(courses()) + " × " +
                            std::to_string(wales()) + " fabric");
}

void Fabric::requireJersey() const {
  if (!centerline_)
    throw InvalidInputError("the single-loop centreline exists for plain jersey only; this fabric's "
                            "pattern repeats over " + std::to_string(repeatCourses()) + " × " +
                            std::to_string(repeatWales()) + " cells (use its yarn paths)");
}

int Fabric::courseYarnCount(int course) const {
  checkCell(course, 0);
  return static_cast<int>(pattern_.course(course).colors.size());
}

std::uint16_t Fabric::courseYarnIndex(int course, int slot) const {
  checkCell(course, 0);
  const PatternCourse& c = pattern_.course(course);
  if (slot < 0 || slot >= static_cast<int>(c.colors.size()))
    throw InvalidInputError("course " + std::to_string(course) + " has " +
                            std::to_string(c.colors.size()) + " yarns, not a yarn " +
                            std::to_string(slot));
  if (pattern_.isColorwork()) return static_cast<std::uint16_t>(c.colors[idx(slot)]);
  return static_cast<std::uint16_t>(course % stripeCycle_);
}

const Yarn& Fabric::courseYarn(int course, int slot) const {
  return yarns_[courseYarnIndex(course, slot)];
}

Stitch Fabric::stitch(int course, int wale) const {
  checkCell(course, wale);
  const PatternCourse& c = pattern_.course(course);
  const size_t column = idx(wale % repeatWales());
  return {c.face[column], courseYarnIndex(course, c.faceSlot[column])};
}

const std::vector<CoursePath>& Fabric::repeatCourse(int r) const {
  if (r < 0 || r >= repeatCourses())
    throw InvalidInputError("repeat course " + std::to_string(r) + " is outside the repeat of " +
                            std::to_string(repeatCourses()) + " courses");
  return paths_[idx(r)];
}

const CoursePath& Fabric::coursePath(int course, int slot) const {
  checkCell(course, 0);
  const auto& row = paths_[idx(course % repeatCourses())];
  if (slot < 0 || slot >= static_cast<int>(row.size()))
    throw InvalidInputError("course " + std::to_string(course) + " has " +
                            std::to_string(row.size()) + " yarns, not a yarn " + std::to_string(slot));
  return row[idx(slot)];
}

Vec3 Fabric::courseOrigin(int course) const { return spec_.origin + loopOffset(course, 0); }

Vec3 Fabric::loopOffset(int course, int wale) const {
  return {wale * spec_.loop.loopWidth, course * spec_.loop.courseSpacing, 0.0};
}

const LoopCenterline& Fabric::centerline() const {
  requireJersey();
  return *centerline_;
}

const std::array<Vec3, kLoopDataPointCount>& Fabric::dataPoints() const {
  requireJersey();
  return *dataPoints_;
}

NurbsCurve Fabric::courseCurve(int course, int slot) const {
  const CoursePath& path = coursePath(course, slot);
  // Wale j's first point is knot 16·j of the periodic curve (odd degree: knots = parameters).
  const NurbsCurve c = path.curve.toNurbsBetweenKnots(0, long{kCellDataPoints} * wales());
  std::vector<Vec3> control = c.controlPoints();
  const Vec3 shift = courseOrigin(course);
  for (Vec3& p : control) p += shift;
  // The periodic curve's unit is one repeat; the course curve's is one wale.
  std::vector<double> knots = c.knots();
  const double scale = repeatWales();
  if (scale != 1.0)
    for (double& k : knots) k *= scale;
  return NurbsCurve(c.degree(), std::move(knots), std::move(control), c.weights());
}

std::vector<Vec3> Fabric::courseDataPoints(int course, int slot) const {
  const CoursePath& path = coursePath(course, slot);
  const Vec3 shift = courseOrigin(course);
  const long perRepeat = static_cast<long>(path.dataPoints.size());
  // A two-layer course's period is its own span (zero for a round of a tube).
  const Vec3 drift = spec_.twoLayer ? path.curve.drift() : Vec3(repeatWales() * spec_.loop.loopWidth, 0.0, 0.0);
  std::vector<Vec3> points;
  points.reserve(idx(long{kCellDataPoints} * wales() + 1));
  for (long k = 0; k <= long{kCellDataPoints} * wales(); ++k)
    points.push_back(path.dataPoints[idx(k % perRepeat)] + static_cast<double>(k / perRepeat) * drift + shift);
  return points;
}

std::vector<double> Fabric::courseDataParameters(int course, int slot) const {
  const CoursePath& path = coursePath(course, slot);
  const long perRepeat = static_cast<long>(path.parameters.size());
  const double scale = repeatWales();
  std::vector<double> params;
  params.reserve(idx(long{kCellDataPoints} * wales() + 1));
  for (long k = 0; k <= long{kCellDataPoints} * wales(); ++k)
    params.push_back((path.parameters[idx(k % perRepeat)] + static_cast<double>(k / perRepeat)) * scale);
  return params;
}

Vec3 Fabric::coursePoint(int course, double u, int slot) const {
  return coursePath(course, slot).curve.point(u / repeatWales()) + courseOrigin(course);
}

}  // namespace knitsim
