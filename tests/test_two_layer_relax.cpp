// A bare --relax on two-layer knitout fabrics (knitsim/mechanics/two_layer_relax.hpp,
// docs/knitout.md "Relaxing two-layer fabrics"): the example programs and seeded random tubes,
// interlocks and full ribs, each checked against its drawn body by invariants of the result:
// - the yarns clear d: the relaxation's own measure (every pair of stretches more than 3·d apart
//   along a yarn), the analysis's, and one measured here over every pair of cells that are not
//   neighbours along a yarn (within d·(1 - kClearanceTolerance): the contact acts on samples);
// - every cell's yarn within 0.5 % of its drawn length (polylines of the Fabric's curves);
// - at every crossing of two cells in the xy projection found both before and after, the same
//   yarn in front, and nearly every crossing still found;
// - every course a C² cubic through its data points (a tube's rounds helix turns);
// - the commands using the relaxed yarns;
// and `--relax=physical`: seeded random tubes, `full-rib.k` and `ke-interlock.k` stationary with
// the anchor released, clear of d, their lengths held, a tube's loops still on their side of the
// heads they are pulled through; a jacquard refused with one line.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "crossings_check.hpp"
#include "knitout_programs.hpp"
#include "knitsim/analysis/analysis.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/geometry/interpolation.hpp"
#include "knitsim/geometry/two_layer.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/mechanics/two_layer_relax.hpp"
#include "knitsim/spec/spec.hpp"
#include "process.hpp"
#include "same_relaxation.hpp"
#include "temp_dir.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using test::kOptimizedBuild;
using test::fullRibProgram;
using test::interlockProgram;
using test::testSeed;
using test::tubeProgram;

const fs::path kData = fs::path(KNITSIM_SOURCE_DIR) / "tests" / "data" / "knitout";

// The contact acts on samples of the curves, between which two crossing yarns come closer (the
// free relaxation's tolerance for the same, free_boundary.hpp).
constexpr double kClearanceTolerance = 0.02;
constexpr double kLengthTolerance = 5e-3;

class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("knitsim_two_layer_relax") {}
};





Fabric fabricOf(const fs::path& program, double d, bool relax) {
  FabricSpec spec;
  setSpecField(spec, "knitout", program.string());
  setSpecField(spec, "yarn_diameter", std::to_string(d));
  if (relax) setSpecField(spec, "relax", "true");
  return Fabric(resolveFabricSpec(spec));
}

// Cell k of course i sampled at `samples` + 1 points, with the largest step between them.
std::vector<Vec3> cellSamples(const Fabric& f, int course, int slot, int cell, int samples,
                              double& step) {
  std::vector<Vec3> points;
  for (int k = 0; k <= samples; ++k) {
    points.push_back(f.coursePoint(course, cell + static_cast<double>(k) / samples, slot));
    if (k > 0)
      step = std::max(step,
                      (points[static_cast<size_t>(k)] - points[static_cast<size_t>(k - 1)]).norm());
  }
  return points;
}

struct CellId {
  int course, slot, cell;
};

// The cells of the body, with coarse samples and their boxes, for the pair searches below.
struct Cells {
  std::vector<CellId> ids;
  std::vector<std::vector<Vec3>> coarse;
  std::vector<std::array<Vec3, 2>> boxes;
  double step = 0.0;
};

Cells cellsOf(const Fabric& f) {
  Cells c;
  for (int i = 0; i < f.courses(); ++i)
    for (int s = 0; s < f.courseYarnCount(i); ++s)
      for (int k = 0; k < f.wales(); ++k) {
        c.ids.push_back({i, s, k});
        c.coarse.push_back(cellSamples(f, i, s, k, 24, c.step));
        std::array<Vec3, 2> box{c.coarse.back().front(), c.coarse.back().front()};
        for (const Vec3& p : c.coarse.back())
          box[0] = box[0].cwiseMin(p), box[1] = box[1].cwiseMax(p);
        c.boxes.push_back(box);
      }
  return c;
}

