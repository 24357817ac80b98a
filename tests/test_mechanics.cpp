// The physical relaxation (relaxPhysical, knitsim/mechanics/physical.hpp): analytic gradients
// against finite differences, convergence, clearance, length and crossing order on jersey over a
// seeded range of d/L and on the built-in patterns, periodicity of the relaxed repeat, Fabric's
// use of it, and the command line's bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <fstream>
#include <numbers>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/geometry/loop_length.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/mechanics/relax.hpp"
#include "knitsim/spec/spec.hpp"
#include "knitsim/stitch/chart.hpp"
#include "process.hpp"
#include "same_relaxation.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

using mechanics::RepeatEnergy;

// One energy term at x, with its gradient.
double term(const RepeatEnergy& e, int which, const Eigen::VectorXd& x, Eigen::VectorXd& g,
            const Eigen::VectorXd& multipliers, double floor, double activation) {
  g.setZero(x.size());
  switch (which) {
    case 0: return e.bending(x, g);
    case 1: return e.contact(x, g, floor, activation, 0.7);
    case 2: return e.length(x, g, multipliers, 37.0);
    // A radius far above the yarn's, so that many leg/head pairs are inside its margin.
    case 3: return e.side(x, g, 6.0 * activation, 5.0);
    // The anchor to the start (the perturbed x is away from it everywhere).
    default: {
      Eigen::VectorXd reference = e.startVariables();
      reference[reference.size() - 1] = 0.2;
      return e.anchor(x, g, reference, 3.0);
    }
  }
}

// Every cell of every yarn of `start` holding one stitch length (the energies' unit).
std::vector<std::vector<double>> unitTargets(const std::vector<std::vector<CoursePath>>& start) {
  std::vector<std::vector<double>> targets;
  for (const auto& row : start)
    for (const CoursePath& p : row) targets.emplace_back(static_cast<size_t>(p.columns()), 1.0);
  return targets;
}

// Every term's analytic gradient against central differences, on seeded random perturbations of
// the start geometry of jersey, a rib, seed and single pique (several yarns, images in x and y, tucks).
TEST(Mechanics, GradientsMatchFiniteDifferences) {
  const std::uint32_t seed = test::testSeed(31);
  std::mt19937 rng(seed);
  for (const char* name : {"jersey", "rib-1x1", "seed", "single-pique"}) {
    const StitchPattern pattern(builtinPattern(name));
    const LoopParameters loop;
    const auto start = coursePaths(pattern, loop);
    const std::vector<std::vector<double>> targets = unitTargets(start);
    const double L = loopLength(loop);
    const RepeatEnergy energy(start, L, targets, loop.yarnDiameter / L, 3);
    for (int trial = 0; trial < 2; ++trial) {
      Eigen::VectorXd x = energy.startVariables();
      x[x.size() - 1] = loop.courseSpacing / L;
      std::normal_distribution<double> noise(0.0, 0.003);
      for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += noise(rng);
      Eigen::VectorXd multipliers(energy.cellCount());
      for (Eigen::Index i = 0; i < multipliers.size(); ++i) multipliers[i] = noise(rng) * 100.0;
      // Contact: a floor well inside the smallest distance, an activation that takes many pairs.
      const double floor = 0.5 * energy.sampledClearance(x, 0.2);
      const double activation = 2.5 * loop.yarnDiameter / L;
      ASSERT_GT(energy.sidePairCount(), 0) << name << ": no leg/head pairs";
      for (int which = 0; which < 5; ++which) {
        Eigen::VectorXd g, ga, gb;
        const double e0 = term(energy, which, x, g, multipliers, floor, activation);
        ASSERT_TRUE(std::isfinite(e0)) << name << " term " << which;
        const double scale = std::max(1.0, g.cwiseAbs().maxCoeff());
        if (which == 1 || which == 3 || which == 4) {
          ASSERT_GT(e0, 0.0) << name << ": nothing in the "
                            << (which == 1 ? "contact zone" : which == 3 ? "side margin" : "anchor");
        }
        double worst = 0.0;
        Eigen::Index at = 0;
        for (Eigen::Index i = 0; i < x.size(); ++i) {
          const double h = 1e-6;
          Eigen::VectorXd a = x, b = x;
          a[i] += h;
          b[i] -= h;
          const double fd = (term(energy, which, a, ga, multipliers, floor, activation) -
                             term(energy, which, b, gb, multipliers, floor, activation)) / (2.0 * h);
          if (std::abs(fd - g[i]) > worst) {
            worst = std::abs(fd - g[i]);
            at = i;
          }
        }
        EXPECT_LT(worst / scale, 1e-5) << "seed " << seed << ", " << name << " trial " << trial << " term " << which
                                      << " (0 bending, 1 contact, 2 length, 3 crossing side, 4 anchor): variable " << at
                                      << " of " << x.size() << ", largest gradient " << scale;
      }
    }
  }
}

