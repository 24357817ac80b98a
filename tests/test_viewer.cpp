// The viewer in a real window under Xvfb (ctest runs this executable through xvfb-run): it opens,
// draws the fabric and the panel, writes screenshots, and edits through its own code path change
// the picture.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "knitsim/errors.hpp"
#include "knitsim/machine/knitting_machine.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/stitch/chart.hpp"
#include "knitsim/surface/ply.hpp"
#include "knitsim/viewer/viewer.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;

viewer::ViewerOptions smallWindow() {
  viewer::ViewerOptions o;
  o.width = 640;
  o.height = 400;
  o.spec.courses = 6;
  o.spec.wales = 6;
  return o;
}

const Rgb kBackground{0.118F, 0.133F, 0.157F};

bool isBackground(const render::Image& img, int x, int y) {
  const Rgb c = img.color(x, y);
  return std::abs(c.r - kBackground.r) + std::abs(c.g - kBackground.g) +
             std::abs(c.b - kBackground.b) < 0.02F;
}

// Fraction of the image's right part (right of the panel) that is not background.
double fabricCoverage(const render::Image& img) {
  long covered = 0;
  long total = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = img.width / 2; x < img.width; ++x) {
      ++total;
      covered += isBackground(img, x, y) ? 0 : 1;
    }
  return static_cast<double>(covered) / static_cast<double>(total);
}

double meanDifference(const render::Image& a, const render::Image& b) {
  double sum = 0.0;
  for (size_t k = 0; k < a.rgba.size(); ++k)
    sum += std::abs(static_cast<int>(a.rgba[k]) - static_cast<int>(b.rgba[k]));
  return sum / static_cast<double>(a.rgba.size());
}

TEST(Viewer, OpensAndDrawsFabricAndPanel) {
  viewer::Viewer window(smallWindow());
  window.renderFrame();
  window.renderFrame();
  const render::Image img = window.screenshotToImage();
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 400);
  const double coverage = fabricCoverage(img);
  EXPECT_GT(coverage, 0.25) << "the fabric should fill much of the window";
  EXPECT_LT(coverage, 0.98);
  // The panel's title bar (Dear ImGui's dark style: blue) runs along the top left.
  int blue = 0;
  for (int x = 100; x < 400; ++x) {
    const Rgb c = img.color(x, 19);
    blue += c.b > c.r + 0.1F ? 1 : 0;
  }
  EXPECT_GT(blue, 200) << "blue title-bar pixels of 300 on row 19";
}

TEST(Viewer, ParameterChangeChangesThePicture) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  viewer::Viewer window(o);
  window.renderFrame();
  const render::Image before = window.screenshotToImage();

  FabricSpec spec = window.fabric().spec();
  spec.loop.yarnDiameter *= 2.0;
  spec.courseColors = {{0.8F, 0.1F, 0.1F}};
  ASSERT_TRUE(window.applySpec(spec)) << window.lastError();
  window.renderFrame();
  const render::Image after = window.screenshotToImage();
  EXPECT_GT(meanDifference(before, after), 5.0);
  EXPECT_DOUBLE_EQ(window.fabric().loop().yarnDiameter, spec.loop.yarnDiameter);
  // The new colour is on screen: some pixel is clearly red.
  bool red = false;
  for (int y = 0; y < after.height && !red; y += 2)
    for (int x = 0; x < after.width && !red; x += 2) {
      const Rgb c = after.color(x, y);
      red = c.r > 0.35F && c.r > 2.5F * c.g && c.r > 2.5F * c.b;
    }
  EXPECT_TRUE(red);
  EXPECT_GE(window.lastRebuild().totalMs(), 0.0);
}

TEST(Viewer, InvalidValuesAreReportedNotApplied) {
  viewer::Viewer window(smallWindow());
  FabricSpec spec = window.fabric().spec();
  const double width = spec.loop.loopWidth;
  spec.loop.loopWidth = -1.0;
  EXPECT_FALSE(window.applySpec(spec));
  EXPECT_NE(window.lastError().find("loop_width"), std::string::npos) << window.lastError();
  EXPECT_DOUBLE_EQ(window.fabric().loop().loopWidth, width);
  window.renderFrame();  // still draws the previous fabric
  EXPECT_GT(fabricCoverage(window.screenshotToImage()), 0.25);
}

