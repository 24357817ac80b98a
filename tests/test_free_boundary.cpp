// The free-edge fabric's energy (knitsim/mechanics/free_boundary.hpp): its gradient against
// finite differences, the tiled start being the relaxed repeat (every cell's length the repeat's,
// the interior at rest where only the edges have forces), the same energy on one thread or two,
// and the sizes relaxFree refuses.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "knitsim/errors.hpp"
#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/stitch/chart.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

using Eigen::VectorXd;

// The relaxed repeat of a built-in pattern at the default loop, once per pattern.
const PhysicalRelaxation& repeatOf(const std::string& name) {
  static std::map<std::string, PhysicalRelaxation> done;
  auto it = done.find(name);
  if (it == done.end()) {
    const LoopParameters loop;
    it = done.emplace(name, relaxPhysical(StitchPattern(builtinPattern(name)), loop, loop.yarnDiameter)).first;
  }
  return it->second;
}

TEST(FreeBoundary, GradientMatchesFiniteDifferences) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxes a repeat: the optimised build only";
  const LoopParameters loop;
  const StitchPattern pattern(builtinPattern("rib-1x1"));
  mechanics::FreeFabricEnergy energy(pattern, loop, loop.yarnDiameter, repeatOf("rib-1x1"), 3, 4);
  // Off the start (where the interior's gradient is nearly zero), by less than the contact's gap.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  VectorXd x = energy.startVariables();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 5e-6 * jitter(rng);
  VectorXd g;
  const double e = energy.evaluate(x, g);
  ASSERT_TRUE(std::isfinite(e));
  for (int trial = 0; trial < 4; ++trial) {
    VectorXd v(x.size());
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = jitter(rng);
    v.normalize();
    const double h = 1e-7;
    VectorXd scratch;
    const double ep = energy.evaluate(x + h * v, scratch), em = energy.evaluate(x - h * v, scratch);
    const double numeric = (ep - em) / (2.0 * h), analytic = g.dot(v);
    EXPECT_NEAR(numeric, analytic, 1e-4 * (1.0 + std::abs(analytic)))
        << "direction " << trial;
  }
}

TEST(FreeBoundary, TiledStartIsTheRelaxedRepeat) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxes a repeat: the optimised build only";
  const LoopParameters loop;
  const PhysicalRelaxation& rep = repeatOf("jersey");
  const int m = 6, n = 6;
  mechanics::FreeFabricEnergy energy(StitchPattern(builtinPattern("jersey")), loop, loop.yarnDiameter, rep, m, n);
  ASSERT_EQ(energy.yarnCount(), m);
  ASSERT_EQ(energy.controlsPerYarn(), 16 * n + 3);
  const VectorXd x = energy.startVariables();
  // Every cell holds what the repeat's one cell holds.
  const VectorXd stretch = energy.stretch(x);
  ASSERT_EQ(stretch.size(), m * n);
  for (Eigen::Index c = 0; c < stretch.size(); ++c) EXPECT_NEAR(stretch[c], stretch[0], 1e-9) << "cell " << c;
  EXPECT_NEAR(std::abs(stretch[0]), rep.maxStretch, 1e-6);
  // The interior is at rest: the control points two courses from the top and bottom (a course
  // touches the courses two above and below it) and two loops from the sides feel a force far
  // below the edges' (which lost their neighbours).
  VectorXd g;
  ASSERT_TRUE(std::isfinite(energy.evaluate(x, g)));
  const int controls = energy.controlsPerYarn();
  double inner = 0.0, outer = 0.0;
  int innerCount = 0, outerCount = 0;
  for (int y = 0; y < m; ++y)
    for (int k = 0; k < controls; ++k) {
      const double f = g.segment<3>(3 * (y * controls + k)).norm();
      const bool middle = y >= 2 && y + 2 < m && k >= 2 * 16 + 3 && k < controls - 2 * 16 - 3;
      if (middle) inner = std::max(inner, f), ++innerCount;
      else outer = std::max(outer, f), ++outerCount;
    }
  ASSERT_GT(innerCount, 0);
  EXPECT_LT(inner, 1e-3 * outer) << "largest interior force " << inner << ", at the edges " << outer;
}

TEST(FreeBoundary, OneThreadOrTwoGiveTheSameEnergy) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxes a repeat: the optimised build only";
  const LoopParameters loop;
  mechanics::FreeFabricEnergy energy(StitchPattern(builtinPattern("jersey")), loop, loop.yarnDiameter,
                                     repeatOf("jersey"), 3, 3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  VectorXd x = energy.startVariables();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 1e-5 * jitter(rng);
  VectorXd g1, g2;
  energy.setThreads(1);
  const double e1 = energy.evaluate(x, g1);
  energy.setThreads(2);
  const double e2 = energy.evaluate(x, g2);
  EXPECT_EQ(e1, e2);
  EXPECT_EQ((g1 - g2).cwiseAbs().maxCoeff(), 0.0);
}

TEST(FreeBoundary, RefusesFabricsOutsideItsSizes) {
  const LoopParameters loop;
  const StitchPattern jersey(builtinPattern("jersey"));
  EXPECT_THROW((void)relaxFree(jersey, loop, loop.yarnDiameter, std::nullopt, 1, 8), InvalidParameterError);
  EXPECT_THROW((void)relaxFree(jersey, loop, loop.yarnDiameter, std::nullopt, 8, 1), InvalidParameterError);
  EXPECT_THROW((void)relaxFree(jersey, loop, loop.yarnDiameter, std::nullopt, 100, 100), InvalidParameterError);
}

}  // namespace
}  // namespace knitsim