double boxGap(const std::array<Vec3, 2>& a, const std::array<Vec3, 2>& b) {
  return (b[0] - a[1]).cwiseMax(a[0] - b[1]).cwiseMax(Vec3::Zero()).norm();
}

// Cells a and b are far enough apart along one yarn to be compared: different yarns, or cells of
// one course's yarn that are not neighbours along it (a round of a tube runs on into the next).
bool compared(const Fabric& f, const CellId& a, const CellId& b) {
  const int n = f.wales();
  if (f.spec().twoLayer->courses.front().closed) {
    const long ua = long{a.course} * n + a.cell, ub = long{b.course} * n + b.cell;
    return std::abs(ua - ub) > 1;
  }
  if (a.course != b.course || a.slot != b.slot) return true;
  const int gap = std::abs(a.cell - b.cell);
  return gap > 1 && n - gap > 1;
}

// The least distance between the centrelines of every pair of compared cells that come within
// `floor`: sampled finely, the closest samples of each pair refined on the curves (alternate
// golden-section searches on each parameter, over a sample step either side).
double clearanceOf(const Fabric& f, const Cells& c, double floor, std::string* where = nullptr) {
  constexpr int kFine = 200;
  double best = std::numeric_limits<double>::infinity();
  const auto golden = [](double lo, double hi, const auto& g) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = g(x1), f2 = g(x2);
    for (int it = 0; it < 50; ++it) {
      if (f1 < f2)
        hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = g(x1);
      else
        lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = g(x2);
    }
    return 0.5 * (lo + hi);
  };
  for (size_t a = 0; a < c.ids.size(); ++a)
    for (size_t b = a + 1; b < c.ids.size(); ++b) {
      if (boxGap(c.boxes[a], c.boxes[b]) > floor + 2.0 * c.step) continue;
      if (!compared(f, c.ids[a], c.ids[b])) continue;
      double coarse = std::numeric_limits<double>::infinity();
      for (const Vec3& p : c.coarse[a])
        for (const Vec3& q : c.coarse[b]) coarse = std::min(coarse, (p - q).norm());
      if (coarse - 2.0 * c.step >= std::min(best, floor)) continue;
      double step = 0.0;
      const CellId& ca = c.ids[a];
      const CellId& cb = c.ids[b];
      const auto pa = cellSamples(f, ca.course, ca.slot, ca.cell, kFine, step);
      const auto pb = cellSamples(f, cb.course, cb.slot, cb.cell, kFine, step);
      double fine = std::numeric_limits<double>::infinity();
      size_t ia = 0, ib = 0;
      for (size_t i = 0; i < pa.size(); ++i)
        for (size_t j = 0; j < pb.size(); ++j)
          if (const double dist = (pa[i] - pb[j]).norm(); dist < fine) fine = dist, ia = i, ib = j;
      const auto at = [&](double u, double v) {
        return (f.coursePoint(ca.course, u, ca.slot) - f.coursePoint(cb.course, v, cb.slot)).norm();
      };
      const double h = 1.0 / kFine;
      double u = ca.cell + static_cast<double>(ia) * h, v = cb.cell + static_cast<double>(ib) * h;
      for (int round = 0; round < 6; ++round) {
        u = golden(u - h, u + h, [&](double x) { return at(x, v); });
        v = golden(v - h, v + h, [&](double y) { return at(u, y); });
      }
      const double refined = std::min(fine, at(u, v));
      if (refined < best && where)
        *where = "course " + std::to_string(ca.course) + " yarn " + std::to_string(ca.slot) +
                 " cell " + std::to_string(ca.cell) + " against course " +
                 std::to_string(cb.course) + " yarn " + std::to_string(cb.slot) + " cell " +
                 std::to_string(cb.cell);
      best = std::min(best, refined);
    }
  return best;
}

double cellLength(const Fabric& f, const CellId& c) {
  double step = 0.0, length = 0.0;
  const auto p = cellSamples(f, c.course, c.slot, c.cell, 400, step);
  for (size_t k = 1; k < p.size(); ++k) length += (p[k] - p[k - 1]).norm();
  return length;
}