// Loops so close that the clearance search gives up (NumericalError from analyzeFabric): at
// start-up the fabric is drawn with the reason in the panel, and an edit that reaches that state
// keeps the last good fabric (it was: the panel's figures threw out of the frame loop and
// `knitsim view -C 0.002 -m 500` exited 1).
// One wale and a coarse sweep: 500 loops stacked within a millimetre are slow to draw on llvmpipe.
FabricSpec unanalysable() {
  FabricSpec spec;
  spec.loop.courseSpacing = 0.002;
  spec.courses = 500;
  spec.wales = 1;
  return spec;
}

TEST(Viewer, FiguresThatFailAreShownAndTheLastGoodFabricKept) {
  viewer::ViewerOptions o = smallWindow();
  o.width = 320;
  o.height = 240;
  o.scene.sweep.samplesPerLoop = 16;
  o.scene.sweep.sides = 6;
  o.spec = unanalysable();
  {
    // Should the spec's validation come to refuse such loops as bad input, that is the other
    // right answer at start-up (exit 2); anything else must open and draw.
    std::optional<viewer::Viewer> start;
    try {
      start.emplace(o);  // the panel is shown: its figures are drawn
    } catch (const InvalidInputError& e) {
      std::cout << "refused up front: " << e.what() << "\n";
    }
    if (start) {
      EXPECT_NO_THROW(start->renderFrame());
      EXPECT_NO_THROW(start->renderFrame());
      EXPECT_NE(start->lastError().find("figures"), std::string::npos) << start->lastError();
      EXPECT_EQ(start->fabric().courses(), 500);
    }
  }

  viewer::Viewer window(smallWindow());
  window.renderFrame();
  const FabricSpec good = window.fabric().spec();
  EXPECT_FALSE(window.applySpec(unanalysable()));
  EXPECT_FALSE(window.lastError().empty());
  EXPECT_EQ(window.fabric().courses(), good.courses) << "the last good fabric should stay";
  EXPECT_DOUBLE_EQ(window.fabric().loop().courseSpacing, good.loop.courseSpacing);
  EXPECT_NO_THROW(window.renderFrame());
  EXPECT_GT(fabricCoverage(window.screenshotToImage()), 0.25);
  EXPECT_TRUE(window.applySpec(good)) << window.lastError();
  EXPECT_TRUE(window.lastError().empty()) << window.lastError();
}

// Frames are drawn without reading them back (a glFinish and a whole-window glReadPixels each,
// a reported defect); only a screenshot reads one, and it shows what the window shows.
TEST(Viewer, OnlyScreenshotsReadTheFrameBack) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  viewer::Viewer window(o);
  for (int k = 0; k < 4; ++k) window.renderFrame();
  EXPECT_EQ(window.framesDrawn(), 4);
  EXPECT_EQ(window.framesReadBack(), 0);
  const render::Image first = window.screenshotToImage();
  EXPECT_EQ(window.framesReadBack(), 1);
  EXPECT_GT(fabricCoverage(first), 0.25);
  // Asked again with nothing drawn since: the same frame, not another read.
  const render::Image again = window.screenshotToImage();
  EXPECT_EQ(window.framesReadBack(), 1);
  EXPECT_EQ(first.rgba, again.rgba);
  window.renderFrame();
  EXPECT_EQ(window.framesReadBack(), 1);
  EXPECT_EQ(window.screenshotToImage().rgba, first.rgba);  // the view has not changed
  EXPECT_EQ(window.framesReadBack(), 2);
}

