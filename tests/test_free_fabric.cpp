// A Fabric relaxed with free edges (--relax=physical --boundary free): its courses are relaxFree's
// paths (every consumer reads them), C² and through their data points; it curls as jersey does,
// measured here on the Fabric's own data points; it keeps clear of d and its yarn per stitch; it
// exports (assimp reads it back) and renders; `analyze --json` reports the same relaxation; and
// the sizes and structures it refuses.

#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/render/offscreen.hpp"
#include "process.hpp"
#include "temp_dir.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using render::CameraPreset;
using render::OffscreenRenderer;
using render::Rendering;
using render::RenderOptions;

FabricSpec freeSpec(const std::string& pattern, int courses, int wales) {
  FabricSpec spec;
  spec.pattern = builtinPattern(pattern);
  spec.patternName = pattern;
  spec.courses = courses;
  spec.wales = wales;
  spec.relax = true;
  spec.relaxMode = RelaxMode::Physical;
  spec.relaxBoundary = RelaxBoundary::Free;
  spec.explicitKeys.insert("boundary");
  return spec;
}

constexpr int kCourses = 4, kWales = 4;

void checkIsTheRelaxedWholeFabric(const Fabric& fabric) {
  SCOPED_TRACE("IsTheRelaxedWholeFabric");
  ASSERT_TRUE(fabric.hasFreeEdges());
  const FreeRelaxation& r = *fabric.freeRelaxation();
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(fabric.isJersey());  // no one loop stands for the others
  EXPECT_EQ(fabric.repeatCourses(), kCourses);
  EXPECT_EQ(fabric.repeatWales(), kWales);
  EXPECT_EQ(fabric.loop().courseSpacing, r.courseSpacing);
  for (int i = 0; i < kCourses; ++i) {
    SCOPED_TRACE("course " + std::to_string(i));
    const std::vector<Vec3> points = fabric.courseDataPoints(i);
    const std::vector<double> u = fabric.courseDataParameters(i);
    const CoursePath& relaxed = r.paths[static_cast<size_t>(i)][0];
    ASSERT_EQ(points.size(), relaxed.dataPoints.size() + 1);
    const NurbsCurve curve = fabric.courseCurve(i);
    for (size_t k = 0; k < relaxed.dataPoints.size(); ++k) {
      // The Fabric's points are relaxFree's, moved to the course's place.
      EXPECT_LT((points[k] - relaxed.dataPoints[k] - fabric.courseOrigin(i)).norm(), 1e-12) << k;
      // Its curve passes through them, C² at every knot (one cubic a course).
      EXPECT_LT((curve.point(u[k]) - points[k]).norm(), 1e-9) << k;
    }
    const auto& knots = curve.knots();
    for (size_t k = 4; k + 4 < knots.size(); ++k) {
      if (knots[k] == knots[k - 1]) continue;
      const auto left = curve.derivatives(knots[k], 2, KnotSide::Left);
      const auto right = curve.derivatives(knots[k], 2, KnotSide::Right);
      EXPECT_LT((left[2] - right[2]).norm(), 1e-6 * (1.0 + right[2].norm())) << "knot " << knots[k];
    }
  }
}

