// Stitch structures: charts, the stitch pattern, and the geometry's conventions (docs/patterns.md)
// checked on every built-in pattern and on seeded random charts:
// - a knit's legs lie in front of (+z) the head of the loop it is pulled through, a purl's behind;
// - the loop above a tuck lies over both heads, on its face side;
// - a float lies behind every yarn it crosses in its cell;
// - every yarn is C² along its whole course, across cells of different types.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/geometry/loop_model.hpp"
#include "knitsim/spec/spec.hpp"
#include "knitsim/stitch/chart.hpp"
#include "knitsim/stitch/colorwork.hpp"
#include "crossings_check.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

using test::kOptimizedBuild;
using test::testSeed;

bool holds(StitchType t) { return t == StitchType::Tuck || t == StitchType::Miss; }

using test::Crossing;
using test::crossings;
using test::sampleStretch;
using test::Stretch;

std::string describe(const StitchChart& chart) {
  std::ostringstream s;
  s << "chart (top row first):\n" << chartToText(chart);
  return s.str();
}

using test::faceSlot;
using test::headRange;

// Checks the knit/purl/tuck conventions of every cell of the fabric; returns the number of
// head crossings checked.
int checkLoopConventions(const Fabric& f, const std::string& what) {
  int checked = 0;
  for (int i = 1; i < f.courses(); ++i) {
    for (int j = 1; j + 1 < f.wales(); ++j) {
      const StitchType type = f.stitch(i, j).type;
      if (holds(type)) continue;
      // The loops this one is pulled through: the first knit or purl below and the tucks between.
      std::vector<int> heads;
      int below = i - 1;
      while (below >= 0 && holds(f.stitch(below, j).type)) {
        if (f.stitch(below, j).type == StitchType::Tuck) heads.push_back(below);
        --below;
      }
      if (below < 0) continue;
      heads.push_back(below);
      const int slot = faceSlot(f, i, j);
      const Stretch upper = sampleStretch(f, i, slot, j, j + 1, 160);
      for (int h : heads) {
        const int hs = faceSlot(f, h, j);
        const auto range = headRange(f, h, hs, j);
        const Stretch head = sampleStretch(f, h, hs, range[0], range[1], 80);
        const auto xs = crossings(upper, head);
        EXPECT_GE(xs.size(), 2u) << what << ": the legs of (" << i << ", " << j
                                 << ") should cross the head of (" << h << ", " << j << ")";
        for (const Crossing& x : xs) {
          ++checked;
          const double gap = x.za - x.zb;
          if (type == StitchType::Knit)
            EXPECT_GT(gap, 0.0) << what << ": knit (" << i << ", " << j << ") at u " << x.ua
                                << " lies behind the head of (" << h << ", " << j << ")";
          else
            EXPECT_LT(gap, 0.0) << what << ": purl (" << i << ", " << j << ") at u " << x.ua
                                << " lies in front of the head of (" << h << ", " << j << ")";
        }
      }
    }
  }
  return checked;
}

// Floats lie behind every yarn they cross within their cell.
int checkFloatsBehind(const Fabric& f, const std::string& what) {
  int checked = 0;
  for (int i = 0; i < f.courses(); ++i) {
    for (int slot = 0; slot < f.courseYarnCount(i); ++slot) {
      const CoursePath& path = f.coursePath(i, slot);
      for (int j = 1; j + 1 < f.wales(); ++j) {
        if (path.cells[static_cast<size_t>(j % path.columns())] != StitchType::Miss) continue;
        // The float proper: in colourwork the course's yarns change places at the cell corners,
        // within the sixteenth of a cell next to them, where the one going back meets the one
        // coming forward (docs/patterns.md).
        const Stretch floatStretch = sampleStretch(f, i, slot, j + 1.0 / 16, j + 15.0 / 16, 120);
        for (int k = std::max(0, i - kMaxHeldCourses - 2); k < std::min(f.courses(), i + 3); ++k) {
          for (int s = 0; s < f.courseYarnCount(k); ++s) {
            if (k == i && s == slot) continue;
            const Stretch other = sampleStretch(f, k, s, j - 1, j + 2, 360);
            for (const Crossing& x : crossings(floatStretch, other)) {
              ++checked;
              EXPECT_LT(x.za, x.zb) << what << ": the float of course " << i << " yarn " << slot
                                    << " at wale " << j << " passes in front of course " << k
                                    << " yarn " << s << " at u " << x.ub;
            }
          }
        }
      }
    }
  }
  return checked;
}

