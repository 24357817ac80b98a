// --relax: the data points moved until the yarns clear each other, with the loop's symmetry,
// periodicity, C2 continuity and intermeshing (which yarn is in front at each crossing) kept.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/geometry/loop_length.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/mechanics/relax.hpp"
#include "knitsim/spec/spec.hpp"
#include "crossings_check.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

size_t idx(int i) {
  return static_cast<size_t>(i);
}

// The yarns of the symmetric tests: thick enough to collide, well below W/4 (where the relaxed
// loop keeps its mirror symmetry).
constexpr double kSymmetricDiameterRatio = 0.22;

// Loops drawn from the documented valid range (relax.hpp), yarns thick enough to collide.
LoopParameters randomRelaxLoop(std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  LoopParameters p;
  p.loopWidth = in(0.3, 3.0);
  p.loopHeight = p.loopWidth * in(kRelaxHeightRatio[0], kRelaxHeightRatio[1]);
  p.courseSpacing = p.loopHeight * in(kRelaxSpacingRatio[0], kRelaxSpacingRatio[1]);
  p.thickness = p.loopWidth * in(kRelaxThicknessRatio[0], kRelaxThicknessRatio[1]);
  p.yarnDiameter = p.loopWidth * in(0.12, kSymmetricDiameterRatio);
  return p;
}

double clearanceOf(const LoopParameters& loop, const LoopDisplacements& displacements) {
  FabricSpec spec;
  spec.loop = loop;
  spec.dataPointDisplacements = displacements;
  return minimumClearance(Fabric(spec)).distance;
}

double sumOfSquares(const LoopDisplacements& displacements) {
  double sum = 0.0;
  for (const Vec3& d : displacements) sum += d.squaredNorm();
  return sum;
}

// A naive relaxation to compare with: every point pushed along z by a·sin(2π·y/H) (heads back,
// lower legs forward), a found by bisection as the smallest that clears d. Empty when no a up to
// 2·T does.
std::optional<LoopDisplacements> naiveRelaxation(const LoopParameters& loop) {
  const auto push = [&](double a) {
    LoopDisplacements d = zeroDisplacements();
    for (int id = 0; id < kLoopDataPointCount; ++id)
      d[idx(id)].z() = a * std::sin(2.0 * std::numbers::pi * kTableI[idx(id)][1]);
    return d;
  };
  double lo = 0.0;
  double hi = 2.0 * loop.thickness;
  if (clearanceOf(loop, push(hi)) < loop.yarnDiameter) return std::nullopt;
  // 2T / 2^14 is far finer than the comparison needs; unoptimised builds stop there.
  for (int k = 0; k < (test::kOptimizedBuild ? 30 : 14); ++k) {
    const double mid = 0.5 * (lo + hi);
    (clearanceOf(loop, push(mid)) >= loop.yarnDiameter ? hi : lo) = mid;
  }
  return push(hi);
}

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

// One periodic cubic through the moved points, C2 at the joint between two loops.
void checkPeriodicCubic(const Fabric& fabric, const std::string& what) {
  const LoopCenterline& c = fabric.centerline();
  EXPECT_EQ(c.curve.degree(), 3) << what;
  for (size_t k = 0; k < kPathOrder.size(); ++k) {
    const Vec3 expected = fabric.dataPoints()[idx(kPathOrder[k])];
    EXPECT_LT((c.curve.point(c.dataParameters[k]) - expected).norm(), 1e-12) << what << " k " << k;
  }
  const auto left = c.curve.derivatives(1.0, 2, KnotSide::Left);
  const auto right = c.curve.derivatives(1.0, 2, KnotSide::Right);
  for (size_t order = 0; order < 3; ++order)
    EXPECT_LT((left[order] - right[order]).norm(), 1e-9 * (1.0 + right[order].norm()))
        << what << " derivative " << order;
  const double w = fabric.loop().loopWidth;
  EXPECT_LT((c.curve.point(1.0) - Vec3(w, 0.0, 0.0)).norm(), 1e-12) << what;
}

