// A bare --relax (RelaxMode::Clear) on every built-in pattern, through Fabric: the yarns clear d
// (measured by the analysis, not by the relaxation), every stitch holds its yarn (0.5 %, 0.1 % when
// a stitch length is given), and the relaxed fabric keeps the crossing conventions of
// docs/patterns.md (a knit's legs in front of the head it is pulled through, a purl's behind, the
// loop above a tuck over both heads, a float behind what it crosses). The relaxation's report is
// truthful: converged only with the gradient test passed, otherwise accepted as feasible. Seed and
// cross miss under --relax=physical keep the conventions too; single pique fails where its tucks
// slide out.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/stitch/chart.hpp"
#include "crossings_check.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

bool holds(StitchType t) { return t == StitchType::Tuck || t == StitchType::Miss; }

using test::Crossing;
using test::crossings;
using test::sampleStretch;
using test::Stretch;

using test::faceSlot;
using test::headRange;
using test::headTop;

// Knit legs in front of every head they are pulled through, purl legs behind; returns the
// crossings checked.
int checkLoopConventions(const Fabric& f, const std::string& what) {
  int checked = 0;
  for (int i = 1; i < f.courses(); ++i)
    for (int j = 1; j + 1 < f.wales(); ++j) {
      const StitchType type = f.stitch(i, j).type;
      if (holds(type)) continue;
      std::vector<int> heads;
      int below = i - 1;
      while (below >= 0 && holds(f.stitch(below, j).type)) {
        if (f.stitch(below, j).type == StitchType::Tuck) heads.push_back(below);
        --below;
      }
      if (below < 0) continue;
      heads.push_back(below);
      // The legs: the cell without the tenth at each end, where a relaxed sinker loop passes
      // round the head below on its way between a purl wale and a knit wale (rib-2x2).
      const Stretch upper = sampleStretch(f, i, faceSlot(f, i, j), j + 0.1, j + 0.9, 160);
      for (int h : heads) {
        const int hs = faceSlot(f, h, j);
        const auto range = headRange(f, h, hs, j);
        const auto xs = crossings(upper, sampleStretch(f, h, hs, range[0], range[1], 80));
        // Squeezed courses may carry one crossing below the top part of the head taken here.
        EXPECT_GE(xs.size(), 1u) << what << ": the legs of (" << i << ", " << j
                                 << ") should cross the head of (" << h << ", " << j << ")";
        for (const Crossing& x : xs) {
          ++checked;
          // Where it fails: the z gap, the place along the upper cell and along the head, and
          // how far the crossing lies below the head's top (in units of H).
          std::ostringstream where;
          where << " at u " << x.ua << " (head u " << x.ub << " of " << range[0] << " .. " << range[1]
                << ", z gap " << x.za - x.zb << " mm, "
                << (headTop(f, h, hs, j) - f.coursePoint(h, x.ub, hs).y()) / f.loop().loopHeight
                << " H below its top)";
          if (type == StitchType::Knit)
            EXPECT_GT(x.za, x.zb) << what << ": knit (" << i << ", " << j << ")" << where.str()
                                  << " lies behind the head of (" << h << ", " << j << ")";
          else
            EXPECT_LT(x.za, x.zb) << what << ": purl (" << i << ", " << j << ")" << where.str()
                                  << " lies in front of the head of (" << h << ", " << j << ")";
        }
      }
    }
  return checked;
}

// A miss's float lies behind every yarn it crosses within its cell.
int checkFloatsBehind(const Fabric& f, const std::string& what) {
  int checked = 0;
  for (int i = 0; i < f.courses(); ++i)
    for (int slot = 0; slot < f.courseYarnCount(i); ++slot) {
      const CoursePath& path = f.coursePath(i, slot);
      for (int j = 1; j + 1 < f.wales(); ++j) {
        if (path.cells[static_cast<size_t>(j % path.columns())] != StitchType::Miss) continue;
        const Stretch floatStretch = sampleStretch(f, i, slot, j + 1.0 / 16, j + 15.0 / 16, 120);
        for (int k = std::max(0, i - kMaxHeldCourses - 2); k < std::min(f.courses(), i + 3); ++k)
          for (int s = 0; s < f.courseYarnCount(k); ++s) {
            if (k == i && s == slot) continue;
            for (const Crossing& x : crossings(floatStretch, sampleStretch(f, k, s, j - 1, j + 2, 360))) {
              ++checked;
              EXPECT_LT(x.za, x.zb) << what << ": the float of course " << i << " at wale " << j
                                    << " passes in front of course " << k << " at u " << x.ub;
            }
          }
      }
    }
  return checked;
}

class BareRelax : public ::testing::TestWithParam<std::string> {};