// The largest |central difference - g_i| over every variable of `energy(x, g)` (step h), and where.
template <class Energy>
std::pair<double, Eigen::Index> worstFiniteDifference(const Energy& energy, const Eigen::VectorXd& x,
                                                      const Eigen::VectorXd& g, double h) {
  double worst = 0.0;
  Eigen::Index at = 0;
  Eigen::VectorXd ga, gb;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd a = x, b = x;
    a[i] += h;
    b[i] -= h;
    ga.setZero(x.size());
    gb.setZero(x.size());
    const double fd = (energy(a, ga) - energy(b, gb)) / (2.0 * h);
    if (std::abs(fd - g[i]) > worst) worst = std::abs(fd - g[i]), at = i;
  }
  return {worst, at};
}

// The friction (RepeatEnergy::stickContacts, friction) against central differences, every
// variable the period's two included, on seeded random states of seed and single pique (pairs with
// images in x and y) moved from a seeded reference: zero energy and force at the reference, none
// for a rigid translation.
TEST(Mechanics, FrictionGradientMatchesFiniteDifferences) {
  const std::uint32_t seed = test::testSeed(43);
  std::mt19937 rng(seed);
  for (const char* name : {"seed", "single-pique"}) {
    const StitchPattern pattern(builtinPattern(name));
    const LoopParameters loop;
    const auto start = coursePaths(pattern, loop);
    const std::vector<std::vector<double>> targets = unitTargets(start);
    const double L = loopLength(loop);
    RepeatEnergy energy(start, L, targets, loop.yarnDiameter / L, 3);
    std::normal_distribution<double> noise(0.0, 0.003);
    Eigen::VectorXd reference = energy.startVariables();
    reference[reference.size() - 1] = loop.courseSpacing / L;
    for (Eigen::Index i = 0; i < reference.size(); ++i) reference[i] += noise(rng);
    const double floor = 0.5 * energy.sampledClearance(reference, 0.2);
    const double activation = 2.5 * loop.yarnDiameter / L;
    const double mu = std::uniform_real_distribution<double>(0.25, 1.0)(rng);
    const double slip = 0.05 * loop.yarnDiameter / L;
    energy.stickContacts(reference, floor, activation, 0.7, mu, slip);
    ASSERT_GT(energy.frictionPairCount(), 0) << name << ": no contact pairs";
    Eigen::VectorXd g = Eigen::VectorXd::Zero(reference.size());
    EXPECT_EQ(energy.friction(reference, g), 0.0) << name;
    EXPECT_EQ(g.cwiseAbs().maxCoeff(), 0.0) << name;
    // A rigid translation slips no pair.
    Eigen::VectorXd moved = reference;
    for (Eigen::Index i = 0; i + 2 < reference.size(); i += 3) moved.segment<3>(i) += Eigen::Vector3d(0.3, -0.2, 0.1);
    g.setZero();
    EXPECT_NEAR(energy.friction(moved, g), 0.0, 1e-12) << name;
    for (int trial = 0; trial < 2; ++trial) {
      Eigen::VectorXd x = reference;
      // Slips from below ε to several ε, so that both the elastic and the sliding parts count.
      std::normal_distribution<double> step(0.0, trial == 0 ? 0.3 * slip : 3.0 * slip);
      for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += step(rng);
      g.setZero(x.size());
      const double e0 = energy.friction(x, g);
      ASSERT_GT(e0, 0.0) << name << " trial " << trial;
      const double scale = std::max(1.0, g.cwiseAbs().maxCoeff());
      const auto [worst, at] = worstFiniteDifference(
          [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { return energy.friction(y, out); }, x, g, 1e-7);
      EXPECT_LT(worst / scale, 1e-5) << "seed " << seed << ", " << name << " trial " << trial << ", mu " << mu
                                    << ": variable " << at << " of " << x.size() << " (the last two: W, C), largest gradient "
                                    << scale;
    }
  }
  // mu 0 clears the pairs; a negative one is refused.
  const StitchPattern jersey(builtinPattern("jersey"));
  const LoopParameters loop;
  const double L = loopLength(loop);
  RepeatEnergy energy(coursePaths(jersey, loop), L, {std::vector<double>(1, 1.0)}, loop.yarnDiameter / L, 3);
  const Eigen::VectorXd x = energy.startVariables();
  energy.stickContacts(x, 0.01, 0.2, 1.0, 1.0, 0.01);
  EXPECT_GT(energy.frictionPairCount(), 0);
  energy.stickContacts(x, 0.01, 0.2, 1.0, 0.0, 0.01);
  EXPECT_EQ(energy.frictionPairCount(), 0);
  EXPECT_THROW(energy.stickContacts(x, 0.01, 0.2, 1.0, -1.0, 0.01), InvalidInputError);
  // Friction needs the anchor continuation's as-knitted state.
  PhysicalRelaxOptions options;
  options.friction = 1.0;
  EXPECT_THROW((void)relaxPhysical(jersey, loop, loop.yarnDiameter, std::nullopt, options), InvalidInputError);
}

// The take-down load (RepeatEnergy::takeDown): its gradient against central differences on seeded
// random states of seed and single pique (several rows and wales), the energy -F·n·rows·C exactly
// (F per wale, n wales), so that it pulls on the course spacing alone; and a relaxPhysical with it
// but without the anchor continuation, or with a negative or non-finite load, is refused.
TEST(Mechanics, TakeDownGradientMatchesFiniteDifferences) {
  const std::uint32_t seed = test::testSeed(47);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> force(1.0, 1000.0);
  for (const char* name : {"seed", "single-pique"}) {
    const StitchPattern pattern(builtinPattern(name));
    const LoopParameters loop;
    const auto start = coursePaths(pattern, loop);
    const double L = loopLength(loop);
    RepeatEnergy energy(start, L, unitTargets(start), loop.yarnDiameter / L, 3);
    std::normal_distribution<double> noise(0.0, 0.01);
    Eigen::VectorXd x = energy.startVariables();
    x[x.size() - 1] = loop.courseSpacing / L;
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += noise(rng);
    const double F = force(rng);
    std::ostringstream what;
    what << "seed " << seed << ", " << name << ", F " << F;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    const double e = energy.takeDown(x, g, F);
    const double C = x[x.size() - 1];
    EXPECT_NEAR(e, -F * pattern.columns() * pattern.rows() * C, 1e-12 * F) << what.str();
    const auto [worst, at] = worstFiniteDifference(
        [&](const Eigen::VectorXd& y, Eigen::VectorXd& out) { return energy.takeDown(y, out, F); }, x, g, 1e-6);
    EXPECT_LT(worst, 1e-6 * F) << what.str() << ": variable " << at << " of " << x.size() << " (the last two: W, C)";
    // Only the course spacing is pulled: the width and the yarns feel nothing of it.
    EXPECT_EQ(g.head(x.size() - 1).cwiseAbs().maxCoeff(), 0.0) << what.str();
    EXPECT_LT(g[x.size() - 1], 0.0) << what.str() << ": the load lengthens the wales";
  }
  const StitchPattern jersey(builtinPattern("jersey"));
  const LoopParameters loop;
  PhysicalRelaxOptions options;
  options.takeDown = 10.0;
  EXPECT_THROW((void)relaxPhysical(jersey, loop, loop.yarnDiameter, std::nullopt, options), InvalidInputError);
  options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0;
  for (const double bad : {-1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    options.takeDown = bad;
    EXPECT_THROW((void)relaxPhysical(jersey, loop, loop.yarnDiameter, std::nullopt, options), InvalidInputError) << bad;
  }
}

// What the take-down load does (PhysicalRelaxOptions::takeDown) on jersey with friction, against
// the same relaxation without it: the first, anchored stage is the loaded one, its width held at
// the start's (the needle pitch) and its wales pulled longer; the friction is set there, with the
// larger normal forces of contacts pressed by the load; from the next stage the load is off and
// the width free, and the relaxation ends stationary with no anchor left.
TEST(Mechanics, TakeDownPressesTheContactsOfTheAnchoredStage) {
  const std::uint32_t seed = test::testSeed(59);
  std::mt19937 rng(seed);
  const double F = std::uniform_real_distribution<double>(100.0, 1000.0)(rng);
  const double mu = std::uniform_real_distribution<double>(0.2, 0.5)(rng);
  std::ostringstream what;
  what << "seed " << seed << ", jersey, F " << F << ", mu " << mu;
  const StitchPattern jersey(builtinPattern("jersey"));
  const LoopParameters loop;
  PhysicalRelaxOptions options;
  options.anchor = 1.0, options.anchorRelease = 1.0 / 16.0, options.anchorReleaseFloor = 1e-3;
  options.friction = mu;
  const PhysicalRelaxation free = relaxPhysical(jersey, loop, loop.yarnDiameter, std::nullopt, options);
  options.takeDown = F;
  const PhysicalRelaxation r = relaxPhysical(jersey, loop, loop.yarnDiameter, std::nullopt, options);
  EXPECT_EQ(r.takeDown, F) << what.str();
  ASSERT_GE(r.anchorStages.size(), 2u) << what.str();
  ASSERT_FALSE(free.anchorStages.empty()) << what.str();
  const AnchorStage& loaded = r.anchorStages.front();
  EXPECT_EQ(loaded.takeDown, F) << what.str();
  EXPECT_EQ(loaded.anchor, 1.0) << what.str();
  EXPECT_TRUE(loaded.stationary) << what.str();
  EXPECT_NEAR(loaded.repeatWidth, loop.loopWidth, 1e-12) << what.str() << ": the width held at the needle pitch";
  EXPECT_GT(loaded.courseSpacing, free.anchorStages.front().courseSpacing) << what.str() << ": the wales pulled longer";
  EXPECT_GT(r.frictionPairs, 0) << what.str();
  EXPECT_GT(r.frictionForce, free.frictionForce) << what.str() << ": the contacts pressed harder";
  for (size_t k = 1; k < r.anchorStages.size(); ++k)
    EXPECT_EQ(r.anchorStages[k].takeDown, 0.0) << what.str() << ", stage " << k << ": the load removed";
  EXPECT_TRUE(r.converged) << what.str();
  EXPECT_EQ(r.anchor, 0.0) << what.str();
  EXPECT_GE(r.clearance, loop.yarnDiameter * (1.0 - 1e-3)) << what.str();
  EXPECT_LT(r.maxStretch, 5e-3) << what.str();
  EXPECT_NE(r.repeatWidth, loop.loopWidth) << what.str() << ": the width free once the load is off";
  const auto json = physicalRelaxationToJson(r);
  EXPECT_EQ(json.at("take_down"), F) << what.str();
  EXPECT_EQ(json.at("anchor_stages").front().at("take_down"), F) << what.str();
  EXPECT_FALSE(json.at("anchor_stages").back().contains("take_down")) << what.str();
  EXPECT_FALSE(physicalRelaxationToJson(free).contains("take_down")) << what.str();
}

// The variables of the start are the geometry stage's control points: the energy's paths at the
// start are the start curves, and a pair inside the floor is infinite energy.
TEST(Mechanics, StartVariablesReproduceTheGeometry) {
  const StitchPattern pattern(builtinPattern("rib-2x2"));
  const LoopParameters loop;
  const auto start = coursePaths(pattern, loop);
  const RepeatEnergy energy(start, 1.0, {std::vector<double>(4, 2.8)}, loop.yarnDiameter, 4);
  const Eigen::VectorXd x = energy.startVariables();
  const auto again = energy.paths(x, 1.0);
  for (double u = 0.0; u < 1.0; u += 0.013)
    EXPECT_LT((again[0][0].curve.point(u) - start[0][0].curve.point(u)).norm(), 1e-12) << u;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  const double closest = energy.sampledClearance(x, 1.0);
  EXPECT_TRUE(std::isinf(energy.contact(x, g, closest * 1.01, closest * 2.0, 1.0)));
  EXPECT_TRUE(std::isfinite(energy.contact(x, g, closest * 0.99, closest * 2.0, 1.0)));
}

struct JerseyCase {
  double stitchLength = 2.8;
  double ratio = 0.05;  // d / L
};

// Jersey over a seeded range of d/L: converged, clear of d (measured independently by the
// analysis), each loop within 0.5 % of L, the crossing order of loop (0, 0) with its neighbours
// kept (yarnCrossings, the geometric relaxation's check), W and C from the relaxation.
TEST(Mechanics, JerseyRelaxesOverARangeOfYarns) {
  const std::uint32_t seed = test::testSeed(37);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> length(2.4, 3.4), ratio(0.035, 0.07);
  // 0.0725: the tightest that relaxes, where 4 samples a span fail and 8 are taken.
  std::vector<JerseyCase> cases = {{2.8, 0.035}, {2.8, 0.07}, {2.8, 0.0725}};
  for (int k = 0; k < 4; ++k) cases.push_back({length(rng), ratio(rng)});
  for (const JerseyCase& c : cases) {
    FabricSpec spec;
    spec.stitchLength = c.stitchLength;
    spec.loop.yarnDiameter = c.ratio * c.stitchLength;
    spec.explicitKeys.insert("yarn_diameter");
    spec = resolveFabricSpec(spec);
    const Fabric plain(spec);
    spec.relax = true;
    spec.relaxMode = RelaxMode::Physical;
    std::ostringstream what;
    what << "seed " << seed << ", L " << c.stitchLength << " d/L " << c.ratio << " (d " << spec.loop.yarnDiameter << ")";
    const Fabric fabric(spec);
    ASSERT_TRUE(fabric.physicalRelaxation()) << what.str();
    const PhysicalRelaxation& r = *fabric.physicalRelaxation();
    EXPECT_TRUE(r.converged) << what.str();
    const FabricAnalysis a = analyzeFabric(fabric);
    const double d = spec.loop.yarnDiameter;
    EXPECT_GE(a.clearance.distance, d * (1.0 - 1e-3)) << what.str();
    EXPECT_NEAR(a.loopLengthMm, c.stitchLength, 0.005 * c.stitchLength) << what.str();
    EXPECT_LT(r.maxStretch, 0.005) << what.str();
    EXPECT_DOUBLE_EQ(fabric.loop().loopWidth, r.repeatWidth) << what.str();
    EXPECT_DOUBLE_EQ(fabric.loop().courseSpacing, r.courseSpacing) << what.str();
    EXPECT_NEAR(a.walesPerCm, 10.0 / r.repeatWidth, 1e-12) << what.str();
    const auto before = yarnCrossings(plain.centerline(), plain.loop().courseSpacing);
    const auto after = yarnCrossings(fabric.centerline(), fabric.loop().courseSpacing);
    EXPECT_TRUE(sameCrossingOrder(before, after))
        << what.str() << ": " << before.size() << " crossings before, " << after.size() << " after";
  }
}

// The relaxed repeat is periodic and C² like the geometry stage's: C(u + 1) = C(u) + drift with
// the relaxed repeat width, equal one-sided derivatives at every knot, data points on the curve,
// and the courses tile with the relaxed course spacing.
TEST(Mechanics, RelaxedRepeatIsPeriodicAndSmooth) {
  const StitchPattern pattern(builtinPattern("rib-1x1"));
  const LoopParameters loop;
  const PhysicalRelaxation r = relaxPhysical(pattern, loop, loop.yarnDiameter);
  ASSERT_EQ(r.paths.size(), 1u);
  const CoursePath& path = r.paths[0][0];
  EXPECT_NEAR(path.curve.drift().x(), r.repeatWidth, 1e-12);
  EXPECT_EQ(path.curve.drift().y(), 0.0);
  EXPECT_EQ(path.curve.drift().z(), 0.0);
  for (double u = -1.5; u < 1.5; u += 0.0371)
    EXPECT_LT((path.curve.point(u + 1.0) - path.curve.point(u) - path.curve.drift()).norm(), 1e-12) << u;
  const double scale = path.curve.derivatives(0.3, 2)[2].norm();
  for (long k = 0; k < path.curve.periodSize(); ++k) {
    const double t = path.curve.knot(k);
    const auto left = path.curve.derivatives(t, 2, KnotSide::Left);
    const auto right = path.curve.derivatives(t, 2, KnotSide::Right);
    for (int o = 0; o <= 2; ++o)
      EXPECT_LT((left[static_cast<size_t>(o)] - right[static_cast<size_t>(o)]).norm(), 1e-8 * scale)
          << "knot " << k << " derivative " << o;
  }
  for (size_t k = 0; k < path.dataPoints.size(); ++k)
    EXPECT_LT((path.curve.point(path.parameters[k]) - path.dataPoints[k]).norm(), 1e-12) << k;
  // P0 of the first cell stays at the origin (a translation of the whole fabric costs nothing).
  EXPECT_LT(path.dataPoints[0].norm(), 1e-12);
  // Rib draws in: narrower than the jersey of the same yarn and loop, counting every wale.
  const PhysicalRelaxation jersey = relaxPhysical(StitchPattern(builtinPattern("jersey")), loop, loop.yarnDiameter);
  EXPECT_LT(r.repeatWidth / pattern.columns(), 0.8 * jersey.repeatWidth);
}

// The built-in patterns that relax today, at the default yarn, through Fabric; the others fail
// loudly (NumericalError with how far it got), never with a silent bad shape.
TEST(Mechanics, BuiltinPatternsRelaxOrFailLoudly) {
  std::map<std::string, double> widths, spacings;
  for (const char* name : {"jersey", "reverse-jersey", "rib-1x1", "rib-2x2", "garter"}) {
    FabricSpec spec;
    spec.pattern = builtinPattern(name);
    spec.patternName = name;
    spec.relax = true;  // clear: on a pattern it is the physical relaxation
    spec.relaxMode = std::string(name) == "jersey" ? RelaxMode::Physical : RelaxMode::Clear;
    const Fabric fabric(spec);
    ASSERT_TRUE(fabric.physicalRelaxation()) << name;
    const FabricAnalysis a = analyzeFabric(fabric);
    EXPECT_GE(a.clearance.distance, spec.loop.yarnDiameter * (1.0 - 1e-3)) << name;
    EXPECT_LT(fabric.physicalRelaxation()->maxStretch, 0.005) << name;
    // A copy of the spec (the renderer's tiles) reuses the relaxation.
    const Fabric copy(fabric.spec());
    EXPECT_EQ(copy.physicalRelaxation()->seconds, fabric.physicalRelaxation()->seconds) << name;
    EXPECT_EQ(copy.loop().loopWidth, fabric.loop().loopWidth) << name;
    widths[name] = fabric.loop().loopWidth;
    spacings[name] = fabric.loop().courseSpacing;
  }
  // The literature's directions: a 1×1 rib draws in across (about half the jersey's width per
  // wale), a garter along its length (more courses per cm than jersey).
  EXPECT_LT(widths["rib-1x1"], 0.7 * widths["jersey"]);
  EXPECT_LT(spacings["garter"], 0.9 * spacings["jersey"]);
  // Single pique without the anchor continuation fails loudly. With it, as Fabric runs it, it
  // converges folded (tests/test_mechanics_patterns.cpp, FoldedRelax); cross miss converges flat:
  // AnchorContinuationLowersTheAnchorToNone below and tests/test_mechanics_patterns.cpp.
  PhysicalRelaxOptions quick;
  quick.maxIterations = 300;
  for (const char* name : {"single-pique"}) {
    const LoopParameters loop;
    try {
      (void)relaxPhysical(StitchPattern(builtinPattern(name)), loop, loop.yarnDiameter, std::nullopt, quick);
      ADD_FAILURE() << name << " relaxed: move it to the list above";
    } catch (const NumericalError& e) {
      EXPECT_NE(std::string(e.what()).find("gradient norm"), std::string::npos) << name << ": " << e.what();
    }
  }
}

// The anchor continuation (PhysicalRelaxOptions::anchorRelease) on a seeded yarn and loop of
// cross miss: every stage is recorded, the anchor falls geometrically from options.anchor to 0,
// each recorded stage is stationary, and the last is the reported state: no anchor, converged,
// clear of d and every cell within 0.5 % of its length. A factor of 1 (no release) is refused.
TEST(Mechanics, AnchorContinuationLowersTheAnchorToNone) {
  const std::uint32_t seed = test::testSeed(41);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> diameter(0.15, 0.17);
  const StitchPattern pattern(builtinPattern("cross-miss"));
  const LoopParameters loop;
  const double d = diameter(rng);
  PhysicalRelaxOptions options;
  options.anchor = 1.0;
  options.anchorRelease = 1.0 / 16.0;
  options.anchorReleaseFloor = 1e-3;
  std::ostringstream what;
  what << "seed " << seed << ", cross-miss, d " << d;
  const PhysicalRelaxation r = relaxPhysical(pattern, loop, d, std::nullopt, options);
  ASSERT_GE(r.anchorStages.size(), 2u) << what.str();
  EXPECT_EQ(r.anchorStages.front().anchor, 1.0) << what.str();
  for (size_t k = 0; k < r.anchorStages.size(); ++k) {
    const AnchorStage& a = r.anchorStages[k];
    EXPECT_TRUE(a.stationary) << what.str() << ", stage " << k << " at anchor " << a.anchor;
    EXPECT_GE(a.clearance, d * (1.0 - 1e-3)) << what.str() << ", stage " << k;
    if (k > 0) {
      const double before = r.anchorStages[k - 1].anchor;
      EXPECT_TRUE(a.anchor == 0.0 || std::abs(a.anchor - before / 16.0) < 1e-12 * before)
          << what.str() << ", stage " << k << ": anchor " << a.anchor << " after " << before;
    }
  }
  EXPECT_EQ(r.anchorStages.back().anchor, 0.0) << what.str();
  EXPECT_EQ(r.anchor, 0.0) << what.str();
  EXPECT_TRUE(r.converged) << what.str();
  EXPECT_LE(r.gradientNorm, r.gradientTolerance) << what.str();
  EXPECT_GE(r.clearance, d * (1.0 - 1e-3)) << what.str();
  EXPECT_LT(r.maxStretch, 5e-3) << what.str();
  EXPECT_DOUBLE_EQ(r.anchorStages.back().repeatWidth, r.repeatWidth) << what.str();
  EXPECT_DOUBLE_EQ(r.anchorStages.back().courseSpacing, r.courseSpacing) << what.str();
  const auto json = physicalRelaxationToJson(r);
  ASSERT_TRUE(json.contains("anchor_stages")) << what.str();
  EXPECT_EQ(json.at("anchor_stages").size(), r.anchorStages.size()) << what.str();
  options.anchorRelease = 1.0;
  EXPECT_THROW((void)relaxPhysical(pattern, loop, d, std::nullopt, options), InvalidInputError);
}

// PhysicalRelaxOptions::threads: an evaluation on two threads is the one-thread evaluation to
// the bit. Every term and their sum (in the objective's order, one gradient) on seeded random
// states of repeats large enough to be split (cross miss's 2 × 4, a 4 × 4 rib, seed's 2 × 2 with
// friction pairs), each state evaluated twice and after another (the samples' cache); then whole
// relaxations of jersey, rib-1x1, garter and cross miss (its anchor continuation, as Fabric runs
// it) with 1 and 2 threads: every output coordinate, W, C, the energies and the iteration count.
TEST(Mechanics, TwoThreadsGiveTheSameBits) {
  const std::uint32_t seed = test::testSeed(53);
  std::mt19937 rng(seed);
  const LoopParameters loop;
  const double L = loopLength(loop);
  const std::vector<std::pair<std::string, StitchChart>> repeats{
      {"cross-miss", builtinPattern("cross-miss")},
      {"rib 4x4", chartFromRows({"KKPP", "KKPP", "KKPP", "KKPP"})},
      {"seed", builtinPattern("seed")}};
  for (const auto& [name, chart] : repeats) {
    const StitchPattern pattern(chart);
    const auto start = coursePaths(pattern, loop);
    RepeatEnergy one(start, L, unitTargets(start), loop.yarnDiameter / L, 4);
    RepeatEnergy two(start, L, unitTargets(start), loop.yarnDiameter / L, 4);
    two.setThreads(2);
    std::normal_distribution<double> noise(0.0, 0.003);
    std::vector<Eigen::VectorXd> states;
    for (int trial = 0; trial < 2; ++trial) {
      Eigen::VectorXd x = one.startVariables();
      x[x.size() - 1] = loop.courseSpacing / L;
      for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += noise(rng);
      states.push_back(x);
    }
    Eigen::VectorXd multipliers(one.cellCount());
    for (Eigen::Index i = 0; i < multipliers.size(); ++i) multipliers[i] = noise(rng) * 100.0;
    const double floor = 0.5 * one.sampledClearance(states[0], 0.2);
    const double activation = 2.5 * loop.yarnDiameter / L;
    for (RepeatEnergy* e : {&one, &two}) e->stickContacts(states[0], floor, activation, 0.7, 0.4, 0.01);
    ASSERT_GT(one.frictionPairCount(), 0) << name;
    const Eigen::VectorXd reference = one.startVariables();
    // The objective's sum: contact, bending, length, crossing sides, anchor, friction.
    const auto total = [&](const RepeatEnergy& e, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
      g.setZero(x.size());
      double sum = e.contact(x, g, floor, activation, 0.7);
      sum += e.bending(x, g);
      sum += e.length(x, g, multipliers, 37.0);
      sum += e.side(x, g, 6.0 * activation, 5.0);
      sum += e.anchor(x, g, reference, 3.0);
      sum += e.friction(x, g);
      return sum;
    };
    const auto same = [&](const Eigen::VectorXd& ga, const Eigen::VectorXd& gb, const std::string& what) {
      ASSERT_EQ(ga.size(), gb.size()) << what;
      for (Eigen::Index i = 0; i < ga.size(); ++i) {
        ASSERT_EQ(ga[i], gb[i]) << what << ", variable " << i << " of " << ga.size();
      }
    };
    for (int pass = 0; pass < 2; ++pass)
      for (size_t k = 0; k < states.size(); ++k) {
        std::ostringstream what;
        what << "seed " << seed << ", " << name << ", state " << k << ", pass " << pass;
        Eigen::VectorXd ga, gb;
        EXPECT_EQ(total(one, states[k], ga), total(two, states[k], gb)) << what.str();
        ASSERT_GT(ga.cwiseAbs().maxCoeff(), 0.0) << what.str();
        same(ga, gb, what.str() + ", the sum");
        for (int which = 0; which < 5; ++which) {
          // Each term alone, two threads against a fresh one-thread energy at this state.
          const RepeatEnergy fresh(start, L, unitTargets(start), loop.yarnDiameter / L, 4);
          EXPECT_EQ(term(fresh, which, states[k], ga, multipliers, floor, activation),
                    term(two, which, states[k], gb, multipliers, floor, activation))
              << what.str() << ", term " << which;
          same(ga, gb, what.str() + ", term " + std::to_string(which));
        }
      }
  }
  PhysicalRelaxOptions plain, continuation;
  continuation.anchor = 1.0;  // what Fabric gives --relax=physical on a chart with misses
  continuation.anchorRelease = 1.0 / 16.0;
  continuation.anchorReleaseFloor = 1e-3;
  continuation.maxIterations = 200000;
  for (const char* name : {"jersey", "rib-1x1", "garter", "cross-miss"}) {
    const StitchPattern pattern(builtinPattern(name));
    PhysicalRelaxOptions options = std::string(name) == "cross-miss" ? continuation : plain;
    options.threads = 1;
    const PhysicalRelaxation a = relaxPhysical(pattern, loop, loop.yarnDiameter, std::nullopt, options);
    options.threads = 2;
    const PhysicalRelaxation b = relaxPhysical(pattern, loop, loop.yarnDiameter, std::nullopt, options);
    EXPECT_EQ(a.threads, 1) << name;
    EXPECT_EQ(b.threads, 2) << name << ": the option did not reach the energy";
    test::expectSameRelaxation(a, b, name);
  }
}

TEST(Mechanics, ShortStitchLengthIsRefused) {
  const LoopParameters loop;
  const double shortest = shortestStitchLength(loop.yarnDiameter);
  EXPECT_NEAR(shortest, (2.0 * std::numbers::pi + 5.0) * loop.yarnDiameter, 1e-15);
  EXPECT_EQ(test::fieldOf([&] {
              (void)relaxPhysical(StitchPattern(builtinPattern("jersey")), loop, loop.yarnDiameter,
                                  0.9 * shortest);
            }),
            "stitch_length");
  // Jersey jams before that: below kJerseyJamRatio·d, on either face, named with the shortest.
  EXPECT_NEAR(jammedJerseyStitchLength(0.21), kJerseyJamRatio * 0.21, 1e-15);
  for (const char* name : {"jersey", "reverse-jersey"}) {
    try {
      (void)relaxPhysical(StitchPattern(builtinPattern(name)), loop, 0.21, 2.8);
      ADD_FAILURE() << name << " at d/L 0.075 was not refused";
    } catch (const InvalidParameterError& e) {
      EXPECT_EQ(e.field(), "stitch_length") << name;
      EXPECT_NE(std::string(e.what()).find("2.8875"), std::string::npos) << name << ": " << e.what();
    }
  }
}

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

std::string describe(const test::ProcessResult& r) {
  return "exit " + std::to_string(r.exitCode) + "\nstdout: " + r.out.substr(0, 400) +
         "\nstderr: " + r.err.substr(0, 400);
}

TEST(MechanicsCli, BadInputIsExit2NamingTheField) {
  struct Case {
    std::string args, field, mention;
  };
  const std::vector<Case> cases = {
      {"analyze --relax bogus", "relax", "physical"},
      {"analyze --relax=sideways", "relax", "clear"},
      {"analyze --boundary periodic", "boundary", "--relax=physical"},
      {"analyze --relax --boundary periodic", "boundary", "--relax=physical"},
      {"analyze --relax=physical --boundary free -m 1 -n 8", "courses", "2 × 2 to 4096"},
      {"analyze --relax=physical --boundary free -m 80 -n 80", "courses", "got 80 × 80"},
      {"analyze --relax=physical --boundary open", "boundary", "periodic or free"},
      {"analyze --relax=physical -L 1.5 -d 0.16", "stitch_length", "1.80531"},
      {"analyze --relax=physical -L 2.8 -d 0.21", "stitch_length", "jams below 2.8875 mm"},
  };
  for (const Case& c : cases) {
    const auto r = knitsim(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << describe(r);
    EXPECT_NE(r.err.find("error: " + c.field + ":"), std::string::npos) << c.args << "\n" << describe(r);
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << c.args << "\n" << describe(r);
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

TEST(MechanicsCli, AnalyzeReportsThePhysicalRelaxation) {
  const auto r = knitsim("analyze --json --relax=physical");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  const auto j = nlohmann::json::parse(r.out);
  const auto& x = j.at("relaxation");
  for (const char* key : {"bending_energy", "contact_energy", "length_energy", "gradient_norm",
                          "iterations", "seconds", "converged", "loop_width_mm", "course_spacing_mm",
                          "wales_per_cm", "courses_per_cm", "clearance_mm", "max_stretch"})
    EXPECT_TRUE(x.contains(key)) << key;
  EXPECT_TRUE(x.at("converged").get<bool>());
  EXPECT_DOUBLE_EQ(x.at("loop_width_mm").get<double>(), j.at("loop_width_mm").get<double>());
  EXPECT_DOUBLE_EQ(x.at("wales_per_cm").get<double>(), j.at("wales_per_cm").get<double>());
  EXPECT_NE(x.at("loop_width_mm").get<double>(), 0.74);  // the default W, before relaxation
  // The same from a spec file's "relax": "physical", and every spelling of the CLI option.
  const auto spec = std::filesystem::temp_directory_path() /
                    ("knitsim_mechanics_" + std::to_string(::getpid()) + ".json");
  { std::ofstream(spec) << R"({"relax": "physical"})"; }
  for (const std::string& args : {"--spec '" + spec.string() + "'", std::string("--relax physical")}) {
    const auto again = knitsim("analyze --json " + args);
    ASSERT_EQ(again.exitCode, 0) << args << "\n" << describe(again);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(again.out).at("loop_width_mm").get<double>(),
                     j.at("loop_width_mm").get<double>()) << args;
  }
  std::filesystem::remove(spec);
  const auto bare = knitsim("analyze --json --relax -m 2 -n 2");
  ASSERT_EQ(bare.exitCode, 0) << describe(bare);
  EXPECT_EQ(nlohmann::json::parse(bare.out).at("relaxation").at("max_displacement_mm").is_number(), true);
}

}  // namespace
}  // namespace knitsim