TEST(Relax, ClearsTheYarnAndKeepsSymmetryJointsAndCrossings) {
  std::mt19937 rng(test::testSeed(61));
  // Unoptimised (sanitizer) builds take two loops of the eight: each relaxation is ~50x slower.
  const int trials = test::kOptimizedBuild ? 8 : 2;
  for (int trial = 0; trial < trials; ++trial) {
    const LoopParameters p = randomRelaxLoop(rng);
    FabricSpec spec;
    spec.loop = p;
    spec.relax = true;
    const Fabric fabric(spec);
    ASSERT_TRUE(fabric.relaxation().has_value()) << p;
    const RelaxationReport& r = *fabric.relaxation();
    // The fabric's own clearance, computed afresh from its centreline.
    const double clearance = minimumClearance(fabric).distance;
    EXPECT_GE(clearance, p.yarnDiameter) << p << " seed " << test::testSeed(61);
    EXPECT_NEAR(clearance, r.clearanceAfter, 1e-12) << p;
    EXPECT_GE(r.clearanceAfter, r.targetClearance) << p;

    // The same yarn in front at every crossing.
    const auto before = yarnCrossings(loopCenterline(p), p.courseSpacing);
    const auto after = yarnCrossings(fabric.centerline(), p.courseSpacing);
    EXPECT_FALSE(before.empty()) << p;
    EXPECT_TRUE(sameCrossingOrder(before, after))
        << p << ": " << before.size() << " crossings before, " << after.size() << " after";

    // Mirror symmetry about x = W/2, joints P0 and P8 fixed, P4 on the symmetry line.
    const LoopDisplacements& d = r.displacements;
    for (const auto& [a, b] : kMirrorPairs) {
      EXPECT_NEAR(d[idx(a)].x(), -d[idx(b)].x(), 1e-15) << p << " pair " << a << "," << b;
      EXPECT_NEAR(d[idx(a)].y(), d[idx(b)].y(), 1e-15) << p;
      EXPECT_NEAR(d[idx(a)].z(), d[idx(b)].z(), 1e-15) << p;
    }
    EXPECT_EQ(d[0], Vec3::Zero()) << p;
    EXPECT_EQ(d[8], Vec3::Zero()) << p;
    EXPECT_EQ(d[4].x(), 0.0) << p;
    if (r.clearanceBefore < p.yarnDiameter) {
      EXPECT_GT(r.maxDisplacement, 0.0) << p;
    }
    EXPECT_LT(r.maxDisplacement, 0.5 * p.yarnDiameter) << p;
    EXPECT_NEAR(r.loopLengthBefore, loopLength(loopCenterline(p)), 1e-12) << p;

    // Periodic and C2: the curve passes through the moved points, and the one-sided derivatives
    // agree at the joint between two loops.
    std::ostringstream what;
    what << p;
    checkPeriodicCubic(fabric, what.str());
  }
}

TEST(Relax, MovesLessThanANaiveZPush) {
  std::mt19937 rng(test::testSeed(62));
  int compared = 0;
  const int trials = test::kOptimizedBuild ? 4 : 1;
  // The naive push lengthens the loop; compare like with like.
  RelaxOptions free;
  free.keepLoopLength = false;
  // Some loops have no naive push to compare with: go on until one has (the unoptimised build
  // runs a single comparison).
  for (int trial = 0; trial < trials || (compared == 0 && trial < 12); ++trial) {
    const LoopParameters p = randomRelaxLoop(rng);
    const auto naive = naiveRelaxation(p);
    if (!naive) continue;
    const RelaxationReport r = relaxLoop(p, p.yarnDiameter, zeroDisplacements(), free);
    ++compared;
    EXPECT_LT(sumOfSquares(r.displacements), sumOfSquares(*naive))
        << p << " seed " << test::testSeed(62);
  }
  EXPECT_GT(compared, 0);
}