// A built-in pattern, a bare --relax at the default yarn and loop (no stitch length: each
// cell keeps its start length, 0.5 %), and in the optimised build a second yarn and a given
// stitch length drawn from a seeded range (0.1 %).
TEST_P(BareRelax, ClearsHoldsTheLengthAndKeepsTheConventions) {
  const std::string name = GetParam();
  // Unoptimised (the sanitizer build) the relaxations take ten times as long: the two quickest.
  if (!test::kOptimizedBuild && name != "reverse-jersey" && name != "rib-1x1")
    GTEST_SKIP() << name << ": relaxed in the optimised build only";
  const std::uint32_t seed = test::testSeed(53);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> length(2.6, 3.0), diameter(0.15, 0.17);
  struct Case {
    std::optional<double> stitchLength;
    double d = 0.16;
  };
  std::vector<Case> cases = {{std::nullopt, 0.16}};
  const double L = length(rng), d = diameter(rng);
  if (test::kOptimizedBuild && (name == "jersey" || name == "rib-1x1" || name == "garter" ||
                                 name == "single-pique" || name == "cross-miss"))
    cases.push_back({L, d});
  for (const Case& c : cases) {
    FabricSpec spec;
    spec.pattern = builtinPattern(name);
    spec.patternName = name;
    spec.loop.yarnDiameter = c.d;
    spec.explicitKeys.insert("yarn_diameter");
    if (c.stitchLength) spec.stitchLength = c.stitchLength;
    spec = resolveFabricSpec(spec);
    const StitchPattern pattern(spec.pattern);
    // Two repeats and a course: every convention is checked away from the fabric's edges.
    spec.courses = 2 * pattern.rows() + 2;
    spec.wales = 2 * pattern.columns() + 2;
    const Fabric plain(spec);
    spec.relax = true;
    spec.relaxMode = RelaxMode::Clear;
    std::ostringstream what;
    what << "seed " << seed << ", " << name << ", d " << c.d << ", L "
         << (c.stitchLength ? std::to_string(*c.stitchLength) : std::string("(Table I loop)"));
    const Fabric fabric(spec);
    const FabricAnalysis before = analyzeFabric(plain);
    const FabricAnalysis a = analyzeFabric(fabric);
    EXPECT_GE(a.clearance.distance, c.d * (1.0 - 1e-3)) << what.str();
    // The geometric clearing of jersey holds the loop length only when a stitch length is given
    // (without one it is free: docs/validation.md section 6; the default loop grows 0.9 %).
    const double tolerance = c.stitchLength ? 1e-3 : 5e-3;
    if (c.stitchLength || fabric.physicalRelaxation()) {
      EXPECT_NEAR(a.structure.yarnPerStitchMm, before.structure.yarnPerStitchMm,
                  tolerance * before.structure.yarnPerStitchMm)
          << what.str();
    }
    if (const auto& r = fabric.physicalRelaxation()) {
      EXPECT_NE(name, "jersey") << "a bare --relax on jersey is the geometric clearing";
      // Truthful: converged is the gradient test, and a feasible state is said to be one.
      EXPECT_EQ(r->converged, r->gradientNorm <= r->gradientTolerance) << what.str();
      EXPECT_EQ(r->accepted == RelaxAcceptance::Stationary, r->converged) << what.str();
      EXPECT_LE(r->maxStretch, r->converged ? 5e-3 : 1e-3) << what.str();
      EXPECT_GE(r->clearance, c.d * (1.0 - 1e-3)) << what.str();
      // Anchored to the start exactly on the charts with tucks or misses, and it says so.
      EXPECT_EQ(r->anchor > 0.0, name == "single-pique" || name == "cross-miss") << what.str();
    } else {
      EXPECT_EQ(name, "jersey");
      ASSERT_TRUE(fabric.relaxation()) << what.str();
    }
    // The conventions of docs/patterns.md on the relaxed loops, every built-in pattern (the
    // relaxation keeps the legs on their side of the heads, RepeatEnergy::side; on charts with
    // tucks or misses its anchor to the start, RepeatEnergy::anchor, keeps the held loops there).
    EXPECT_GT(checkLoopConventions(fabric, what.str()), 0) << what.str();
    (void)checkFloatsBehind(fabric, what.str());
  }
}

