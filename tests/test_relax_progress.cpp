// The relaxation's progress reports: who hears them (the innermost ScopedRelaxProgress of the
// thread), what they say (stages in order, the radius growing to d, the final stage last), and
// what the CLI makes of them (-v lines on stderr; a line redrawn on a terminal; nothing on a pipe).

#include <gtest/gtest.h>

#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/mechanics/relax_progress.hpp"
#include "knitsim/stitch/chart.hpp"
#include "process.hpp"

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
  const std::regex line(R"(knitsim: relax physical: stage (\d+)( \(final\))?, radius ([0-9.]+) of d, (\d+)/(\d+) iterations, energy \S+, gradient \S+ \(tolerance \S+\), stretch \S+, [0-9.]+ s)");
  int lines = 0;
  bool final = false;
  std::string::size_type at = 0;
  while (at < loud.err.size()) {
    const auto end = loud.err.find('\n', at);
    const std::string text = loud.err.substr(at, end - at);
    std::smatch m;
    EXPECT_TRUE(std::regex_match(text, m, line)) << "line: " << text;
    if (!m.empty()) {
      ++lines;
      final = final || m[2].matched;
    }
    if (end == std::string::npos) break;
    at = end + 1;
  }
  EXPECT_GT(lines, 1) << loud.err;
  EXPECT_TRUE(final) << loud.err;
}

TEST(RelaxProgressCli, ATerminalGetsALineOnceTheRelaxationTakesASecond) {
  // script(1) gives the command a pseudo-terminal; -v says how long the relaxation took.
  const auto r = test::runCommand("script -qec \"" + exe() +
                                  " analyze --pattern garter --relax=physical -v -o /dev/null\" /dev/null");
  if (r.exitCode == 127 || r.out.find("relax physical") == std::string::npos)
    GTEST_SKIP() << "script(1) is not there to give a terminal: " << r.err;
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  const std::regex seconds(R"(, ([0-9.]+) s\r?\n)");
  double longest = 0.0;
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), seconds); it != std::sregex_iterator(); ++it)
    longest = std::max(longest, std::stod((*it)[1]));
  if (longest > 1.5)
    EXPECT_NE(r.out.find("\rrelaxing (physical): stage "), std::string::npos) << r.out;
  else
    GTEST_SKIP() << "the relaxation took " << longest << " s: too quick for the terminal line";
}

}  // namespace
}  // namespace knitsim