// The loop length is the yarn fed per needle, the knitter's one fixed input: with a stitch length
// given, the relaxed loop is that long to 0.1 % (it was: -L 2.8 gave 2.827 mm, 10 Ne at
// L 4.5 gave 4.66 mm).
TEST(Relax, KeepsTheStitchLength) {
  struct Case {
    double stitchLength;
    const char* count;
  };
  const std::vector<Case> cases = test::kOptimizedBuild
                                      ? std::vector<Case>{{2.8, "20tex"}, {4.5, "10Ne"}}
                                      : std::vector<Case>{{2.8, "20tex"}};
  for (const Case& c : cases) {
    FabricSpec s;
    s.stitchLength = c.stitchLength;
    s.yarnCount = parseYarnCount(c.count);
    s.relax = true;
    const Fabric fabric(resolveFabricSpec(s));
    const FabricAnalysis a = analyzeFabric(fabric);
    EXPECT_NEAR(a.loopLengthMm / c.stitchLength, 1.0, 1e-3) << c.stitchLength << " " << c.count;
    EXPECT_FALSE(a.interpenetrating) << c.stitchLength << " " << c.count;
    ASSERT_TRUE(fabric.relaxation().has_value());
    EXPECT_NEAR(fabric.relaxation()->loopLengthAfter, a.loopLengthMm, 1e-9);
  }
  const auto cli = knitsim("analyze -L 2.8 --relax --json");
  ASSERT_EQ(cli.exitCode, 0) << cli.err;
  const auto j = nlohmann::json::parse(cli.out);
  EXPECT_NEAR(j["loop_length_mm"].get<double>() / 2.8, 1.0, 1e-3) << cli.out;
  EXPECT_NEAR(j["relaxation"]["loop_length_after_mm"].get<double>(),
              j["loop_length_mm"].get<double>(), 1e-9);
}

// When the relaxation cannot clear the yarn it says how far it got: the best clearance of all its
// iterates, never the last iterate's (it was: -L 2.6 --yarn-tex 30 diverged to 4e-16 mm
// and reported that as the best).
TEST(Relax, AFailureReportsTheBestClearanceReached) {
  FabricSpec s;
  s.stitchLength = 2.6;
  s.yarnCount = YarnCount{30.0, CountSystem::Tex};
  const FabricSpec r = resolveFabricSpec(s);
  const LoopParameters& p = r.loop;
  RelaxOptions options;
  if (!test::kOptimizedBuild) options.maxIterations = 6;
  const double before = clearanceOf(p, zeroDisplacements());
  try {
    const RelaxationReport report = relaxLoop(p, p.yarnDiameter, zeroDisplacements(), options);
    EXPECT_GE(report.clearanceAfter, report.targetClearance) << p;  // cleared: then truly
    EXPECT_NEAR(report.loopLengthAfter / 2.6, 1.0, 1e-3) << p;
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    const std::string key = "the best clearance reached is ";
    const auto at = what.find(key);
    ASSERT_NE(at, std::string::npos) << what;
    const double best = std::stod(what.substr(at + key.size()));
    EXPECT_GE(best, before) << what;  // never worse than where it started
    EXPECT_LT(best, p.yarnDiameter * (1.0 + options.margin)) << what;
  }
}

TEST(Relax, NothingMovesWhenTheYarnAlreadyClears) {
  std::mt19937 rng(test::testSeed(63));
  for (int trial = 0; trial < 4; ++trial) {
    LoopParameters p = randomRelaxLoop(rng);
    const double clearance = clearanceOf(p, zeroDisplacements());
    p.yarnDiameter = 0.9 * clearance;
    const RelaxationReport r = relaxLoop(p, p.yarnDiameter);
    EXPECT_EQ(sumOfSquares(r.displacements), 0.0) << p;
    EXPECT_TRUE(r.movedPoints.empty()) << p;
    EXPECT_EQ(r.iterations, 0) << p;
    EXPECT_EQ(r.clearanceAfter, r.clearanceBefore) << p;
  }
}

TEST(Relax, DefaultJerseyMovesPointsByMicrometres) {
  const LoopParameters p;
  const RelaxationReport r = relaxLoop(p, p.yarnDiameter);
  EXPECT_LT(r.clearanceBefore, p.yarnDiameter);  // the paper's loop collides (validation.md)
  EXPECT_GE(r.clearanceAfter, p.yarnDiameter);
  EXPECT_GT(r.maxDisplacement, 1e-4);
  EXPECT_LT(r.maxDisplacement, 0.05);
  EXPECT_FALSE(r.movedPoints.empty());
  const nlohmann::json j = relaxationToJson(r);
  EXPECT_EQ(j["moved_points"].size(), r.movedPoints.size());
  EXPECT_EQ(j["displacements_mm"].size(), 17U);
  EXPECT_DOUBLE_EQ(j["max_displacement_mm"].get<double>(), r.maxDisplacement);
}

TEST(Relax, OutsideTheRangeThrowsNamingRelax) {
  LoopParameters p;
  p.yarnDiameter = 1.5 * p.loopWidth;  // thicker than a wale is wide: nothing can clear it
  try {
    (void)relaxLoop(p, p.yarnDiameter);
    FAIL() << "no error for d = 1.5 W";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("relax: ", 0), 0U) << what;
    EXPECT_NE(what.find("d/W <="), std::string::npos) << what;
    EXPECT_NE(what.find("the clearance is "), std::string::npos) << what;
  }
}