TEST(Viewer, ScriptedScreenshotFromTheCommandLine) {
  const fs::path shot = fs::temp_directory_path() / ("knitsim_view_" + std::to_string(::getpid()) + ".png");
  const auto r = test::runCommand(std::string("'") + KNITSIM_EXE + "' view -m 4 -n 5 --width 320 --height 240 --frames 3 --screenshot '" +
                                  shot.string() + "'");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  ASSERT_TRUE(fs::exists(shot));
  const std::string png = test::readFile(shot);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_GT(png.size(), 1000u);
  fs::remove(shot);
  // Bad input is still one line and exit 2, before any window opens.
  const auto bad = test::runCommand(std::string("'") + KNITSIM_EXE + "' view -W 0 --frames 1");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("loop_width"), std::string::npos) << bad.err;
  // A fabric whose figures fail opens and draws (it exited 1 with an uncaught NumericalError).
  const auto far = test::runCommand(std::string("'") + KNITSIM_EXE +
                                    "' view -C 0.002 -m 500 -n 1 --samples-per-loop 16 --sides 6 --width 320 "
                                    "--height 240 --frames 2");
  EXPECT_TRUE(far.exitCode == 0 || far.exitCode == 2) << far.exitCode << ": " << far.err;
  if (far.exitCode == 2) {
    EXPECT_EQ(far.err.find('\n'), far.err.size() - 1) << far.err;
  }
}


// ---- the stitch stage, fabric engineering and the level of detail in the panel ----------------

fs::path tempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() /
                     ("knitsim_view_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Pixels of the panel's error colour (ImGui text at 1, 0.4, 0.35) in the panel's columns.
long errorTextPixels(const render::Image& img) {
  long n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < std::min(img.width, 410); ++x) {
      const Rgb c = img.color(x, y);
      n += (c.r > 0.7F && c.g > 0.2F && c.g < 0.55F && c.b > 0.15F && c.b < 0.5F) ? 1 : 0;
    }
  return n;
}

// Every built-in of the stitch stage, picked as the panel's combo picks it, is the fabric drawn
// and changes the picture from jersey's.
TEST(Viewer, PatternPickerChangesTheFabric) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  o.spec.courses = 8;
  o.spec.wales = 8;
  viewer::Viewer window(o);
  window.renderFrame();
  const render::Image jersey = window.screenshotToImage();
  for (const std::string& name : builtinPatternNames()) {
    ASSERT_TRUE(window.applyField("pattern", name)) << name << ": " << window.lastError();
    const StitchChart chart = builtinPattern(name);
    EXPECT_EQ(window.fabric().spec().patternName, name);
    EXPECT_EQ(window.fabric().pattern().rows(), chart.rows()) << name;
    EXPECT_EQ(window.fabric().pattern().columns(), chart.columns()) << name;
    window.renderFrame();
    const render::Image img = window.screenshotToImage();
    EXPECT_GT(fabricCoverage(img), 0.2) << name;
    const double difference = meanDifference(jersey, img);
    std::cout << name << ": mean difference from jersey " << difference << "\n";
    if (name == "jersey") EXPECT_LT(difference, 0.5);
    else EXPECT_GT(difference, 1.0) << name;
  }
  EXPECT_FALSE(window.applyField("pattern", "jersy"));
  EXPECT_NE(window.lastError().find("pattern"), std::string::npos) << window.lastError();
}