FabricSpec patternSpec(const StitchChart& chart, int courses, int wales) {
  FabricSpec spec;
  spec.pattern = chart;
  spec.patternName.clear();
  spec.courses = courses;
  spec.wales = wales;
  return spec;
}

TEST(Chart, ParsesRowsWithTheLastLineAsCourseZero) {
  const StitchChart c = parseChart("# a comment\n\nKPT\nmmk\n", "x.txt");
  ASSERT_EQ(c.rows(), 2);
  ASSERT_EQ(c.columns(), 3);
  EXPECT_EQ(c.at(0, 0), StitchType::Miss);  // last line, first character
  EXPECT_EQ(c.at(0, 2), StitchType::Knit);
  EXPECT_EQ(c.at(1, 1), StitchType::Purl);
  EXPECT_EQ(c.at(1, 2), StitchType::Tuck);
  EXPECT_EQ(chartToText(c), "KPT\nMMK\n");
  EXPECT_EQ(parseChart(chartToText(c), "again"), c);
}

TEST(Chart, BuiltinsAreListedFromCourseZeroUpward) {
  EXPECT_EQ(builtinPatternNames().size(), 8u);
  const StitchChart pique = builtinPattern("single-pique");  // KK / KT / KK / TK from course 0
  ASSERT_EQ(pique.rows(), 4);
  EXPECT_EQ(pique.at(1, 1), StitchType::Tuck);
  EXPECT_EQ(pique.at(3, 0), StitchType::Tuck);
  EXPECT_EQ(pique.at(0, 0), StitchType::Knit);
  const StitchChart garter = builtinPattern("garter");
  EXPECT_EQ(garter.at(0, 0), StitchType::Knit);
  EXPECT_EQ(garter.at(1, 0), StitchType::Purl);
  EXPECT_EQ(builtinPattern("rib-2x2").at(0, 2), StitchType::Purl);
  EXPECT_EQ(test::fieldOf([] { (void)builtinPattern("rib1x1"); }), "pattern");
  try {
    (void)builtinPattern("rib1x1");
  } catch (const InvalidParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'rib-1x1'"), std::string::npos) << e.what();
  }
}