// ---- thick yarns: d/W from 0.20 to 0.35 ---------------------------------------------------------

// Knit legs in front of the head they pass through (docs/patterns.md), each leg of loop (1, 1)
// separately; returns the crossings checked.
int checkLegsInFrontOfTheHead(const Fabric& f, const std::string& what) {
  int checked = 0;
  const int slot = test::faceSlot(f, 0, 1);
  const auto range = test::headRange(f, 0, slot, 1);
  const test::Stretch head = test::sampleStretch(f, 0, slot, range[0], range[1], 120);
  for (const auto& [u0, u1] : {std::pair{1.05, 1.5}, std::pair{1.5, 1.95}}) {
    const test::Stretch leg = test::sampleStretch(f, 1, test::faceSlot(f, 1, 1), u0, u1, 120);
    const auto xs = test::crossings(leg, head);
    EXPECT_GE(xs.size(), 1U) << what << ": the leg u " << u0 << " to " << u1
                             << " of loop (1, 1) does not cross the head of (0, 1)";
    for (const test::Crossing& x : xs) {
      ++checked;
      EXPECT_GT(x.za, x.zb) << what << ": the leg of (1, 1) at u " << x.ua
                            << " lies behind the head of (0, 1)";
    }
  }
  return checked;
}

// A bare --relax up to d/W 0.35 (it used to stop at 0.245): seeded loops of sensible shapes,
// the yarn drawn from d/W 0.20 to 0.35, the length free (no stitch length).
TEST(Relax, ThickYarnsClearKeepingTheConventions) {
  const std::uint32_t seed = test::testSeed(65);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  // Unoptimised (sanitizer) builds: one loop, each relaxation is ~50x slower.
  const int trials = test::kOptimizedBuild ? 2 : 1;
  for (int trial = 0; trial < trials; ++trial) {
    LoopParameters p;
    p.loopWidth = in(0.5, 1.5);
    p.loopHeight = p.loopWidth * in(1.0, 1.5);
    p.courseSpacing = p.loopHeight * in(0.55, 0.7);
    p.thickness = p.loopWidth * in(0.3, 0.45);
    // One trial each half of the range, so the thickest yarns are always among them; the
    // unoptimised build takes the thick half.
    const double lo = test::kOptimizedBuild && trial == 0 ? 0.20 : 0.275;
    p.yarnDiameter = p.loopWidth * in(lo, lo + 0.075);
    std::ostringstream what;
    what << p << " d/W " << p.yarnDiameter / p.loopWidth << " seed " << seed;
    FabricSpec spec;
    spec.loop = p;
    spec.courses = 3;
    spec.wales = 3;
    spec.relax = true;
    try {
      const Fabric fabric(spec);
      ASSERT_TRUE(fabric.relaxation().has_value()) << what.str();
      // The analysis of this 3 × 3 fabric, and the relaxation's own of the unbounded one.
      EXPECT_GE(minimumClearance(fabric).distance, p.yarnDiameter * (1.0 - 1e-3)) << what.str();
      EXPECT_GE(fabric.relaxation()->clearanceAfter, p.yarnDiameter * (1.0 - 1e-3)) << what.str();
      EXPECT_TRUE(sameCrossingOrder(yarnCrossings(loopCenterline(p), p.courseSpacing),
                                    yarnCrossings(fabric.centerline(), p.courseSpacing)))
          << what.str();
      EXPECT_GE(checkLegsInFrontOfTheHead(fabric, what.str()), 2) << what.str();
      checkPeriodicCubic(fabric, what.str());
      EXPECT_EQ(fabric.relaxation()->displacements[0], Vec3::Zero()) << what.str();
      EXPECT_EQ(fabric.relaxation()->displacements[8], Vec3::Zero()) << what.str();
    } catch (const NumericalError& e) {
      ADD_FAILURE() << what.str() << ": " << e.what();
    }
  }
}