// Checks `relaxed` against `drawn` (the same program and yarn, unrelaxed); `what` names the case.
void checkRelaxed(const Fabric& drawn, const Fabric& relaxed, const std::string& what) {
  const double d = relaxed.loop().yarnDiameter;
  ASSERT_TRUE(relaxed.physicalRelaxation().has_value()) << what;
  const PhysicalRelaxation& r = *relaxed.physicalRelaxation();
  EXPECT_GT(r.anchor, 0.0) << what;
  EXPECT_GE(r.clearance, d * (1.0 - 1e-3)) << what << ": the relaxation's own measure";
  EXPECT_LT(r.maxStretch, kLengthTolerance) << what;
  EXPECT_GE(analyzeFabric(relaxed).clearance.distance, d * (1.0 - 1e-3))
      << what << ": the analysis";
  // The period is held: W and C, every course's drift.
  EXPECT_EQ(relaxed.loop().loopWidth, drawn.loop().loopWidth) << what;
  EXPECT_EQ(relaxed.loop().courseSpacing, drawn.loop().courseSpacing) << what;
  const Cells after = cellsOf(relaxed), before = cellsOf(drawn);
  std::string where;
  EXPECT_GE(clearanceOf(relaxed, after, d, &where), d * (1.0 - kClearanceTolerance))
      << what << ": sampled here, " << where;
  // Drawn closer than d (the relaxation had work to do): the yarns moved.
  if (r.iterations > 0) {
    EXPECT_LT(r.clearanceBefore, d) << what;
  } else {
    EXPECT_GE(r.clearanceBefore, d * (1.0 - 1e-3)) << what;
  }
  double worst = 0.0;
  for (const CellId& c : after.ids)
    worst = std::max(worst, std::abs(cellLength(relaxed, c) / cellLength(drawn, c) - 1.0));
  EXPECT_LT(worst, kLengthTolerance) << what << ": a cell's yarn length changed by " << worst;
  // The crossings of every pair of cells that overlap in the projection, before and after.
  int found = 0, kept = 0;
  for (size_t a = 0; a < before.ids.size(); ++a)
    for (size_t b = a + 1; b < before.ids.size(); ++b) {
      const auto& ba = before.boxes[a];
      const auto& bb = before.boxes[b];
      if (ba[1].x() < bb[0].x() - d || bb[1].x() < ba[0].x() - d || ba[1].y() < bb[0].y() - d ||
          bb[1].y() < ba[0].y() - d)
        continue;
      const CellId& ca = before.ids[a];
      const CellId& cb = before.ids[b];
      if (!compared(drawn, ca, cb)) continue;
      const auto stretch = [](const Fabric& f, const CellId& c) {
        return test::sampleStretch(f, c.course, c.slot, c.cell, c.cell + 1, 96);
      };
      const auto xs0 = test::crossings(stretch(drawn, ca), stretch(drawn, cb));
      const auto xs1 = test::crossings(stretch(relaxed, ca), stretch(relaxed, cb));
      for (const test::Crossing& x : xs0) {
        ++found;
        const test::Crossing* match = nullptr;
        double gap = 0.05;
        for (const test::Crossing& y : xs1)
          if (const double g = std::max(std::abs(y.ua - x.ua), std::abs(y.ub - x.ub)); g < gap)
            gap = g, match = &y;
        if (!match) continue;
        ++kept;
        EXPECT_EQ(x.za > x.zb, match->za > match->zb)
            << what << ": the front changed where course " << ca.course << " cell " << ca.cell
            << " crosses course " << cb.course << " cell " << cb.cell << " (u " << x.ua << ", "
            << x.ub << ")";
      }
    }
  EXPECT_GT(found, 0) << what;
  EXPECT_GE(kept, 0.9 * found) << what << ": " << kept << " of " << found
                               << " crossings still there";
  test::checkCoursesC2(relaxed, what, relaxed.spec().twoLayer->courses.front().closed, 5);
}