// Seed under --relax=physical: stationary (the gradient test passed), clear of d, its lengths
// held, the conventions kept on the relaxed loops, and the fold named: it folds out of the plane
// (docs/validation.md section 7), the frictionless model's rest state, and the analysis warns of
// it; its figures are not a prediction.
TEST(PhysicalRelax, SeedIsStationaryKeepsTheConventionsAndIsNamedFolded) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxed in the optimised build only";
  FabricSpec spec;
  spec.pattern = builtinPattern("seed");
  spec.patternName = "seed";
  spec = resolveFabricSpec(spec);
  spec.courses = 6;
  spec.wales = 6;
  spec.relax = true;
  spec.relaxMode = RelaxMode::Physical;
  const Fabric fabric(spec);
  ASSERT_TRUE(fabric.physicalRelaxation());
  const PhysicalRelaxation& r = *fabric.physicalRelaxation();
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.accepted, RelaxAcceptance::Stationary);
  EXPECT_LE(r.gradientNorm, r.gradientTolerance);
  EXPECT_LT(r.maxStretch, 5e-3);
  const FabricAnalysis a = analyzeFabric(fabric);
  EXPECT_GE(a.clearance.distance, spec.loop.yarnDiameter * (1.0 - 1e-3));
  EXPECT_GT(a.fabricThicknessMm, kFoldedThicknessDiameters * spec.loop.yarnDiameter);
  EXPECT_TRUE(a.foldWarning.has_value()) << "relaxed " << a.fabricThicknessMm << " mm thick without the fold warning";
  EXPECT_GT(checkLoopConventions(fabric, "seed, relaxed physically"), 0);
}

// Single pique under --relax=physical: its anchor continuation is stationary down to 1/16, and
// below it the tucks slide out from under the loops pulled through them (the knits' legs no
// longer cross the tucks' heads in the front view, which the linking numbers do not see) as the
// fabric compacts to C 0.2 mm. The relaxation fails and says so (RepeatEnergy::legsOnTheWrongSide)
// at the default loop and at -L 2.8 with a seeded yarn, rather than return the compacted state,
// and Fabric's error says that a bare --relax clears the chart.
TEST(PhysicalRelax, SinglePiqueFailsWhereItsTucksSlideOut) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxed in the optimised build only";
  const std::uint32_t seed = test::testSeed(61);
  std::mt19937 rng(seed);
  const double d = std::uniform_real_distribution<double>(0.13, 0.18)(rng);
  const std::vector<std::pair<std::optional<double>, double>> cases = {{std::nullopt, 0.16}, {2.8, d}};
  for (const auto& [stitchLength, diameter] : cases) {
    std::ostringstream what;
    what << "seed " << seed << ", single pique, d " << diameter << ", L "
         << (stitchLength ? std::to_string(*stitchLength) : std::string("(Table I loop)"));
    FabricSpec spec;
    spec.pattern = builtinPattern("single-pique");
    spec.patternName = "single-pique";
    spec.loop.yarnDiameter = diameter;
    spec.explicitKeys.insert("yarn_diameter");
    spec.stitchLength = stitchLength;
    spec = resolveFabricSpec(spec);
    spec.relax = true;
    spec.relaxMode = RelaxMode::Physical;
    try {
      const Fabric fabric(spec);
      ADD_FAILURE() << what.str() << ": relaxed (" << analyzeFabric(fabric).fabricThicknessMm
                    << " mm thick): check its conventions (checkLoopConventions) and move it to the tests above";
    } catch (const NumericalError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("no longer cross the head of the tuck"), std::string::npos) << what.str() << ": " << message;
      EXPECT_NE(message.find("stationary down to anchor"), std::string::npos) << what.str() << ": " << message;
      EXPECT_NE(message.find("a bare --relax"), std::string::npos) << what.str() << ": what works, said: " << message;
    }
  }
}

// Cross miss under --relax=physical: Fabric anchors it to the start and lowers the anchor to none
// (PhysicalRelaxOptions::anchorRelease), and it reaches a stationary point of the free fabric: no
// anchor left, clear of d (measured by the analysis), every stitch holding its yarn, the relaxed
// repeat periodic with its own width and course spacing, and the conventions kept on the relaxed
// loops and floats. Single pique loses its minimum on the way and fails (docs/validation.md).
TEST(PhysicalRelax, CrossMissConvergesUnanchoredAndKeepsTheConventions) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxed in the optimised build only";
  FabricSpec spec;
  spec.pattern = builtinPattern("cross-miss");
  spec.patternName = "cross-miss";
  spec = resolveFabricSpec(spec);
  const StitchPattern pattern(spec.pattern);
  spec.courses = 2 * pattern.rows() + 2;
  spec.wales = 2 * pattern.columns() + 2;
  const Fabric plain(spec);
  spec.relax = true;
  spec.relaxMode = RelaxMode::Physical;
  const Fabric fabric(spec);
  ASSERT_TRUE(fabric.physicalRelaxation());
  const PhysicalRelaxation& r = *fabric.physicalRelaxation();
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.accepted, RelaxAcceptance::Stationary);
  EXPECT_EQ(r.anchor, 0.0) << "the free fabric's stationary point, not an anchored one";
  ASSERT_FALSE(r.anchorStages.empty());
  EXPECT_EQ(r.anchorStages.front().anchor, 1.0);
  EXPECT_LE(r.gradientNorm, r.gradientTolerance);
  EXPECT_LT(r.maxStretch, 5e-3);
  const FabricAnalysis before = analyzeFabric(plain);
  const FabricAnalysis a = analyzeFabric(fabric);
  EXPECT_GE(a.clearance.distance, spec.loop.yarnDiameter * (1.0 - 1e-3));
  EXPECT_NEAR(a.structure.yarnPerStitchMm, before.structure.yarnPerStitchMm, 5e-3 * before.structure.yarnPerStitchMm);
  // Its own period: the fabric's W and C are the relaxation's, and every course tiles with it.
  EXPECT_DOUBLE_EQ(fabric.loop().loopWidth, r.repeatWidth / pattern.columns());
  EXPECT_DOUBLE_EQ(fabric.loop().courseSpacing, r.courseSpacing);
  for (const auto& row : r.paths)
    for (const CoursePath& path : row) {
      EXPECT_NEAR(path.curve.drift().x(), r.repeatWidth, 1e-12);
      for (double u = -1.2; u < 1.2; u += 0.0537)
        EXPECT_LT((path.curve.point(u + 1.0) - path.curve.point(u) - path.curve.drift()).norm(), 1e-12) << u;
    }
  EXPECT_GT(checkLoopConventions(fabric, "cross miss, relaxed physically"), 0);
  EXPECT_GT(checkFloatsBehind(fabric, "cross miss, relaxed physically"), 0);
}