// The curl from the Fabric's data points (mm): the side wales' mean z less the central quarter's
// (< 0: rolled to the technical back) and the bottom course's (> 0: to the face). The top is not
// checked: on so small a fabric it ends about level with the centre (docs/validation.md).
void checkCurlsAsJerseyDoes(const Fabric& fabric) {
  SCOPED_TRACE("CurlsAsJerseyDoes");
  double side = 0.0, centre = 0.0, bottom = 0.0;
  int sides = 0, centres = 0, bottoms = 0;
  for (int i = 0; i < kCourses; ++i) {
    const std::vector<Vec3> points = fabric.courseDataPoints(i);
    for (size_t k = 0; k + 1 < points.size(); ++k) {
      const int wale = static_cast<int>(k) / kCellDataPoints;
      const double z = points[k].z();
      if (wale == 0 || wale == kWales - 1) side += z, ++sides;
      if ((wale == 1 || wale == 2) && (i == 1 || i == 2)) centre += z, ++centres;
      if (i == 0) bottom += z, ++bottoms;
    }
  }
  centre /= centres;
  EXPECT_LT(side / sides - centre, -0.02);
  EXPECT_GT(bottom / bottoms - centre, 0.02);
  // The same signs as relaxFree's own measure.
  EXPECT_LT(fabric.freeRelaxation()->curl.side, 0.0);
  EXPECT_GT(fabric.freeRelaxation()->curl.bottom, 0.0);
}

void checkClearsAndKeepsTheYarnPerStitch(const Fabric& fabric) {
  SCOPED_TRACE("ClearsAndKeepsTheYarnPerStitch");
  const FreeRelaxation& r = *fabric.freeRelaxation();
  const FabricAnalysis a = analyzeFabric(fabric);
  // The clearance tolerance of a free relaxation: 2 % of d (sampled contact).
  EXPECT_GE(a.clearance.distance, 0.98 * r.yarnDiameter) << "between " << a.clearance.a.course << ","
                                                        << a.clearance.a.wale << " and "
                                                        << a.clearance.b.course << "," << a.clearance.b.wale;
  // Each stitch's yarn, by a fine polyline on the Fabric's curve (the last stitch of a course is
  // left out: its curve runs on to where the periodic interpolation puts the next period).
  for (int i = 0; i < kCourses; ++i) {
    const NurbsCurve curve = fabric.courseCurve(i);
    for (int j = 0; j + 1 < kWales; ++j) {
      double length = 0.0;
      Vec3 prev = curve.point(j);
      constexpr int kSteps = 4000;
      for (int s = 1; s <= kSteps; ++s) {
        const Vec3 p = curve.point(j + static_cast<double>(s) / kSteps);
        length += (p - prev).norm();
        prev = p;
      }
      EXPECT_NEAR(length / r.stitchLength, 1.0, 5e-3) << "course " << i << ", wale " << j;
    }
  }
}

void checkExportsAndRenders(const Fabric& fabric) {
  SCOPED_TRACE("ExportsAndRenders");
  const test::TempDir dir("knitsim_free");
  const fs::path obj = dir.path() / "free.obj";
  SweepOptions sweep;
  sweep.samplesPerLoop = 32;
  sweep.sides = 8;
  exportFabric(fabric, sweep, obj);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(obj.string(), aiProcess_ValidateDataStructure);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  EXPECT_EQ(scene->mNumMeshes, static_cast<unsigned>(kCourses));
  // The mesh's depth is the relaxed fabric's: the curl's z range, not the flat repeat's.
  double zLo = 1e9, zHi = -1e9;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned v = 0; v < scene->mMeshes[m]->mNumVertices; ++v) {
      const double z = scene->mMeshes[m]->mVertices[v].z;
      zLo = std::min(zLo, z), zHi = std::max(zHi, z);
    }
  double cLo = 1e9, cHi = -1e9;
  for (int i = 0; i < kCourses; ++i)
    for (const Vec3& p : fabric.courseDataPoints(i)) cLo = std::min(cLo, p.z()), cHi = std::max(cHi, p.z());
  // The tube reaches a radius past the deepest data point, or less where the yarn runs along z
  // there (a course's end drawn out towards the back ends in a cap that faces -z).
  const double d = fabric.freeRelaxation()->yarnDiameter;
  EXPECT_GE(zLo, cLo - d / 2 - 0.05 * d);
  EXPECT_LE(zLo, cLo + 0.05 * d);
  EXPECT_LE(zHi, cHi + d / 2 + 0.05 * d);
  EXPECT_GE(zHi, cHi - 0.05 * d);

  OffscreenRenderer renderer;
  for (const CameraPreset preset : {CameraPreset::Front, CameraPreset::Oblique}) {
    RenderOptions options;
    options.scene.sweep = sweep;
    options.camera.preset = preset;
    options.image.width = 240;
    options.image.height = 180;
    options.image.courseIds = true;
    const Rendering rendering = renderer.render(fabric, options);
    size_t covered = 0;
    std::vector<bool> seen(kCourses + 1, false);
    for (std::uint32_t id : rendering.image.courseIds) {
      if (id == 0) continue;
      ++covered;
      if (id <= static_cast<std::uint32_t>(kCourses)) seen[id] = true;
    }
    const double fraction = static_cast<double>(covered) / static_cast<double>(rendering.image.courseIds.size());
    EXPECT_GT(fraction, 0.1) << "preset " << static_cast<int>(preset);
    for (int i = 1; i <= kCourses; ++i) EXPECT_TRUE(seen[static_cast<size_t>(i)]) << "course " << i - 1;
  }
}