// With a stitch length the loop length is held to 0.1 %: seeded stitch lengths and yarns up to
// d/W 0.25 clear so; a yarn the loop of that length cannot take (it jams: l/d below about 14)
// fails with a NumericalError that says how far it got, never a silent bad shape.
TEST(Relax, ThickYarnsHoldTheStitchLengthOrReportTheJam) {
  const std::uint32_t seed = test::testSeed(66);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  FabricSpec s;
  s.stitchLength = in(2.5, 3.2);
  s.yarnCount = YarnCount{20.0, CountSystem::Tex};
  const LoopParameters shape = resolveFabricSpec(s).loop;  // W from the stitch length alone
  std::ostringstream what;
  // The tex that gives d/W = r (d = 4.44e-3·sqrt(tex/ρ) cm, cotton).
  const auto texFor = [&](double r) {
    const double dCm = 0.1 * r * shape.loopWidth;
    return kCottonDensity * std::pow(dCm / 4.44e-3, 2.0);
  };
  s.yarnCount = YarnCount{texFor(in(0.20, 0.25)), CountSystem::Tex};
  s.relax = true;
  s.courses = 3;
  s.wales = 3;
  const FabricSpec clear = resolveFabricSpec(s);
  what << "L " << *s.stitchLength << " " << clear.loop << " d/W "
       << clear.loop.yarnDiameter / clear.loop.loopWidth << " seed " << seed;
  try {
    const Fabric fabric(clear);
    const FabricAnalysis a = analyzeFabric(fabric);
    EXPECT_NEAR(a.loopLengthMm / *s.stitchLength, 1.0, 1e-3) << what.str();
    EXPECT_GE(minimumClearance(fabric).distance, clear.loop.yarnDiameter * (1.0 - 1e-3))
        << what.str();
    EXPECT_GE(checkLegsInFrontOfTheHead(fabric, what.str()), 2) << what.str();
    checkPeriodicCubic(fabric, what.str());
  } catch (const NumericalError& e) {
    ADD_FAILURE() << what.str() << ": " << e.what();
  }

  // Jammed: d/W 0.30 to 0.35 with the length held is l/d 11 to 13. Few steps suffice to show the
  // failure's form (the unbounded search costs 20 s and fails the same way).
  LoopParameters jam = clear.loop;
  jam.yarnDiameter = jam.loopWidth * in(0.30, 0.35);
  RelaxOptions options;
  options.maxIterations = 8;
  std::ostringstream jammed;
  jammed << jam << " d/W " << jam.yarnDiameter / jam.loopWidth << " seed " << seed;
  const double before = clearanceOf(jam, zeroDisplacements());
  try {
    (void)relaxLoop(jam, jam.yarnDiameter, zeroDisplacements(), options);
    ADD_FAILURE() << jammed.str() << ": a jammed loop cleared with its length held";
  } catch (const NumericalError& e) {
    const std::string message = e.what();
    const std::string key = "the best clearance reached is ";
    const auto at = message.find(key);
    ASSERT_NE(at, std::string::npos) << jammed.str() << ": " << message;
    const double best = std::stod(message.substr(at + key.size()));
    EXPECT_GE(best, before) << jammed.str() << ": " << message;
    EXPECT_LT(best, jam.yarnDiameter) << jammed.str() << ": " << message;
    EXPECT_NE(message.find("d/W"), std::string::npos) << message;
  }
}

// ---- crossings ---------------------------------------------------------------------------------

TEST(Crossings, AreWhereTheProjectionsMeet) {
  std::mt19937 rng(test::testSeed(64));
  for (int trial = 0; trial < 6; ++trial) {
    const LoopParameters p = test::randomLoop(rng);
    const LoopCenterline c = loopCenterline(p);
    const auto crossings = yarnCrossings(c, p.courseSpacing);
    EXPECT_FALSE(crossings.empty()) << p;
    for (const Crossing& x : crossings) {
      const Vec3 a = c.curve.point(x.u);
      const Vec3 b = c.curve.point(x.v + x.wale) + Vec3(0.0, x.course * p.courseSpacing, 0.0);
      EXPECT_LT((a - b).head<2>().norm(), 1e-9) << p << " course " << x.course;
      EXPECT_NEAR(a.z() - b.z(), x.zGap, 1e-12) << p;
      EXPECT_GT(std::abs(x.zGap), 0.0) << p;
    }
    // Mirror symmetry: the crossings come in mirrored pairs with the same yarn in front.
    int front = 0;
    for (const Crossing& x : crossings) front += x.firstInFront() ? 1 : -1;
    EXPECT_EQ(crossings.size() % 2, 0U) << p;
    EXPECT_EQ(front % 2, 0) << p;
  }
}