// A chart file read as --chart reads it; a bad one is refused with its one-line message shown in
// the panel, and the last good fabric stays on screen.
TEST(Viewer, BadChartFileIsShownAndTheLastGoodFabricKept) {
  viewer::ViewerOptions o = smallWindow();
  o.spec.courses = 8;
  o.spec.wales = 8;
  viewer::Viewer window(o);
  const fs::path good = tempFile("good.txt", "# a 2 x 2 rib\nKKPP\nKKPP\n");
  ASSERT_TRUE(window.applyField("chart", good.string())) << window.lastError();
  EXPECT_EQ(window.fabric().spec().chartFile, good.string());
  EXPECT_EQ(window.fabric().pattern().columns(), 4);
  window.renderFrame();
  const render::Image before = window.screenshotToImage();
  EXPECT_EQ(errorTextPixels(before), 0);

  const fs::path bad = tempFile("bad.txt", "KPK\nKXK\n");
  EXPECT_FALSE(window.applyField("chart", bad.string()));
  const std::string message = window.lastError();
  EXPECT_NE(message.find(bad.string() + ":2:2"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(window.fabric().spec().chartFile, good.string()) << "the last good fabric should stay";
  window.renderFrame();
  const render::Image after = window.screenshotToImage();
  EXPECT_GT(errorTextPixels(after), 50) << "the message should be drawn in the panel";
  EXPECT_GT(fabricCoverage(after), 0.2);

  const fs::path missing = fs::temp_directory_path() / "knitsim-no-such-chart.txt";
  EXPECT_FALSE(window.applyField("chart", missing.string()));
  EXPECT_NE(window.lastError().find("knitsim-no-such-chart.txt"), std::string::npos)
      << window.lastError();
  // Colourwork through the same reader as --colorwork: two colours, digits 0 and 1.
  ASSERT_TRUE(window.applyField("chart", good.string())) << window.lastError();
  ASSERT_TRUE(window.applyField("colors", "#c8553d,#f2e8cf")) << window.lastError();
  const fs::path colours = tempFile("colours.txt", "0011\n1100\n");
  ASSERT_TRUE(window.applyField("colorwork", colours.string())) << window.lastError();
  EXPECT_TRUE(window.fabric().spec().colorwork.has_value());
  EXPECT_FALSE(window.applyField("colorwork", bad.string()));
  EXPECT_TRUE(window.fabric().spec().colorwork.has_value());
  ASSERT_TRUE(window.applyField("colorwork", "")) << window.lastError();
  EXPECT_FALSE(window.fabric().spec().colorwork.has_value());
  for (const fs::path& p : {good, bad, colours}) fs::remove(p);
}

// The same through the command line: scripted edits, a bad chart among them, exit 0 and the
// message in the report.
TEST(Viewer, ScriptedEditsReportABadChartAndExitZero) {
  const fs::path bad = tempFile("cli-bad.txt", "KQ\n");
  const auto r = test::runCommand(std::string("'") + KNITSIM_EXE +
                                  "' view -m 6 -n 6 --width 320 --height 240 --frames 2 "
                                  "--edit pattern=seed "
                                  "--edit chart='" + bad.string() + "' --report");
  fs::remove(bad);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["pattern"], "seed") << r.out;
  EXPECT_NE(report["error"].get<std::string>().find(bad.string() + ":1:2"), std::string::npos)
      << r.out;
  EXPECT_GE(report["frames"].get<long>(), 3);
}

// The engineering fields, set as the panel sets them, give what `knitsim analyze --json` gives for
// the same inputs; a value out of range is the library's message and keeps the last good figures.
TEST(Viewer, EngineeringFieldsMatchAnalyze) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  viewer::Viewer window(o);
  EXPECT_FALSE(window.engineering().has_value()) << "no stitch length yet";
  const std::uint32_t seed = test::testSeed(31);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  const std::vector<std::string> counts = {"30Ne", "40/2Ne", "20tex", "2/60Nm", "150den"};
  const std::vector<std::string> states = {"dry-relaxed", "wet-relaxed", "fully-relaxed"};
  for (int trial = 0; trial < 3; ++trial) {
    const bool flat = trial == 1;
    std::vector<std::pair<std::string, std::string>> fields = {
        {"stitch_length", std::to_string(in(2.6, 3.2))},
        {"yarn_count", counts[rng() % counts.size()]},
        {"fibre", std::string(fibrePresets()[rng() % 4].name)},
        {"relaxation_state", states[rng() % states.size()]},
        {"gauge", std::to_string(std::round(in(18, 32)))},
        {"feeders", std::to_string(std::round(in(30, 96)))},
        {"rpm", std::to_string(in(15, 30))},
        {"efficiency", std::to_string(in(0.7, 0.95))},
    };
    if (flat) {
      fields.emplace_back("needles", std::to_string(std::round(in(200, 600))));
      fields.emplace_back("machine", "flat");
    } else {
      fields.emplace_back("machine", "circular");
      fields.emplace_back("needles", "");
      fields.emplace_back("machine_diameter", std::to_string(std::round(in(20, 34))));
    }
    std::string options;
    std::string inputs;
    for (const auto& [key, text] : fields) {
      ASSERT_TRUE(window.applyField(key, text)) << key << "=" << text << ": " << window.lastError();
      inputs += key + "=" + text + " ";
      if (text.empty()) continue;
      std::string option = key;
      std::replace(option.begin(), option.end(), '_', '-');
      options += " --" + option + " '" + text + "'";
    }
    ASSERT_TRUE(window.engineering().has_value()) << inputs;
    const auto r =
        test::runCommand(std::string("'") + KNITSIM_EXE + "' analyze --json -m 6 -n 6" + options);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json cli = nlohmann::json::parse(r.out)["engineering"];
    const nlohmann::json shown = nlohmann::json::parse(window.reportJson())["engineering"];
    for (const char* key :
         {"areal_density_gsm", "needles", "courses_per_revolution", "open_width_cm",
          "metres_per_kg", "production_kg_per_hour", "production_m_per_hour",
          "shrinkage_length_pct", "shrinkage_width_pct", "yarn_per_course_m"})
      EXPECT_NEAR(shown[key].get<double>(), cli[key].get<double>(),
                  1e-9 * std::max(1.0, std::abs(cli[key].get<double>())))
          << key << " seed " << seed << " trial " << trial << ": " << inputs;
    EXPECT_EQ(shown["tubular_width_cm"].is_null(), flat) << inputs;
    std::cout << "trial " << trial << ": " << inputs << "-> "
              << window.engineering()->analysed().arealDensityGsm << " g/m2\n";
  }
  const double gsm = window.engineering()->analysed().arealDensityGsm;
  EXPECT_FALSE(window.applyField("gauge", "100"));
  EXPECT_NE(window.lastError().find("gauge"), std::string::npos) << window.lastError();
  EXPECT_DOUBLE_EQ(window.engineering()->analysed().arealDensityGsm, gsm);
  EXPECT_FALSE(window.applyField("yarn_count", "30 furlongs"));
  EXPECT_NE(window.lastError().find("yarn_count"), std::string::npos) << window.lastError();
  // A flat machine is refused without needles; its needles, the next edit, complete it.
  ASSERT_TRUE(window.applyField("gauge", "28")) << window.lastError();
  ASSERT_TRUE(window.applyField("machine", "circular")) << window.lastError();
  ASSERT_TRUE(window.applyField("needles", "")) << window.lastError();
  EXPECT_FALSE(window.applyField("machine", "flat"));
  EXPECT_NE(window.lastError().find("needles"), std::string::npos) << window.lastError();
  EXPECT_EQ(window.fabric().spec().machine.type, MachineType::Circular);
  ASSERT_TRUE(window.applyField("needles", "480")) << window.lastError();
  EXPECT_EQ(window.fabric().spec().machine.type, MachineType::Flat);
  EXPECT_EQ(window.engineering()->needles, 480);
}