// The example programs, at the default yarn and (where the default clears already) a thicker
// one; interlock's 38 courses and the jacquards' 16 in the optimised build only.
void checkExample(const char* file, double d) {
  const std::string what = std::string(file) + " at d " + std::to_string(d);
  const fs::path program = kData / file;
  checkRelaxed(fabricOf(program, d, false), fabricOf(program, d, true), what);
}

TEST(TwoLayerRelax, TubeClearsItsHairpinsAndLayers) {
  checkExample("tube.k", 0.16);
}

TEST(TwoLayerRelax, FullRibClearsAThickerYarn) {
  checkExample("full-rib.k", 0.16);  // clear as drawn: nothing moves
  checkExample("full-rib.k", 0.22);
}

TEST(TwoLayerRelax, InterlockClears) {
  if (!kOptimizedBuild) GTEST_SKIP() << "38 courses of 30 loops: the optimised build checks them";
  checkExample("ke-interlock.k", 0.16);
}

TEST(TwoLayerRelax, JacquardsClear) {
  if (!kOptimizedBuild)
    GTEST_SKIP() << "16 courses of 32 cells and 2 yarns: the optimised build checks them";
  checkExample("jacquard-birdseye.k", 0.16);  // clear as drawn
  checkExample("jacquard-ladder.k", 0.2);
}

// Seeded random tubes, interlocks and full ribs, at yarns from the default to thicker ones (the
// drawn layers' offset follows d, so each draws its own overlaps).
TEST(TwoLayerRelax, RandomBodiesClearHoldTheirLengthsAndCrossings) {
  std::mt19937 rng(testSeed(47));
  TempDir dir;
  const int trials = kOptimizedBuild ? 6 : 3;
  for (int trial = 0; trial < trials; ++trial) {
    const int kind = trial % 3;
    const int needles =
        std::uniform_int_distribution<int>(3, kOptimizedBuild ? 8 : 5)(rng) * (kind == 1 ? 2 : 1);
    const int courses =
        std::uniform_int_distribution<int>(3, kOptimizedBuild ? 7 : 4)(rng) * (kind == 1 ? 2 : 1);
    const double d = std::uniform_real_distribution<double>(0.16, 0.22)(rng);
    const std::string names[] = {"tube", "interlock", "full rib"};
    const std::string what = names[kind] + " of " + std::to_string(needles) + " needles, " +
                             std::to_string(courses) + " courses, d " + std::to_string(d) +
                             " (seed " + std::to_string(testSeed(47)) + ", trial " +
                             std::to_string(trial) + ")";
    const std::string text = kind == 0   ? tubeProgram(needles, courses)
                             : kind == 1 ? interlockProgram(needles, courses)
                                         : fullRibProgram(needles, courses);
    const fs::path program = dir.file("body.k", text);
    const Fabric drawn = fabricOf(program, d, false);
    const Fabric relaxed = fabricOf(program, d, true);
    checkRelaxed(drawn, relaxed, what);
  }
}

Fabric physicalFabricOf(const fs::path& program, double d) {
  FabricSpec spec;
  setSpecField(spec, "knitout", program.string());
  setSpecField(spec, "yarn_diameter", std::to_string(d));
  setSpecField(spec, "relax", "physical");
  return Fabric(resolveFabricSpec(spec));
}

// Every loop's legs on their side of the head they are pulled through (a round's loop through the
// loop on its needle and bed a round below: the same cell): at each crossing of the loop's cell
// (without its feet) with that head in the front view, the legs in front for a front-bed loop,
// behind for a back-bed one. Returns the crossings seen; counts those on the wrong side.
int tubeSidesSeen(const Fabric& f, int& wrong, std::string& where) {
  int seen = 0;
  const auto& courses = f.spec().twoLayer->courses;
  for (int i = 1; i < f.courses(); ++i)
    for (int k = 0; k < f.wales(); ++k) {
      const bool back = courses[static_cast<size_t>(i)].loops[static_cast<size_t>(k)].back;
      const auto legs = test::sampleStretch(f, i, 0, k + 0.1, k + 0.9, 96);
      const auto head = test::sampleStretch(f, i - 1, 0, k + 0.35, k + 0.65, 48);
      for (const test::Crossing& c : test::crossings(legs, head)) {
        ++seen;
        if ((c.za > c.zb) == back) {
          ++wrong;
          where = "round " + std::to_string(i) + " loop " + std::to_string(k);
        }
      }
    }
  return seen;
}