TEST(Chart, BadChartsNameTheLineAndColumn) {
  const auto message = [](const std::string& text) {
    try {
      (void)parseChart(text, "c.txt");
    } catch (const ChartError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("KK\nKX\n").rfind("c.txt:2:2: unknown symbol 'X'", 0), 0u) << message("KK\nKX\n");
  EXPECT_EQ(message("KK\nKKK\n").rfind("c.txt:2:3: this row has 3 stitches", 0), 0u);
  EXPECT_EQ(message("# nothing\n\n").rfind("c.txt: the chart has no rows", 0), 0u);
  EXPECT_NE(message(std::string("K\x01") + "K\n").find("0x01"), std::string::npos);
  // Not knittable: a tuck or miss in course 0, and a needle held for more than 4 courses.
  EXPECT_EQ(test::fieldOf([] { checkKnittable(parseChart("K\nT\n", "c"), 4); }), "pattern");
  EXPECT_EQ(test::fieldOf([] { checkKnittable(parseChart("K\nM\nM\nM\nM\nM\nK\n", "c"), 10); }), "pattern");
  EXPECT_NO_THROW(checkKnittable(parseChart("K\nM\nM\nM\nM\nK\n", "c"), 10));
}

TEST(Pattern, JerseyKeepsThePapersCurvesExactly) {
  std::mt19937 rng(testSeed(101));
  for (int trial = 0; trial < 20; ++trial) {
    FabricSpec spec;
    spec.loop = test::randomLoop(rng);
    spec.courses = 3;
    spec.wales = 4;
    const Fabric f(spec);
    const LoopCenterline reference = loopCenterline(spec.loop);
    const NurbsCurve course = f.courseCurve(1);
    for (int k = 0; k <= 200; ++k) {
      const double u = 4.0 * k / 200;
      const Vec3 expected = reference.curve.point(u) + Vec3(0, spec.loop.courseSpacing, 0);
      ASSERT_LT((course.point(u) - expected).norm(), 1e-9) << spec.loop << " at u " << u;
    }
  }
}

TEST(Pattern, BuiltinsKeepTheConventions) {
  for (const std::string& name : builtinPatternNames()) {
    FabricSpec spec;
    spec.pattern = builtinPattern(name);
    spec.patternName = name;
    // One repeat and a course above it is enough for the unoptimised (sanitizer) build.
    spec.courses = kOptimizedBuild ? 9 : 5;
    spec.wales = kOptimizedBuild ? 6 : 4;
    const Fabric f(spec);
    const int heads = checkLoopConventions(f, name);
    EXPECT_GT(heads, 0) << name;
    test::checkCoursesC2(f, name, false, 7);
    const int floats = checkFloatsBehind(f, name);
    if (name == "cross-miss") {
      EXPECT_GT(floats, 0) << "the cross-miss floats cross nothing?";
    }
  }
}

TEST(Pattern, RandomChartsKeepTheConventions) {
  std::mt19937 rng(testSeed(202));
  const int trials = kOptimizedBuild ? 24 : 3;
  for (int trial = 0; trial < trials; ++trial) {
    std::uniform_int_distribution<int> rowsOf(1, 5), colsOf(1, 4), symbol(0, 9);
    const int rows = rowsOf(rng), cols = colsOf(rng);
    std::vector<StitchType> cells(static_cast<size_t>(rows * cols));
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int s = symbol(rng);
        StitchType t = s < 4 ? StitchType::Knit : s < 7 ? StitchType::Purl : s < 8 ? StitchType::Tuck : StitchType::Miss;
        if (r == 0 && holds(t)) t = StitchType::Knit;  // course 0 must make loops
        cells[static_cast<size_t>(r * cols + c)] = t;
      }
    // Every course needs a needle that takes the yarn.
    for (int r = 0; r < rows; ++r) {
      bool taken = false;
      for (int c = 0; c < cols; ++c) taken = taken || cells[static_cast<size_t>(r * cols + c)] != StitchType::Miss;
      if (!taken) cells[static_cast<size_t>(r * cols)] = StitchType::Knit;
    }
    const StitchChart chart(rows, cols, cells);
    const std::string what = "trial " + std::to_string(trial) + " " + describe(chart);
    const Fabric f(patternSpec(chart, 2 * rows + 3, 2 * cols + 3));
    checkLoopConventions(f, what);
    test::checkCoursesC2(f, what, false, 7);
    checkFloatsBehind(f, what);
  }
}

TEST(Pattern, ColorworkKnitsEachColourWithItsOwnYarn) {
  FabricSpec spec;
  spec.courseColors = {{1, 0, 0}, {0, 0, 1}};
  spec.colorwork = parseColorChartText("0110\n1001\n", "cw.txt");
  spec.courses = kOptimizedBuild ? 6 : 3;
  spec.wales = kOptimizedBuild ? 8 : 4;
  const Fabric f(spec);
  EXPECT_EQ(f.yarns().size(), 2u);
  for (int i = 0; i < f.courses(); ++i) {
    EXPECT_EQ(f.courseYarnCount(i), 2);
    for (int j = 0; j < f.wales(); ++j) {
      const int shown = spec.colorwork->at(i, j);
      EXPECT_EQ(f.stitch(i, j).yarn, shown) << i << "," << j;
      EXPECT_EQ(f.stitch(i, j).type, StitchType::Knit);
      // The other yarn floats there.
      for (int s = 0; s < 2; ++s) {
        const CoursePath& p = f.coursePath(i, s);
        const bool face = p.color == shown;
        EXPECT_EQ(p.cells[static_cast<size_t>(j % p.columns())], face ? StitchType::Knit : StitchType::Miss);
      }
    }
  }
  test::checkCoursesC2(f, "colourwork", false, 7);
  EXPECT_GT(checkFloatsBehind(f, "colourwork"), 0);
  checkLoopConventions(f, "colourwork");
}