// A 100 × 100 fabric in the default window, panel open: the renderer's impostor, frames well
// under a second on llvmpipe (the full sweep took about 19 s), and still no frame read back.
TEST(Viewer, HundredSquareFramesUseTheImpostor) {
  viewer::ViewerOptions o;
  o.spec.courses = 100;
  o.spec.wales = 100;
  o.frames = 4;
  viewer::Viewer window(o);
  for (int k = 0; k < 4; ++k) window.renderFrame();
  const viewer::FrameTimes& t = window.frameTimes();
  std::cout << "100 x 100 at 1280 x 800: first frame " << t.firstMs << " ms, then mean " << t.meanMs
            << " ms, max " << t.maxMs << " ms; " << window.reportJson() << "\n";
  EXPECT_TRUE(window.drawStatistics().impostor) << window.reportJson();
  EXPECT_LT(window.drawStatistics().triangles, 400000);
  EXPECT_EQ(window.framesReadBack(), 0);
  // The target is 1 s; the bound allows for other people's builds on the same two cores.
  EXPECT_LT(t.meanMs, 3000.0);
  EXPECT_GT(fabricCoverage(window.screenshotToImage()), 0.25);
}

// Zoomed out far enough the loops are under the still render's impostor threshold; a small
// fabric stays loops at a level of detail no finer than asked.
TEST(Viewer, SmallFabricsDrawLoopsAtTheLevelOfDetail) {
  viewer::ViewerOptions o = smallWindow();
  o.spec.courses = 12;
  o.spec.wales = 12;
  viewer::Viewer window(o);
  window.renderFrame();
  EXPECT_FALSE(window.drawStatistics().impostor) << window.reportJson();
  EXPECT_LE(window.drawnSweep().samplesPerLoop, o.scene.sweep.samplesPerLoop);
  EXPECT_LE(window.drawnSweep().sides, o.scene.sweep.sides);
  EXPECT_GT(window.drawStatistics().triangles, 0);
  // --full-detail's path: exactly the requested sweep.
  render::SceneOptions full = o.scene;
  full.adaptiveDetail = false;
  ASSERT_TRUE(window.applySceneOptions(full)) << window.lastError();
  window.renderFrame();
  EXPECT_EQ(window.drawnSweep().samplesPerLoop, o.scene.sweep.samplesPerLoop);
  EXPECT_EQ(window.drawnSweep().sides, o.scene.sweep.sides);
  EXPECT_EQ(window.drawStatistics().triangles,
            2L * o.scene.sweep.samplesPerLoop * o.scene.sweep.sides * 144);
}