// The z extent of a repeat's relaxed data points (mm), the yarn not counted.
double zExtent(const std::vector<std::vector<CoursePath>>& rows) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& row : rows)
    for (const CoursePath& p : row)
      for (const Vec3& v : p.dataPoints) lo = std::min(lo, v.z()), hi = std::max(hi, v.z());
  return hi - lo;
}

// Seed relaxed with friction at the contacts (PhysicalRelaxOptions::friction, through the anchor
// continuation) stays flat: stationary with no anchor left, clear of d, its lengths held, and at
// most 7·d thick, where its flat anchored states are 4.5 to 5·d and the frictionless fold 11·d
// (docs/validation.md section 7); the conventions kept on its relaxed loops (a Fabric carrying the
// relaxed repeat). μ 4, above any yarn's: at 2 and below seed slides on towards its fold and the
// relaxation fails (docs/validation.md section 7).
TEST(PhysicalRelax, FrictionKeepsSeedFlat) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxed in the optimised build only";
  FabricSpec spec;
  spec.pattern = builtinPattern("seed");
  spec.patternName = "seed";
  spec = resolveFabricSpec(spec);
  spec.courses = 6;
  spec.wales = 6;
  const StitchPattern pattern(spec.pattern);
  const double d = spec.loop.yarnDiameter;
  PhysicalRelaxOptions options;
  options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0, options.anchorReleaseFloor = 1e-3;
  options.maxIterations = 200000;
  options.friction = 4.0;
  const PhysicalRelaxation r = relaxPhysical(pattern, spec.loop, d, spec.stitchLength, options);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.anchor, 0.0) << "the stationary point with friction and no anchor";
  EXPECT_LE(r.gradientNorm, r.gradientTolerance);
  EXPECT_LT(r.maxStretch, 5e-3);
  EXPECT_GE(r.clearance, d * (1.0 - 1e-3));
  EXPECT_GT(r.frictionPairs, 0);
  EXPECT_GT(r.frictionEnergy, 0.0) << "the contacts slipped";
  const double thickness = zExtent(r.paths) + d;
  EXPECT_LT(thickness, 7.0 * d) << "folded: " << thickness << " mm";
  const auto json = physicalRelaxationToJson(r);
  EXPECT_EQ(json.at("friction"), 4.0);
  EXPECT_EQ(json.at("friction_pairs"), r.frictionPairs);
  // The relaxed repeat carried into a Fabric, as Fabric itself would make it.
  auto repeat = std::make_shared<RelaxedRepeat>();
  repeat->input = spec.loop;
  repeat->yarnDiameter = d;
  repeat->stitchLength = spec.stitchLength;
  repeat->report = r;
  repeat->output = relaxedLoop(spec, pattern, r);
  spec.relaxedRepeat = repeat;
  spec.relax = true;
  spec.relaxMode = RelaxMode::Physical;
  const Fabric fabric(spec);
  ASSERT_TRUE(fabric.physicalRelaxation());
  ASSERT_EQ(fabric.physicalRelaxation()->friction, 4.0) << "relaxed again instead of carried";
  EXPECT_GE(analyzeFabric(fabric).clearance.distance, d * (1.0 - 1e-3));
  EXPECT_GT(checkLoopConventions(fabric, "seed, relaxed with friction"), 0);
}

INSTANTIATE_TEST_SUITE_P(Builtins, BareRelax, ::testing::ValuesIn(builtinPatternNames()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string s = param.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

}  // namespace
}  // namespace knitsim