// --relax=physical on seeded random tubes: stationary with the anchor released to 0, the yarns
// clear of d (three measures), every cell's yarn its drawn length, the loops still interlaced (the
// relaxation's linking numbers, and here each loop's legs on their side of its parent's head), C²
// courses, and the tube's own period: its round's climb (C) and width found by the relaxation.
TEST(TwoLayerRelax, TubesRelaxPhysically) {
  if (!kOptimizedBuild) GTEST_SKIP() << "about 2 s a tube in the optimised build, which checks them";
  std::mt19937 rng(testSeed(53));
  TempDir dir;
  for (int trial = 0; trial < 2; ++trial) {
    const int needles = std::uniform_int_distribution<int>(3, 5)(rng);
    const int rounds = std::uniform_int_distribution<int>(3, 4)(rng);
    const double d = std::uniform_real_distribution<double>(0.16, 0.22)(rng);
    const std::string what = "tube of " + std::to_string(needles) + " needles, " + std::to_string(rounds) +
                             " rounds, d " + std::to_string(d) + " (seed " + std::to_string(testSeed(53)) +
                             ", trial " + std::to_string(trial) + ")";
    const fs::path program = dir.file("tube.k", tubeProgram(needles, rounds));
    const Fabric drawn = fabricOf(program, d, false);
    const Fabric relaxed = physicalFabricOf(program, d);
    ASSERT_TRUE(relaxed.physicalRelaxation().has_value()) << what;
    const PhysicalRelaxation& r = *relaxed.physicalRelaxation();
    EXPECT_TRUE(r.converged) << what;
    EXPECT_EQ(r.accepted, RelaxAcceptance::Stationary) << what;
    EXPECT_EQ(r.anchor, 0.0) << what;
    EXPECT_LE(r.gradientNorm, r.gradientTolerance) << what;
    ASSERT_GE(r.anchorStages.size(), 2U) << what;
    EXPECT_EQ(r.anchorStages.back().anchor, 0.0) << what;
    for (const AnchorStage& a : r.anchorStages) EXPECT_TRUE(a.stationary) << what << ", anchor " << a.anchor;
    EXPECT_GE(r.clearance, d * (1.0 - 1e-3)) << what << ": the relaxation's own measure";
    EXPECT_LT(r.maxStretch, kLengthTolerance) << what;
    EXPECT_GE(analyzeFabric(relaxed).clearance.distance, d * (1.0 - 1e-3)) << what << ": the analysis";
    const Cells after = cellsOf(relaxed);
    std::string where;
    EXPECT_GE(clearanceOf(relaxed, after, d, &where), d * (1.0 - kClearanceTolerance))
        << what << ": sampled here, " << where;
    double worst = 0.0;
    for (const CellId& c : after.ids)
      worst = std::max(worst, std::abs(cellLength(relaxed, c) / cellLength(drawn, c) - 1.0));
    EXPECT_LT(worst, kLengthTolerance) << what << ": a cell's yarn length changed by " << worst;
    // The period is the relaxation's: the Fabric's C is the round's climb, every round's drift.
    EXPECT_EQ(relaxed.loop().courseSpacing, r.courseSpacing) << what;
    EXPECT_NE(relaxed.loop().courseSpacing, drawn.loop().courseSpacing) << what;
    for (int i = 0; i < relaxed.courses(); ++i)
      EXPECT_NEAR(relaxed.coursePath(i, 0).curve.drift().y(), r.courseSpacing, 1e-12) << what;
    int wrongDrawn = 0, wrongRelaxed = 0;
    std::string whereDrawn, whereRelaxed;
    const int seenDrawn = tubeSidesSeen(drawn, wrongDrawn, whereDrawn);
    const int seenRelaxed = tubeSidesSeen(relaxed, wrongRelaxed, whereRelaxed);
    EXPECT_GT(seenDrawn, 0) << what;
    EXPECT_EQ(wrongDrawn, 0) << what << ": drawn, " << whereDrawn;
    EXPECT_GE(seenRelaxed, seenDrawn / 2) << what << ": the legs no longer cross their heads";
    EXPECT_EQ(wrongRelaxed, 0) << what << ": relaxed, " << whereRelaxed << " (" << seenRelaxed << " seen)";
    test::checkCoursesC2(relaxed, what, true, 5);
  }
}