// Loops drawn at the renderer's level of detail: coarser than asked where the loops are small.
TEST(Viewer, LoopsAreSweptAtTheLevelOfDetail) {
  viewer::ViewerOptions o = smallWindow();
  o.spec.courses = 30;
  o.spec.wales = 30;
  o.scene.impostor = false;
  viewer::Viewer window(o);
  window.renderFrame();
  const SweepOptions& drawn = window.drawnSweep();
  EXPECT_FALSE(window.drawStatistics().impostor);
  EXPECT_LT(drawn.samplesPerLoop, o.scene.sweep.samplesPerLoop);
  EXPECT_LT(drawn.sides, o.scene.sweep.sides);
  const SweepOptions lod = render::levelOfDetail(window.fabric(), o.scene.sweep,
                                                 window.camera().worldPerPixel(o.height));
  EXPECT_EQ(drawn.samplesPerLoop, lod.samplesPerLoop);
  EXPECT_EQ(drawn.sides, lod.sides);
  EXPECT_EQ(window.drawStatistics().triangles, 2L * drawn.samplesPerLoop * drawn.sides * 900);
}

// Zooming switches between the impostor and the loops at the budget's cell size, with a margin:
// between kBusyImpostorCellPixels and 1.3 times it, what is drawn stays what it was.
TEST(Viewer, ZoomSwitchesDetailWithHysteresis) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  o.spec.courses = 16;
  o.spec.wales = 16;
  o.triangleBudget = 10000;  // always over: the impostor up to kBusyImpostorCellPixels
  viewer::Viewer window(o);
  window.renderFrame();
  ASSERT_TRUE(window.drawStatistics().impostor) << window.reportJson();
  const auto cellPixels = [&] {
    const LoopParameters& loop = window.fabric().loop();
    return std::max(loop.loopWidth, loop.courseSpacing) / window.camera().worldPerPixel(o.height);
  };
  const double atOne = cellPixels();
  const auto zoomTo = [&](double pixels) {
    render::CameraOptions c = o.camera;
    c.zoom = pixels / atOne;
    window.setCamera(c);
    window.renderFrame();
    return window.drawStatistics().impostor;
  };
  const double threshold = viewer::kBusyImpostorCellPixels;
  EXPECT_TRUE(zoomTo(1.15 * threshold))
      << "an impostor stays one within the margin " << cellPixels();
  EXPECT_FALSE(zoomTo(1.5 * threshold)) << cellPixels();
  EXPECT_FALSE(zoomTo(1.15 * threshold)) << "loops stay loops within the margin " << cellPixels();
  EXPECT_TRUE(zoomTo(0.8 * threshold)) << cellPixels();
  EXPECT_EQ(window.framesReadBack(), 0);
}

// ---- the yarn's structure, the detail level and the light in the panel -------------------------