TEST(Pattern, ColorworkErrorsNameTheCell) {
  FabricSpec spec;
  spec.courseColors = {{1, 0, 0}, {0, 0, 1}};
  spec.colorwork = parseColorChartText("012\n", "cw.txt");
  try {
    (void)Fabric(spec);
    FAIL() << "index 2 of 2 colours accepted";
  } catch (const ChartError& e) {
    EXPECT_NE(std::string(e.what()).find("cw.txt: course 0, wale 2: colour index 2"), std::string::npos) << e.what();
  }
  spec.courseColors = {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {0, 1, 1}};
  spec.colorwork = parseColorChartText("01234\n", "cw.txt");
  EXPECT_THROW((void)Fabric(spec), ChartError);
}

TEST(Pattern, LongFloatsAreReported) {
  FabricSpec spec;
  spec.courseColors = {{1, 0, 0}, {0, 0, 1}};
  spec.colorwork = parseColorChartText("00000001\n", "cw.txt");
  spec.courses = 2;
  spec.wales = 16;
  const Fabric f(spec);
  ASSERT_FALSE(f.longFloats().empty());
  EXPECT_EQ(f.longFloats().front().length, 7);
}

// A bare --relax on a pattern is the physical relaxation (tests/test_mechanics.cpp checks it).
TEST(Pattern, RelaxOtherThanJerseyRelaxesPhysically) {
  FabricSpec spec;
  spec.pattern = builtinPattern("rib-1x1");
  spec.patternName = "rib-1x1";
  spec.relax = true;
  const Fabric f(spec);
  EXPECT_TRUE(f.physicalRelaxation());
  EXPECT_FALSE(f.relaxation());
}

TEST(Pattern, SpecKeysTakeNamesRowsAndFiles) {
  // Rows in the file's orientation: the top row (the last course) first.
  FabricSpec s = applySpecJson(nlohmann::json::parse(R"({"pattern": ["PK", "KP"], "max_float": 7})"));
  EXPECT_EQ(s.pattern, builtinPattern("seed"));
  EXPECT_EQ(s.maxFloat, 7);
  s = applySpecJson(nlohmann::json::parse(R"({"pattern": "garter"})"));
  EXPECT_EQ(s.pattern, builtinPattern("garter"));
  EXPECT_EQ(specToJson(s)["pattern"], "garter");
  EXPECT_EQ(test::fieldOf([] { (void)applySpecJson(nlohmann::json::parse(R"({"pattern": 3})")); }), "pattern");
  EXPECT_EQ(test::fieldOf([] { (void)applySpecJson(nlohmann::json::parse(R"({"max_float": 0})")); }), "max_float");
  EXPECT_THROW((void)applySpecJson(nlohmann::json::parse(R"({"chart": "/no/such/chart.txt"})")), ChartError);
}

}  // namespace
}  // namespace knitsim

namespace knitsim {
namespace {

// Bad charts on the command line: one line on stderr naming the file (and line), exit 2, and no
// output file.
TEST(PatternCli, BadChartsGiveOneLineAndExitTwo) {
  const auto dir = std::filesystem::temp_directory_path() / ("knitsim_patterns_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const std::string out = (dir / "out.ply").string();
  const std::pair<std::string, std::string> cases[] = {
      {"--chart '" + write("symbol.txt", "KK\nKX\n") + "'", "symbol.txt:2:2: unknown symbol"},
      {"--chart '" + write("rows.txt", "KK\nKKK\n") + "'", "rows.txt:2:3: this row has 3"},
      {"--chart '" + write("empty.txt", "# nothing\n") + "'", "empty.txt: the chart has no rows"},
      {"--chart '" + write("tuck0.txt", "K\nT\n") + "'", "pattern: course 0, wale 0: a tuck"},
      {"--chart '" + write("held.txt", "K\nM\nM\nM\nM\nM\nK\n") + "'", "pattern: course 5, wale 0"},
      {"--colorwork '" + write("index.txt", "012\n") + "' --colors '#000000,#ffffff'", "colour index 2"},
      {"--colorwork '" + write("five.txt", "01234\n") + "' --colors '#000,#111,#222,#333,#444'",
       "more than 4 colours"},
      {"--colorwork '" + write("corrupt.png", "\x89PNG\r\n\x1a\nnot really") + "'", "corrupt.png: "},
      {"--chart '" + (dir / "missing.txt").string() + "'", "missing.txt: no such chart file"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = test::runCommand(std::string(KNITSIM_EXE) + " export '" + out + "' " + args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace knitsim
