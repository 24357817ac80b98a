// The relaxation's progress reports: who hears them (the innermost ScopedRelaxProgress of the
// thread), what they say (stages in order, the radius growing to d, the final stage last), and
// what the CLI makes of them (-v lines on stderr; a line redrawn on a terminal; nothing on a pipe).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/mechanics/relax_progress.hpp"
#include "knitsim/stitch/chart.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

FabricSpec physicalSpec(const std::string& pattern) {
  FabricSpec spec;
  spec.pattern = builtinPattern(pattern);
  spec.patternName = pattern;
  spec.courses = spec.wales = 4;
  spec.relax = true;
  spec.relaxMode = RelaxMode::Physical;
  return spec;
}

TEST(RelaxProgress, StagesArriveInOrderAndEndAtTheYarnDiameter) {
  std::vector<RelaxProgress> seen;
  {
    const ScopedRelaxProgress scope([&](const RelaxProgress& p) { seen.push_back(p); });
    const Fabric fabric(physicalSpec("rib-1x1"));
    ASSERT_TRUE(fabric.physicalRelaxation());
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back().iterations, fabric.physicalRelaxation()->iterations);
  }
  for (size_t k = 0; k < seen.size(); ++k) {
    const RelaxProgress& p = seen[k];
    EXPECT_EQ(p.method, "physical");
    EXPECT_GT(p.radiusFraction, 0.0) << "report " << k;
    EXPECT_LE(p.radiusFraction, 1.0 + 1e-9) << "report " << k;
    EXPECT_GT(p.gradientTolerance, 0.0) << "report " << k;
    EXPECT_TRUE(std::isfinite(p.energy)) << "report " << k;
    EXPECT_GT(p.maxIterations, 0) << "report " << k;
    if (k == 0) continue;
    const RelaxProgress& q = seen[k - 1];
    EXPECT_GE(p.stage, q.stage) << "report " << k;
    EXPECT_GE(p.iterations, q.iterations) << "report " << k;
    EXPECT_GE(p.seconds, q.seconds) << "report " << k;
    EXPECT_GE(p.radiusFraction, q.radiusFraction * (1.0 - 1e-12)) << "report " << k;
    EXPECT_FALSE(q.finalStage && !p.finalStage) << "report " << k << ": the final stage is last";
  }
  EXPECT_TRUE(seen.back().finalStage);
  EXPECT_NEAR(seen.back().radiusFraction, 1.0, 2e-3);
}

TEST(RelaxProgress, TheInnermostScopeHearsAndOutsideAScopeNobodyDoes) {
  int outer = 0, inner = 0;
  {
    const ScopedRelaxProgress a([&](const RelaxProgress&) { ++outer; });
    {
      const ScopedRelaxProgress b([&](const RelaxProgress&) { ++inner; });
      (void)Fabric(physicalSpec("rib-1x1"));
    }
    EXPECT_GT(inner, 0);
    EXPECT_EQ(outer, 0);
    (void)Fabric(physicalSpec("rib-1x1"));
    EXPECT_GT(outer, 0);
  }
  const int before = outer + inner;
  (void)Fabric(physicalSpec("rib-1x1"));  // no scope: nothing is told, nothing breaks
  EXPECT_EQ(outer + inner, before);
}

TEST(RelaxProgress, AnExceptionFromTheCallbackStopsTheRelaxation) {
  struct Stop : std::runtime_error {
    Stop() : std::runtime_error("stopped by the caller") {}
  };
  int calls = 0;
  const ScopedRelaxProgress scope([&](const RelaxProgress&) {
    if (++calls == 2) throw Stop();
  });
  EXPECT_THROW((void)Fabric(physicalSpec("rib-1x1")), Stop);
  EXPECT_EQ(calls, 2);
}

std::string exe() { return KNITSIM_EXE; }

TEST(RelaxProgressCli, VerboseWritesARoundALineAndAPipeGetsNoProgressLine) {
  const auto quiet = test::runCommand(exe() + " analyze --pattern rib-1x1 --relax=physical -o /dev/null");
  ASSERT_EQ(quiet.exitCode, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "") << "stderr is a file here: no progress line";
  const auto loud = test::runCommand(exe() + " analyze --pattern rib-1x1 --relax=physical -v -o /dev/null");
  ASSERT_EQ(loud.exitCode, 0) << loud.err;
  // "knitsim: relax physical: stage S[ (final)], radius R of d, I/M iterations, energy E,
  // gradient G (tolerance T), stretch X, Y s", read field by field (std::regex trips GCC 12's
  // maybe-uninitialized warning in the sanitizer build).
  int lines = 0;
  bool final = false;
  std::istringstream err(loud.err);
  for (std::string text; std::getline(err, text);) {
    int stage = 0, iterations = 0, budget = 0, used = 0;
    double radius = 0.0, seconds = 0.0;
    char head[16] = {};
    const bool matched =
        std::sscanf(text.c_str(), "knitsim: relax physical: stage %d%n", &stage, &used) == 1 &&
        std::sscanf(text.c_str() + used, "%15[^r]radius %lf of d, %d/%d iterations,", head, &radius,
                    &iterations, &budget) == 4 &&
        text.find(", energy ") != std::string::npos && text.find(", gradient ") != std::string::npos &&
        text.find(" (tolerance ") != std::string::npos && text.find("), stretch ") != std::string::npos &&
        std::sscanf(text.c_str() + text.rfind(", ") + 2, "%lf s", &seconds) == 1 &&
        text.size() >= 2 && text.compare(text.size() - 2, 2, " s") == 0;
    EXPECT_TRUE(matched) << "line: " << text;
    if (!matched) continue;
    EXPECT_GT(stage, 0) << text;
    EXPECT_GT(radius, 0.0) << text;
    EXPECT_LE(iterations, budget) << text;
    ++lines;
    final = final || std::string(head).find("(final)") != std::string::npos;
  }
  EXPECT_GT(lines, 1) << loud.err;
  EXPECT_TRUE(final) << loud.err;
}

TEST(RelaxProgressCli, ATerminalGetsALineOnceTheRelaxationTakesASecond) {
  // script(1) gives the command a pseudo-terminal; -v says how long the relaxation took. Seed's
  // bare relax takes several seconds (minutes instrumented: the optimised build only).
  if (!test::kOptimizedBuild) GTEST_SKIP() << "seed's relaxation: in the optimised build only";
  const auto r = test::runCommand("script -qec \"" + exe() +
                                  " analyze --pattern seed --relax -v -o /dev/null\" /dev/null");
  if (r.exitCode == 127 || r.out.find("relax physical") == std::string::npos)
    GTEST_SKIP() << "script(1) is not there to give a terminal: " << r.err;
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  // The -v lines end in ", SECONDS s": the longest is how long the relaxation took.
  double longest = 0.0;
  for (std::string::size_type at = r.out.find("knitsim: relax physical:"); at != std::string::npos;
       at = r.out.find("knitsim: relax physical:", at + 1)) {
    const auto end = r.out.find_first_of("\r\n", at);
    const std::string text = r.out.substr(at, end - at);
    double seconds = 0.0;
    if (std::sscanf(text.c_str() + text.rfind(", ") + 2, "%lf s", &seconds) == 1)
      longest = std::max(longest, seconds);
  }
  if (longest > 1.5)
    EXPECT_NE(r.out.find("\rrelaxing (physical): stage "), std::string::npos) << r.out;
  else
    GTEST_SKIP() << "the relaxation took " << longest << " s: too quick for the terminal line";
}

}  // namespace
}  // namespace knitsim