// The yarn keys as the panel sets them (applyField, the command line's parser): random valid
// values are the structure drawn; values out of range are refused with the library's message in
// the panel, naming the key, and the last good fabric stays; empty text gives the default back.
TEST(Viewer, YarnFieldsSetTheStructureAndBadValuesKeepTheLastFabric) {
  viewer::ViewerOptions o = smallWindow();
  viewer::Viewer window(o);
  const std::uint32_t seed = test::testSeed(43);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::vector<std::string> presets = {"ring-cotton", "open-end-cotton", "worsted-wool",
                                            "acrylic", "polyester-filament"};
  for (int trial = 0; trial < 3; ++trial) {
    const std::string preset = presets[rng() % presets.size()];
    const int plies = 1 + static_cast<int>(rng() % 6);
    const double twist = std::round(200.0 + 600.0 * u01(rng));
    const std::string direction = rng() % 2 ? "S" : "Z";
    const double hairiness = std::round(50.0 * u01(rng)) / 10.0;
    const double hairLength = std::round(30.0 * u01(rng)) / 10.0;
    const std::string inputs = preset + " " + std::to_string(plies) + " plies " +
                               std::to_string(twist) + " " + direction + " seed " +
                               std::to_string(seed);
    ASSERT_TRUE(window.applyField("yarn_preset", preset)) << inputs << ": " << window.lastError();
    ASSERT_TRUE(window.applyField("plies", std::to_string(plies))) << inputs << ": " << window.lastError();
    ASSERT_TRUE(window.applyField("twist", std::to_string(twist))) << inputs << ": " << window.lastError();
    ASSERT_TRUE(window.applyField("twist_direction", direction)) << inputs << ": " << window.lastError();
    ASSERT_TRUE(window.applyField("hairiness", std::to_string(hairiness))) << inputs;
    ASSERT_TRUE(window.applyField("hair_length", std::to_string(hairLength))) << inputs;
    const ResolvedYarn y = resolveYarnStructure(window.fabric().spec());
    EXPECT_EQ(window.fabric().spec().yarnStructure.preset, preset) << inputs;
    EXPECT_EQ(y.plies, plies) << inputs;
    EXPECT_DOUBLE_EQ(y.twistPerMetre, twist) << inputs;
    EXPECT_EQ(toString(y.direction), direction) << inputs;
    EXPECT_NEAR(y.hairiness, hairiness, 1e-9) << inputs;
    EXPECT_NEAR(y.hairLengthMm, hairLength, 1e-9) << inputs;
    EXPECT_TRUE(window.lastError().empty()) << window.lastError();
  }
  ASSERT_TRUE(window.applyField("plies", "2")) << window.lastError();
  window.renderFrame();
  EXPECT_EQ(errorTextPixels(window.screenshotToImage()), 0);
  const FabricSpec good = window.fabric().spec();
  for (const auto& [key, text] : std::vector<std::pair<std::string, std::string>>{
           {"plies", "9"}, {"plies", "two"}, {"twist", "40000"}, {"twist", "-5"},
           {"twist_direction", "X"}, {"hairiness", "-1"}, {"hair_length", "500"},
           {"yarn_preset", "mohair"}}) {
    EXPECT_FALSE(window.applyField(key, text)) << key << "=" << text;
    EXPECT_NE(window.lastError().find(key), std::string::npos) << key << "=" << text << ": "
                                                                << window.lastError();
    EXPECT_EQ(window.fabric().spec().yarnStructure, good.yarnStructure) << key << "=" << text;
  }
  window.renderFrame();
  EXPECT_GT(errorTextPixels(window.screenshotToImage()), 50) << "the message should be in the panel";
  EXPECT_GT(fabricCoverage(window.screenshotToImage()), 0.2);
  // A twist that parsed but winds past 60° stays in its field for the next edit to mend, as a
  // flat machine waits for its needles: the default twist (empty) builds again.
  EXPECT_FALSE(window.applyField("plies", "3"));
  EXPECT_NE(window.lastError().find("twist"), std::string::npos) << window.lastError();
  ASSERT_TRUE(window.applyField("twist", "")) << window.lastError();
  EXPECT_EQ(resolveYarnStructure(window.fabric().spec()).plies, 3);
  // Empty plies: the preset's again.
  ASSERT_TRUE(window.applyField("plies", "")) << window.lastError();
  EXPECT_FALSE(window.fabric().spec().yarnStructure.plies.has_value());
  EXPECT_EQ(resolveYarnStructure(window.fabric().spec()).plies,
            yarnPreset(window.fabric().spec().yarnStructure.preset).plies);
}