// Full rib and interlock relax physically too (their least repeats: the example programs, in a
// second or so); a double-bed jacquard is refused (one line).
TEST(TwoLayerRelax, RibAndInterlockRelaxPhysically) {
  if (!kOptimizedBuild) GTEST_SKIP() << "the optimised build checks them";
  for (const char* file : {"full-rib.k", "ke-interlock.k"}) {
    const Fabric drawn = fabricOf(kData / file, 0.16, false);
    const Fabric relaxed = physicalFabricOf(kData / file, 0.16);
    ASSERT_TRUE(relaxed.physicalRelaxation().has_value()) << file;
    const PhysicalRelaxation& r = *relaxed.physicalRelaxation();
    EXPECT_TRUE(r.converged) << file;
    EXPECT_EQ(r.anchor, 0.0) << file;
    EXPECT_GE(r.clearance, 0.16 * (1.0 - 1e-3)) << file;
    EXPECT_LT(r.maxStretch, kLengthTolerance) << file;
    EXPECT_GE(analyzeFabric(relaxed).clearance.distance, 0.16 * (1.0 - 1e-3)) << file;
    // W is the body's relaxed width over its needles, C the relaxed course spacing.
    EXPECT_NEAR(relaxed.loop().loopWidth * relaxed.spec().twoLayer->columns, r.repeatWidth, 1e-9) << file;
    EXPECT_EQ(relaxed.loop().courseSpacing, r.courseSpacing) << file;
    const Cells after = cellsOf(relaxed);
    std::string where;
    EXPECT_GE(clearanceOf(relaxed, after, 0.16, &where), 0.16 * (1.0 - kClearanceTolerance))
        << file << ": sampled here, " << where;
    // The last two courses of interlock (their loops held no course, drawn otherwise) are drawn
    // from the repeat of the courses inside: the others are compared with their drawn lengths.
    double worst = 0.0;
    for (const CellId& c : after.ids)
      if (c.course + 2 < relaxed.courses())
        worst = std::max(worst, std::abs(cellLength(relaxed, c) / cellLength(drawn, c) - 1.0));
    EXPECT_LT(worst, kLengthTolerance) << file << ": a cell's yarn length changed by " << worst;
    test::checkCoursesC2(relaxed, file, false, 5);
  }
}

// PhysicalRelaxOptions::threads in the two-layer relaxations: the full rib of a 0.22 mm yarn
// (drawn closer than d), cleared and relaxed physically as Fabric runs them, gives the same bits
// on one thread and on two (test::expectSameRelaxation).
TEST(TwoLayerRelax, TwoThreadsGiveTheSameBits) {
  const Fabric drawn = fabricOf(kData / "full-rib.k", 0.22, false);
  std::vector<std::vector<CoursePath>> paths(static_cast<size_t>(drawn.courses()));
  for (int i = 0; i < drawn.courses(); ++i)
    for (int slot = 0; slot < drawn.courseYarnCount(i); ++slot)
      paths[static_cast<size_t>(i)].push_back(drawn.coursePath(i, slot));
  for (const bool physical : {false, true}) {
    PhysicalRelaxOptions options;
    if (physical) options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0, options.anchorReleaseFloor = 1e-3;
    const auto run = [&](int threads) {
      PhysicalRelaxOptions o = options;
      o.threads = threads;
      return physical ? relaxTwoLayerPhysically(*drawn.spec().twoLayer, paths, drawn.loop(), 0.22, o)
                      : relaxTwoLayer(*drawn.spec().twoLayer, paths, drawn.loop(), 0.22, o);
    };
    const PhysicalRelaxation one = run(1), two = run(2);
    const std::string what = physical ? "relaxed physically" : "cleared";
    EXPECT_GT(one.iterations, 0) << what;
    EXPECT_EQ(one.threads, 1) << what;
    EXPECT_EQ(two.threads, 2) << what << ": the option did not reach the energy";
    test::expectSameRelaxation(one, two, what);
  }
}