TEST(Crossings, OrderComparisonSeesAFlip) {
  const LoopParameters p;
  const auto crossings = yarnCrossings(loopCenterline(p), p.courseSpacing);
  ASSERT_FALSE(crossings.empty());
  EXPECT_TRUE(sameCrossingOrder(crossings, crossings));
  auto flipped = crossings;
  flipped[0].zGap = -flipped[0].zGap;
  EXPECT_FALSE(sameCrossingOrder(crossings, flipped));
  auto fewer = crossings;
  fewer.pop_back();
  EXPECT_FALSE(sameCrossingOrder(crossings, fewer));
  // Pushing the heads forward through the next course's legs flips crossings.
  LoopDisplacements d = zeroDisplacements();
  for (int id : {3, 4, 5, 11, 12, 13, 14}) d[idx(id)].z() = 3.0 * p.thickness;
  EXPECT_FALSE(sameCrossingOrder(crossings, yarnCrossings(loopCenterline(p, d), p.courseSpacing)));
  EXPECT_THROW((void)yarnCrossings(loopCenterline(p), p.courseSpacing, 4), InvalidParameterError);
}

// ---- spec key and command line -----------------------------------------------------------------

TEST(RelaxSpec, JsonAndTextForms) {
  EXPECT_TRUE(applySpecJson(nlohmann::json{{"relax", true}}).relax);
  EXPECT_FALSE(applySpecJson(nlohmann::json{{"relax", false}}).relax);
  try {
    (void)applySpecJson(nlohmann::json{{"relax", 1}});
    FAIL();
  } catch (const InvalidParameterError& e) {
    EXPECT_EQ(e.field(), "relax");
  }
  FabricSpec spec;
  setSpecField(spec, "relax", "true");
  EXPECT_TRUE(spec.relax);
  EXPECT_EQ(specToJson(spec)["relax"], true);
  EXPECT_TRUE(applySpecJson(specToJson(spec)).relax);
  EXPECT_THROW(setSpecField(spec, "relax", "maybe"), InvalidParameterError);
}

TEST(RelaxCli, AnalyzeReportsTheRelaxation) {
  const auto plain = knitsim("analyze --json");
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_TRUE(p["interpenetrating"].get<bool>());
  EXPECT_TRUE(p["relaxation"].is_null());

  const auto relaxed = knitsim("analyze --relax --json");
  ASSERT_EQ(relaxed.exitCode, 0) << relaxed.err;
  const auto r = nlohmann::json::parse(relaxed.out);
  EXPECT_FALSE(r["interpenetrating"].get<bool>());
  EXPECT_GE(r["min_clearance_mm"].get<double>(), r["yarn_diameter_mm"].get<double>());
  const auto& x = r["relaxation"];
  ASSERT_TRUE(x.is_object());
  EXPECT_GT(x["max_displacement_mm"].get<double>(), 0.0);
  EXPECT_NEAR(x["clearance_before_mm"].get<double>(), p["min_clearance_mm"].get<double>(), 1e-12);
  EXPECT_NEAR(x["clearance_after_mm"].get<double>(), r["min_clearance_mm"].get<double>(), 1e-12);
  EXPECT_FALSE(x["moved_points"].empty());

  const auto table = knitsim("analyze --relax --strict");
  EXPECT_EQ(table.exitCode, 0) << table.err;
  EXPECT_NE(table.out.find("max displacement"), std::string::npos) << table.out;
}

TEST(RelaxCli, EverySubcommandTakesRelax) {
  const auto plain = knitsim("points");
  const auto relaxed = knitsim("points --relax");
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  ASSERT_EQ(relaxed.exitCode, 0) << relaxed.err;
  EXPECT_NE(plain.out, relaxed.out);  // the moved points
  for (const char* command : {"curve", "path"}) {
    const auto r = knitsim(std::string(command) + " --relax -m 2 -n 2");
    EXPECT_EQ(r.exitCode, 0) << command << ": " << r.err;
  }
  // Thicker than the course spacing: nothing can clear it, a run-time failure (exit 1).
  const auto bad = knitsim("analyze --relax -d 1.2");
  EXPECT_EQ(bad.exitCode, 1) << bad.err;
  EXPECT_NE(bad.err.find("relax"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace knitsim