// Ply and fibre detail from the panel's detail choice: drawn as plies (or fibres on them) close up
// and as the tube once the plies are under render::kPlyMinPixels, as `knitsim render` chooses
// (render::detailForPixels); shadows on and off from the panel's checkbox.
TEST(Viewer, DetailChoiceDrawsPliesWhereTheyAreWideEnoughAndShadowsSwitch) {
  viewer::ViewerOptions o = smallWindow();
  o.showPanel = false;
  o.spec.yarnStructure.plies = 3;
  viewer::Viewer window(o);
  window.renderFrame();
  EXPECT_EQ(nlohmann::json::parse(window.reportJson())["detail"], "tube");
  render::SceneOptions plies = o.scene;
  plies.detail = YarnDetail::Ply;
  ASSERT_TRUE(window.applySceneOptions(plies)) << window.lastError();
  const auto drawnAt = [&](double zoom) {
    render::CameraOptions c = o.camera;
    c.zoom = zoom;
    window.setCamera(c);
    window.renderFrame();
    return nlohmann::json::parse(window.reportJson());
  };
  for (const double zoom : {2.0, 1.0, 0.5, 0.25, 0.12}) {
    const nlohmann::json report = drawnAt(zoom);
    const double perPixel = window.camera().worldPerPixel(o.height);
    const double plyPixels =
        plyLayout(3, window.fabric().loop().yarnDiameter).plyDiameter / perPixel;
    if (report["drawn"] == "impostor") {
      EXPECT_EQ(report["detail"], "ply") << "the tile is drawn from plies; zoom " << zoom;
      continue;
    }
    EXPECT_EQ(report["detail"] == "ply", plyPixels >= render::kPlyMinPixels)
        << "zoom " << zoom << ", plies " << plyPixels << " px: " << report.dump();
    EXPECT_EQ(report["detail"], std::string(toString(render::detailForPixels(
                                    window.fabric(), YarnDetail::Ply, perPixel))));
  }
  EXPECT_EQ(drawnAt(2.0)["detail"], "ply");
  EXPECT_TRUE(window.drawStatistics().shadows);
  const render::Image shadowed = window.screenshotToImage();
  plies.shadows = false;
  ASSERT_TRUE(window.applySceneOptions(plies)) << window.lastError();
  window.renderFrame();
  EXPECT_FALSE(window.drawStatistics().shadows);
  const render::Image plain = window.screenshotToImage();
  EXPECT_GT(meanDifference(shadowed, plain), 0.2) << "shadows should change the picture";
  // Shadows darken: the shadowed picture is no brighter anywhere on average.
  double a = 0.0, b = 0.0;
  for (size_t k = 0; k < plain.rgba.size(); ++k) {
    a += shadowed.rgba[k];
    b += plain.rgba[k];
  }
  EXPECT_LT(a, b);
  // Fibre detail goes the same way: fibres over the plies where the plies are wide enough, the
  // tube where they are not, and a tile keeps its plies (render::chooseDetailLevel).
  render::SceneOptions fibres = plies;
  fibres.detail = YarnDetail::Fibre;
  ASSERT_TRUE(window.applySceneOptions(fibres)) << window.lastError();
  for (const double zoom : {2.0, 0.12}) {
    const nlohmann::json report = drawnAt(zoom);
    const double perPixel = window.camera().worldPerPixel(o.height);
    if (report["drawn"] == "impostor") {
      EXPECT_EQ(report["detail"], "ply") << "a tile's fibres would not show; zoom " << zoom;
      continue;
    }
    EXPECT_EQ(report["detail"], std::string(toString(render::detailForPixels(
                                    window.fabric(), YarnDetail::Fibre, perPixel))))
        << "zoom " << zoom << ": " << report.dump();
  }
  EXPECT_EQ(drawnAt(2.0)["detail"], "fibre");
  EXPECT_EQ(window.framesReadBack(), 2);
}

}  // namespace
}  // namespace knitsim