// One yarn of one cell along x, C(t) = (W t + A sin 4πt, B sin 2πt, B/2 cos 4πt) at 16 data points
// (W = 1, unit scale), and its RepeatEnergy with the cell holding its own length.
struct WavyYarn {
  std::vector<std::vector<CoursePath>> start;
  std::vector<std::vector<double>> targets;
};
WavyYarn wavyYarn(double a, double b) {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<Vec3> points;
  std::vector<double> parameters;
  for (int k = 0; k < kCellDataPoints; ++k) {
    const double t = static_cast<double>(k) / kCellDataPoints;
    parameters.push_back(t);
    points.emplace_back(t + a * std::sin(4.0 * kPi * t), b * std::sin(2.0 * kPi * t),
                        0.5 * b * std::cos(4.0 * kPi * t));
  }
  CoursePath p{0, 0, {StitchType::Miss}, points, parameters,
               interpolatePeriodic(points, Vec3(1.0, 0.0, 0.0), parameters, 3).curve};
  WavyYarn w;
  w.start = {{p}};
  const mechanics::RepeatEnergy probe(w.start, 1.0, {{1.0}}, 0.05, 8);
  w.targets = {{probe.stretch(probe.startVariables())[0] + 1.0}};
  return w;
}

// The bending energy's guards against folds and kinks (RepeatEnergy::bending): sampled, κ²|C'| of
// a yarn that doubles back is finite (0 on a line), and the relaxation of a loose interlock
// (interlockProgram at gauge 15, W 1.69 mm, L 4.15 mm) stalled a leg next to a sample at anchor
// 1/256 (its speed 3e-5 of the mean), where the sampled bending was a third lower and its gradient
// wrong (1.9e4, no step lowering the energy). A yarn that runs back four times a period must cost
// at least four hairpins of diameter d (a half circle each, 2π/d) at 4 and 8 samples a span, a
// straight one whose speed varies by ±60 % nothing, and the guards' gradient must be the energy's
// (central differences, the period included, seeded amplitudes).
TEST(TwoLayerRelax, BendingGuardsAgainstFoldsAndKinks) {
  constexpr double kPi = 3.14159265358979323846;
  const double d = 0.05;
  {
    const WavyYarn straight = wavyYarn(0.6 / (4.0 * kPi), 0.0);
    const mechanics::RepeatEnergy e(straight.start, 1.0, straight.targets, d, 8);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(e.startVariables().size());
    EXPECT_LT(e.bending(e.startVariables(), g), 1e-9) << "a straight yarn, speed 0.4 to 1.6 of its mean";
  }
  for (const int samples : {4, 8}) {
    const WavyYarn folded = wavyYarn(0.2, 0.01);  // dx/dt = 1 + 0.8π cos 4πt: four reversals
    const mechanics::RepeatEnergy e(folded.start, 1.0, folded.targets, d, samples);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(e.startVariables().size());
    EXPECT_GE(e.bending(e.startVariables(), g), 4.0 * 2.0 * kPi / d)
        << "a yarn folded back four times, " << samples << " samples a span";
  }
  std::mt19937 rng(testSeed(71));
  for (int trial = 0; trial < 8; ++trial) {
    // Folded back in x but off the line (the fold's cost finite), or slowed to 0.02 to 0.09 of
    // the mean speed at t = 1/4 and 3/4, where y' and z' vanish (the slow samples' cost).
    const bool fold = trial % 2 == 0;
    const double a = fold ? std::uniform_real_distribution<double>(0.15, 0.2)(rng)
                          : std::uniform_real_distribution<double>(0.91, 0.98)(rng) / (4.0 * kPi);
    const double b = fold ? std::uniform_real_distribution<double>(0.003, 0.01)(rng)
                          : std::uniform_real_distribution<double>(0.02, 0.1)(rng);
    const std::string what = "A " + std::to_string(a) + ", B " + std::to_string(b) + " (seed " +
                             std::to_string(testSeed(71)) + ", trial " + std::to_string(trial) + ")";
    const WavyYarn w = wavyYarn(a, b);
    const mechanics::RepeatEnergy e(w.start, 1.0, w.targets, d, 8);
    Eigen::VectorXd x = e.startVariables();
    x[x.size() - 1] = 1.0;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size()), scratch = g;
    const double e0 = e.bending(x, g);
    EXPECT_GT(e0, 0.0) << what;
    double worst = 0.0, scaleOf = 0.0;
    Eigen::Index at = -1;
    for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {  // the course spacing has no bending
      const double h = 1e-6;
      Eigen::VectorXd xp = x, xm = x;
      xp[i] += h, xm[i] -= h;
      const double fd = (e.bending(xp, scratch) - e.bending(xm, scratch)) / (2.0 * h);
      scaleOf = std::max(scaleOf, std::abs(fd));
      if (const double err = std::abs(fd - g[i]); err > worst) worst = err, at = i;
    }
    EXPECT_LT(worst, 1e-5 * scaleOf) << what << ": variable " << at << " of " << x.size()
                                     << ", analytic " << (at >= 0 ? g[at] : 0.0);
  }
}