// The command line relaxes the same fabric and reports it: the same numbers, deterministic.
void checkAnalyzeReportsTheFreeRelaxation(const Fabric& fabric) {
  SCOPED_TRACE("AnalyzeReportsTheFreeRelaxation");
  const auto r = test::runCommand(std::string("'") + KNITSIM_EXE +
                                  "' analyze --json --relax=physical --boundary free -m 4 -n 4");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& x = j.at("relaxation");
  EXPECT_EQ(x.at("boundary"), "free");
  EXPECT_TRUE(x.at("converged").get<bool>());
  const FreeRelaxation& mine = *fabric.freeRelaxation();
  EXPECT_DOUBLE_EQ(x.at("width_mm").get<double>(), mine.width);
  EXPECT_DOUBLE_EQ(x.at("height_mm").get<double>(), mine.height);
  EXPECT_DOUBLE_EQ(x.at("curl").at("side_mm").get<double>(), mine.curl.side);
  EXPECT_EQ(x.at("iterations").get<int>(), mine.iterations);
}

// The held 4 × 4 jersey at the default loop and yarn, relaxed once (about 10 s of CPU in the
// optimised build; CTest runs every test in a process of its own, hence one test for it all).
TEST(FreeFabric, HeldJerseyThroughEveryConsumer) {
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxes a whole fabric: the optimised build only";
  const Fabric fabric(freeSpec("jersey", kCourses, kWales));
  ASSERT_TRUE(fabric.hasFreeEdges());
  checkIsTheRelaxedWholeFabric(fabric);
  checkCurlsAsJerseyDoes(fabric);
  checkClearsAndKeepsTheYarnPerStitch(fabric);
  checkExportsAndRenders(fabric);
  checkAnalyzeReportsTheFreeRelaxation(fabric);
}

TEST(FreeFabric, RefusesWhatItCannotRelax) {
  // Sizes: checked before anything relaxes.
  EXPECT_EQ(test::fieldOf([] { Fabric f(freeSpec("jersey", 1, 6)); }), "courses");
  EXPECT_EQ(test::fieldOf([] { Fabric f(freeSpec("jersey", 6, 1)); }), "wales");
  EXPECT_EQ(test::fieldOf([] { Fabric f(freeSpec("jersey", 100, 50)); }), "courses");
  const auto r = test::runCommand(std::string("'") + KNITSIM_EXE +
                                  "' render x.png --relax=physical --boundary free -m 1 -n 5");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("courses"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("x.png"));
  // Rib-2x2: no path of the holding yarns through its edge loops starts clear of the fabric,
  // and that is said, not drawn (rib-1x1's does).
  if (!test::kOptimizedBuild) return;
  try {
    const Fabric rib(freeSpec("rib-2x2", 4, 4));
    ADD_FAILURE() << "a free rib-2x2 relaxed";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start clear"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace knitsim