// The relaxed yarns are what every command uses; --relax=physical is refused with one line for a
// double-bed jacquard.
TEST(TwoLayerRelax, CommandsUseTheRelaxedYarnsAndRefusePhysicalJacquards) {
  TempDir dir;
  const std::string exe = KNITSIM_EXE;
  const std::string tube = dir.file("tube.k", tubeProgram(4, 3)).string();
  auto r = test::runCommand(exe + " analyze --json --relax --knitout '" + tube + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json a = nlohmann::json::parse(r.out);
  const nlohmann::json& block = a["relaxation"];
  ASSERT_TRUE(block.is_object()) << r.out;
  EXPECT_EQ(block["method"], "clear");
  for (const char* key :
       {"iterations", "seconds", "converged", "clearance_before_mm", "clearance_mm", "max_stretch"})
    EXPECT_TRUE(block.contains(key)) << key;
  EXPECT_GT(block["iterations"].get<int>(), 0);
  EXPECT_LT(block["clearance_before_mm"].get<double>(), a["yarn_diameter_mm"].get<double>());
  EXPECT_GE(a["min_clearance_mm"].get<double>(),
            a["yarn_diameter_mm"].get<double>() * (1.0 - 1e-3));
  // path and curve write the relaxed yarns: not the drawn ones, and the Fabric's relaxed points.
  for (const std::string command : {"path", "curve"}) {
    const auto drawn = test::runCommand(exe + " " + command + " --knitout '" + tube + "'");
    const auto relaxed =
        test::runCommand(exe + " " + command + " --relax --knitout '" + tube + "'");
    ASSERT_EQ(drawn.exitCode, 0) << drawn.err;
    ASSERT_EQ(relaxed.exitCode, 0) << relaxed.err;
    EXPECT_NE(drawn.out, relaxed.out) << command;
  }
  const fs::path glb = dir.path() / "tube.glb";
  r = test::runCommand(exe + " export '" + glb.string() + "' --relax --knitout '" + tube +
                       "' --samples-per-loop 8 --sides 6");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(glb));
  const fs::path none = dir.path() / "none.glb";
  r = test::runCommand(exe + " export '" + none.string() + "' --relax=physical --knitout '" +
                       (kData / "jacquard-birdseye.k").string() + "'");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("relax:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--relax=physical"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(none));
}

}  // namespace
}  // namespace knitsim
