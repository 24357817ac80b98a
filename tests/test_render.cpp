// knitsim::render measured, not compared with stored pictures: framing, instancing, occlusion,
// then images rendered headless (llvmpipe under CTest) checked for coverage, colours, which yarn
// is in front where, and what the path view and the back view show; and `knitsim render`.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "knitsim/render/ambient_occlusion.hpp"
#include "knitsim/render/camera.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/render/scene.hpp"
#include "knitsim/render/testing.hpp"
#include "knitsim/surface/ply.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim::render {
namespace {

const Rgb kRed{0.80F, 0.12F, 0.10F};
const Rgb kBlue{0.10F, 0.25F, 0.85F};

float colorDistance(const Rgb& a, const Rgb& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

std::string show(const Vec3& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

FabricSpec stripedSpec(int courses, int wales) {
  FabricSpec spec;
  spec.courses = courses;
  spec.wales = wales;
  spec.courseColors = {kRed, kBlue};
  return spec;
}

// --- Camera: no GL ------------------------------------------------------------------------------

// Every corner of the box lands in the image, and the tighter side is filled to the margin: the
// fabric is framed at any size and from any direction.
TEST(Camera, FramesAnyBoxFromAnyDirection) {
  std::mt19937 rng(test::testSeed(1));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Bounds box;
    const Vec3 center(100 * u01(rng) - 50, 100 * u01(rng) - 50, 10 * u01(rng) - 5);
    const Vec3 half(std::pow(10.0, 3 * u01(rng) - 1), std::pow(10.0, 3 * u01(rng) - 1),
                    0.5 * u01(rng) + 0.01);
    box.add(center - half);
    box.add(center + half);
    CameraOptions options;
    options.preset = static_cast<CameraPreset>(trial % 3);
    options.azimuthDegrees = 360 * u01(rng) - 180;
    options.elevationDegrees = 100 * u01(rng) - 50 - (options.preset == CameraPreset::Oblique ? 20 : 0);
    const int width = 50 + static_cast<int>(2000 * u01(rng));
    const int height = 50 + static_cast<int>(2000 * u01(rng));
    const Camera cam = frameBounds(box, options, width, height);
    double fill = 0.0;
    for (int k = 0; k < 8; ++k) {
      const Vec3 p = cam.project(box.corner(k), width, height);
      EXPECT_GE(p.x(), 0.0) << "trial " << trial << " corner " << show(box.corner(k));
      EXPECT_LE(p.x(), width);
      EXPECT_GE(p.y(), 0.0);
      EXPECT_LE(p.y(), height);
      EXPECT_GT(p.z(), cam.nearPlane);
      EXPECT_LT(p.z(), cam.farPlane);
      fill = std::max({fill, std::abs(2 * p.x() / width - 1), std::abs(2 * p.y() / height - 1)});
    }
    EXPECT_NEAR(fill, 0.92, 1e-6) << "trial " << trial << " " << width << "x" << height;
  }
}

TEST(Camera, FrontLooksFromPlusZAndBackFromMinusZ) {
  Bounds box;
  box.add(Vec3(0, 0, 0));
  box.add(Vec3(4, 3, 0.5));
  const Camera front = frameBounds(box, {}, 400, 300);
  CameraOptions back;
  back.preset = CameraPreset::Back;
  const Camera rear = frameBounds(box, back, 400, 300);
  EXPECT_GT(front.viewDirection().z(), 0.999);
  EXPECT_LT(rear.viewDirection().z(), -0.999);
  // From the back, +x runs to the left of the picture.
  EXPECT_LT(front.project({0, 1.5, 0.25}, 400, 300).x(), front.project({4, 1.5, 0.25}, 400, 300).x());
  EXPECT_GT(rear.project({0, 1.5, 0.25}, 400, 300).x(), rear.project({4, 1.5, 0.25}, 400, 300).x());
  CameraOptions zoomed;
  zoomed.zoom = 2;
  const Camera z = frameBounds(box, zoomed, 400, 300);
  const Vec3 c = z.project(box.center(), 400, 300);
  const Vec3 corner = z.project(box.max, 400, 300);
  const Vec3 cornerFront = front.project(box.max, 400, 300);
  const Vec3 cFront = front.project(box.center(), 400, 300);
  EXPECT_NEAR((corner - c).head<2>().norm(), 2 * (cornerFront - cFront).head<2>().norm(), 1e-6);
}

TEST(Camera, RejectsViewsThatDoNotExist) {
  CameraOptions o;
  o.zoom = 0;
  EXPECT_THROW(o.validate(), InvalidParameterError);
  o = {};
  o.elevationDegrees = 90;
  try {
    o.validate();
    FAIL() << "elevation 90 accepted";
  } catch (const InvalidParameterError& e) {
    EXPECT_EQ(e.field(), "elevation");
  }
  EXPECT_THROW(static_cast<void>(parseCameraPreset("side")), InvalidParameterError);
  EXPECT_THROW(static_cast<void>(parseView("wire")), InvalidParameterError);
}

// --- Scene: instancing and occlusion, no GL -----------------------------------------------------

// One mesh per distinct yarn diameter, and every loop is one instance of one of them.
TEST(Scene, OneLoopMeshPerDiameterAndOneInstancePerLoop) {
  FabricSpec spec = stripedSpec(7, 5);
  spec.courseYarnDiameters = {0.14, 0.18, 0.14};
  SceneOptions options;
  options.ambientOcclusion = false;
  const Fabric fabric(spec);
  const Scene scene = buildScene(fabric, options, {});
  ASSERT_EQ(scene.meshes.size(), 2u);
  size_t instances = 0;
  for (const MeshBatch& batch : scene.meshes) {
    instances += batch.instances.size();
    for (const LoopInstance& inst : batch.instances)
      EXPECT_DOUBLE_EQ(fabric.courseYarn(static_cast<int>(inst.course)).diameter, batch.diameter);
  }
  EXPECT_EQ(instances, 35u);
  // The loop view is one instance of one mesh.
  options.view = View::Loop;
  const Scene loop = buildScene(fabric, options, {});
  ASSERT_EQ(loop.meshes.size(), 1u);
  EXPECT_EQ(loop.meshes[0].instances.size(), 1u);
}

// Far away, loops are a few pixels wide and the sweep is coarsened; close up it is as asked; never
// finer than asked.
TEST(Scene, LevelOfDetailFollowsThePixelSize) {
  const SweepOptions asked;
  const Fabric fabric(stripedSpec(60, 60));
  CameraOptions front;
  Bounds box;
  box.add(Vec3(0, 0, 0));
  box.add(fabric.loopOffset(60, 60));
  const Camera far = frameBounds(box, front, 320, 240);
  const SweepOptions coarse = levelOfDetail(fabric, asked, far.worldPerPixel(240));
  EXPECT_LT(coarse.samplesPerLoop, asked.samplesPerLoop);
  EXPECT_LT(coarse.sides, asked.sides);
  EXPECT_GE(coarse.samplesPerLoop, 16);
  EXPECT_GE(coarse.sides, 6);
  EXPECT_NO_THROW(coarse.validate());
  const SweepOptions close = levelOfDetail(fabric, asked, 1e-4);
  EXPECT_EQ(close.samplesPerLoop, asked.samplesPerLoop);
  EXPECT_EQ(close.sides, asked.sides);
  SweepOptions spheres = asked;
  spheres.style = YarnStyle::Spheres;
  EXPECT_EQ(levelOfDetail(fabric, spheres, far.worldPerPixel(240)).samplesPerLoop,
            asked.samplesPerLoop);  // the paper's spheres stay where they are
}

// Across detail levels: zooming in from far away, the fabric goes from the impostor to the tube
// to plies and never back; plies are drawn exactly where they are kPlyMinPixels wide, the impostor
// exactly where impostorApplies; a tube asked stays a tube. Random yarns and fabric sizes.
TEST(Scene, DetailLevelFollowsThePixelSizeAcrossLevels) {
  std::mt19937 rng(test::testSeed(11));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    FabricSpec spec;
    spec.courses = 10 + static_cast<int>(150 * u01(rng));
    spec.wales = 10 + static_cast<int>(150 * u01(rng));
    spec.yarnStructure.plies = 2 + trial % 3;
    spec.loop.yarnDiameter *= 0.8 + 0.5 * u01(rng);
    const Fabric fabric(spec);
    SceneOptions options;
    options.detail = YarnDetail::Ply;
    const Scene tube = buildScene(fabric, SceneOptions{}, {});
    const int height = 200 + static_cast<int>(800 * u01(rng));
    const double plyDiameter =
        plyLayout(*spec.yarnStructure.plies, spec.loop.yarnDiameter).plyDiameter;
    int rank = -1;  // 0 impostor, 1 tube, 2 ply
    std::string seen;
    for (double zoom = 0.5; zoom < 400.0; zoom *= 1.25) {
      CameraOptions c;
      c.zoom = zoom;
      const Camera camera = frameBounds(tube.bounds, c, 4 * height / 3, height);
      const double perPixel = camera.worldPerPixel(height);
      const DetailLevel level = chooseDetailLevel(fabric, options, camera, height);
      const std::string where = "trial " + std::to_string(trial) + " " +
                                std::to_string(spec.courses) + "x" + std::to_string(spec.wales) +
                                " zoom " + std::to_string(zoom) + " ply " +
                                std::to_string(plyDiameter / perPixel) + " px";
      EXPECT_EQ(level.impostor, impostorApplies(fabric, camera, height)) << where;
      if (!level.impostor) {
        EXPECT_EQ(level.detail == YarnDetail::Ply, plyDiameter >= kPlyMinPixels * perPixel) << where;
        const SweepOptions lod = levelOfDetail(fabric, options.sweep, perPixel);
        EXPECT_EQ(level.sweep.samplesPerLoop, lod.samplesPerLoop) << where;
      }
      const int now = level.impostor ? 0 : level.detail == YarnDetail::Tube ? 1 : 2;
      EXPECT_GE(now, rank) << where << " after " << seen;
      rank = now;
      seen += std::to_string(now);
      // A tube asked is never drawn finer.
      EXPECT_NE(chooseDetailLevel(fabric, SceneOptions{}, camera, height).detail, YarnDetail::Ply);
    }
    EXPECT_EQ(rank, 2) << "close up, plies: " << seen;
  }
}

// The impostor of a fabric asked at ply detail is drawn from plies (each course's plies, with
// their tangents), not from the tube.
TEST(Scene, PlyImpostorTileIsBuiltFromPlies) {
  FabricSpec spec;
  spec.courses = spec.wales = 300;
  spec.yarnStructure.plies = 3;
  const Fabric fabric(spec);
  SceneOptions options;
  options.ambientOcclusion = false;
  const Scene tube = buildImpostorScene(fabric, options);
  options.detail = YarnDetail::Ply;
  const Scene plies = buildImpostorScene(fabric, options);
  ASSERT_TRUE(plies.impostor.has_value());
  for (const MeshBatch& b : tube.meshes) EXPECT_TRUE(b.tangents.empty());
  size_t pieces = 0;
  for (const MeshBatch& b : plies.meshes) {
    EXPECT_EQ(b.tangents.size(), b.mesh.positions.size());
    EXPECT_EQ(b.fibrePhase.size(), b.mesh.positions.size());
    ++pieces;
  }
  EXPECT_GT(pieces, 4u);  // a batch per course of the tile and its margins
  // Same tile, same fabric: the same extent within the plies' tubes' sides.
  EXPECT_EQ(plies.impostor->period, tube.impostor->period);
  EXPECT_EQ(plies.impostor->tileOrigin, tube.impostor->tileOrigin);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(plies.impostor->min[k], tube.impostor->min[k], 0.5 * spec.loop.yarnDiameter) << k;
    EXPECT_NEAR(plies.impostor->max[k], tube.impostor->max[k], 0.5 * spec.loop.yarnDiameter) << k;
  }
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A relaxed fabric's impostor tile is made of the loops the relaxation already found: the same
// meshes as a fabric given those displacements outright, and not a second relaxation (it was: the tile relaxed again, 0.18 s became 0.70 s). Without occlusion and at a coarse sweep
// the tile costs a small part of one relaxation, so a second one cannot hide in the time.
TEST(Scene, ImpostorTileUsesTheRelaxedCentrelineWithoutRelaxingAgain) {
  // Two relaxations take over six minutes unoptimised (asan preset); the release suite runs it.
  if (!test::kOptimizedBuild) GTEST_SKIP() << "relaxation too slow in an unoptimised build";
  FabricSpec spec;
  spec.courses = spec.wales = 200;
  spec.relax = true;
  auto start = std::chrono::steady_clock::now();
  const Fabric relaxed(spec);
  const double relaxSeconds = secondsSince(start);
  ASSERT_TRUE(relaxed.relaxation().has_value());
  ASSERT_FALSE(relaxed.relaxation()->movedPoints.empty()) << "the defaults should need relaxing";

  SceneOptions options;
  options.ambientOcclusion = false;
  options.sweep.samplesPerLoop = 16;
  options.sweep.sides = 6;
  start = std::chrono::steady_clock::now();
  const Scene tile = buildImpostorScene(relaxed, options);
  const double tileSeconds = secondsSince(start);

  FabricSpec given = spec;
  given.relax = false;
  given.dataPointDisplacements = relaxed.relaxation()->displacements;
  const Scene expected = buildImpostorScene(Fabric(given), options);
  ASSERT_TRUE(tile.impostor.has_value());
  ASSERT_EQ(tile.meshes.size(), expected.meshes.size());
  for (size_t k = 0; k < tile.meshes.size(); ++k) {
    EXPECT_EQ(tile.meshes[k].mesh.positions, expected.meshes[k].mesh.positions) << "mesh " << k;
    EXPECT_EQ(tile.meshes[k].instances.size(), expected.meshes[k].instances.size());
  }
  EXPECT_EQ(tile.impostor->tileOrigin, expected.impostor->tileOrigin);
  EXPECT_LT(tileSeconds, 0.3 * relaxSeconds)
      << "tile " << tileSeconds << " s against " << relaxSeconds << " s for the relaxation";
}

TEST(Scene, PathLinesStayVisibleOnTheBackground) {
  const Rgb cotton = kDefaultYarnColor;
  EXPECT_EQ(pathLineColor(cotton, {0.1F, 0.1F, 0.1F}), cotton);
  const Rgb onWhite = pathLineColor(cotton, {1, 1, 1});
  EXPECT_LT(onWhite.r + onWhite.g + onWhite.b, 0.5F);
  const Rgb onBlack = pathLineColor({0.05F, 0.05F, 0.1F}, {0, 0, 0});
  EXPECT_GT(onBlack.r + onBlack.g + onBlack.b, 2.5F);
}

TEST(Scene, PathViewHasEveryDataPoint) {
  SceneOptions options;
  options.view = View::Path;
  options.controlPolygon = true;
  const Fabric fabric(stripedSpec(3, 4));
  const Scene scene = buildScene(fabric, options, {});
  EXPECT_TRUE(scene.meshes.empty());
  const MarkerSet& data = scene.markers.back();
  EXPECT_EQ(data.positions.size(), 3u * (16u * 4u + 1u));
  EXPECT_EQ(data.color, kDataPointColor);
  ASSERT_EQ(scene.lines.size(), 2u);  // control polygons, centrelines
  EXPECT_EQ(scene.lines.back().first.size(), 3u);
  for (const Vec3f& p : data.positions) {
    EXPECT_TRUE((p.cast<double>().array() >= scene.bounds.min.array()).all()) << show(p.cast<double>());
    EXPECT_TRUE((p.cast<double>().array() <= scene.bounds.max.array()).all()) << show(p.cast<double>());
  }
}

// Occlusion is a fraction, a loop among neighbours is more occluded than the same loop alone,
// and the most occluded vertices sit where another yarn is close.
TEST(Occlusion, NeighboursOccludeAndOpenSidesDoNot) {
  std::mt19937 rng(test::testSeed(2));
  for (int trial = 0; trial < 3; ++trial) {
    FabricSpec spec;
    spec.loop = test::randomLoop(rng);
    spec.loop.yarnDiameter = std::min(spec.loop.yarnDiameter, 0.25 * spec.loop.loopWidth);
    spec.courses = spec.wales = 5;
    const Fabric fabric(spec);
    SweepOptions sweep;
    sweep.samplesPerLoop = 32;
    sweep.sides = 8;
    const TriangleMesh mesh = sweepLoop(fabric, spec.loop.yarnDiameter, sweep);
    OcclusionOptions alone;
    alone.courseReach = alone.waleReach = 0;
    const auto self = bakeLoopOcclusion(fabric, mesh, spec.loop.yarnDiameter, alone);
    const auto among = bakeLoopOcclusion(fabric, mesh, spec.loop.yarnDiameter);
    ASSERT_EQ(among.size(), mesh.vertexCount());
    double meanSelf = 0;
    double meanAmong = 0;
    for (size_t v = 0; v < among.size(); ++v) {
      EXPECT_GE(among[v], 0.0F);
      EXPECT_LE(among[v], 1.0F);
      EXPECT_LE(self[v], among[v] + 1e-6F) << "vertex " << v << " " << spec.loop;
      meanSelf += self[v];
      meanAmong += among[v];
    }
    EXPECT_GT(meanAmong, meanSelf + 0.02 * static_cast<double>(among.size())) << spec.loop;
    // Vertices facing away from the fabric (normal along ±z at the loop's outermost z) are open.
    size_t outer = 0;
    for (size_t v = 0; v < among.size(); ++v) {
      if (mesh.normals[v].z() > 0.95F &&
          mesh.positions[v].z() > static_cast<float>(spec.loop.thickness * 0.9)) {
        EXPECT_LT(among[v], 0.35F) << "vertex " << v << " at " << show(mesh.positions[v].cast<double>())
                                   << " " << spec.loop;
        ++outer;
      }
    }
    EXPECT_GT(outer, 0u) << spec.loop;
  }
}

// --- Rendered images ----------------------------------------------------------------------------

class Rendered : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = std::make_unique<OffscreenRenderer>(); }
  static void TearDownTestSuite() { renderer_.reset(); }

  static Rendering render(const Fabric& fabric, View view, CameraPreset preset, int width = 320,
                          int height = 240) {
    RenderOptions options;
    options.scene.view = view;
    options.scene.sweep.samplesPerLoop = 32;
    options.scene.sweep.sides = 10;
    options.camera.preset = preset;
    options.image.width = width;
    options.image.height = height;
    options.image.samples = 4;
    options.image.courseIds = true;
    Rendering r = renderer_->render(fabric, options);
    // KNITSIM_TEST_PNG_DIR=folder keeps every test image for a look.
    if (const char* dir = std::getenv("KNITSIM_TEST_PNG_DIR")) {
      const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
      writePng(std::filesystem::path(dir) / (std::string(info->name()) + "_" +
                                             std::to_string(++imageCount_) + ".png"),
               r.image);
    }
    return r;
  }
  static inline int imageCount_ = 0;

  static std::unique_ptr<OffscreenRenderer> renderer_;
};

std::unique_ptr<OffscreenRenderer> Rendered::renderer_;

struct Coverage {
  double covered = 0;  // fraction of pixels with yarn
  std::array<double, 2> parity{};  // fractions of the covered pixels on even and odd courses
};

Coverage coverage(const Image& image) {
  Coverage c;
  size_t covered = 0;
  std::array<size_t, 2> parity{};
  for (std::uint32_t id : image.courseIds) {
    if (id == 0) continue;
    ++covered;
    ++parity[(id - 1) % 2];
  }
  c.covered = static_cast<double>(covered) / static_cast<double>(image.courseIds.size());
  for (size_t k = 0; k < 2; ++k)
    c.parity[k] = covered == 0 ? 0 : static_cast<double>(parity[k]) / static_cast<double>(covered);
  return c;
}

TEST_F(Rendered, FabricCoversTheFrameWithBothStripes) {
  const Fabric fabric(stripedSpec(8, 8));
  const Rendering r = render(fabric, View::Fabric, CameraPreset::Front);
  EXPECT_EQ(r.statistics.instances, 64);
  EXPECT_EQ(r.statistics.meshesUploaded, 1);
  EXPECT_EQ(r.statistics.drawCalls, 1);
  const Coverage c = coverage(r.image);
  EXPECT_GT(c.covered, 0.25);
  EXPECT_LT(c.covered, 0.92);
  // Equal courses of equal yarns: each stripe colour covers about half of the yarn.
  EXPECT_NEAR(c.parity[0], 0.5, 0.12);
  // The pixel colours follow the course: red on even courses, blue on odd ones.
  size_t agree = 0;
  size_t covered = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      const std::uint32_t id = r.image.courseId(x, y);
      if (id == 0) continue;
      const Rgb px = r.image.color(x, y);
      const bool red = px.r > px.b;
      agree += (red == ((id - 1) % 2 == 0)) ? 1 : 0;
      ++covered;
    }
  EXPECT_GT(static_cast<double>(agree), 0.97 * static_cast<double>(covered));
  // The background is the background.
  const Rgb bg = ImageOptions{}.background;
  EXPECT_LT(colorDistance(r.image.color(0, 0), bg), 0.02F);
}

// Where two courses cross, the one with the larger z covers the crossing from the front and the
// other from the back. Crossings are found on the centrelines: points of course i+1 and of course
// i at (nearly) the same x, y.
TEST_F(Rendered, NearerYarnCoversTheCrossingFromEitherSide) {
  std::mt19937 rng(test::testSeed(3));
  for (int trial = 0; trial < 3; ++trial) {
    FabricSpec spec = stripedSpec(5, 5);
    spec.loop = test::randomLoop(rng);
    spec.loop.yarnDiameter = std::min(spec.loop.yarnDiameter, 0.2 * spec.loop.loopWidth);
    const Fabric fabric(spec);
    const double d = spec.loop.yarnDiameter;
    const int lower = 1;
    std::array<std::vector<Vec3>, 2> points;
    for (int k = 0; k < 2; ++k)
      for (int s = 0; s <= 3 * 300; ++s)
        points[static_cast<size_t>(k)].push_back(fabric.coursePoint(lower + k, 1.0 + s / 300.0));
    for (CameraPreset preset : {CameraPreset::Front, CameraPreset::Back}) {
      const Rendering r = render(fabric, View::Fabric, preset, 400, 400);
      const double facing = preset == CameraPreset::Front ? 1.0 : -1.0;
      int crossings = 0;
      int nearerShown = 0;
      int colourShown = 0;
      for (const Vec3& p : points[1])
        for (const Vec3& q : points[0]) {
          if ((p - q).head<2>().norm() > 0.15 * d || std::abs(p.z() - q.z()) < 0.5 * d) continue;
          // The nearer of the two, as seen by this camera.
          const bool upperNearer = facing * (p.z() - q.z()) > 0;
          const Vec3& nearer = upperNearer ? p : q;
          const Vec3 px = r.camera.project(nearer, r.image.width, r.image.height);
          const int x = static_cast<int>(px.x());
          const int y = static_cast<int>(px.y());
          ASSERT_TRUE(x >= 0 && x < r.image.width && y >= 0 && y < r.image.height) << show(nearer);
          const std::uint32_t expected = static_cast<std::uint32_t>(lower + (upperNearer ? 1 : 0)) + 1;
          ++crossings;
          nearerShown += r.image.courseId(x, y) == expected ? 1 : 0;
          // And the pixel has that course's stripe colour, not the other one's.
          const int mine = static_cast<int>(expected) - 1;
          const int other = mine == lower ? lower + 1 : lower;
          const Rgb c = r.image.color(x, y);
          colourShown += colorDistance(c, fabric.courseYarn(mine).color) <
                                 colorDistance(c, fabric.courseYarn(other).color)
                             ? 1
                             : 0;
        }
      const char* side = preset == CameraPreset::Front ? "front " : "back ";
      EXPECT_GT(crossings, 10) << side << spec.loop;
      EXPECT_GE(nearerShown, crossings * 9 / 10) << side << crossings << " crossings " << spec.loop;
      EXPECT_GE(colourShown, crossings * 9 / 10) << side << crossings << " crossings " << spec.loop;
    }
  }
}

TEST_F(Rendered, BackViewIsNotTheFrontView) {
  const Fabric fabric(stripedSpec(6, 6));
  const Rendering front = render(fabric, View::Fabric, CameraPreset::Front);
  const Rendering back = render(fabric, View::Fabric, CameraPreset::Back);
  // Mirror the back view so the same loops land on the same pixels, then compare which course
  // covers each pixel: the face shows the legs (V shapes), the back the heads and sinker arcs.
  size_t differ = 0;
  size_t both = 0;
  const int w = front.image.width;
  for (int y = 0; y < front.image.height; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint32_t a = front.image.courseId(x, y);
      const std::uint32_t b = back.image.courseId(w - 1 - x, y);
      if (a == 0 || b == 0) continue;
      ++both;
      differ += a != b ? 1 : 0;
    }
  ASSERT_GT(both, 1000u);
  EXPECT_GT(static_cast<double>(differ), 0.1 * static_cast<double>(both));
}

TEST_F(Rendered, PathViewIsALineDrawing) {
  const Fabric fabric(stripedSpec(2, 2));
  const Rendering r = render(fabric, View::Path, CameraPreset::Front, 480, 360);
  const Rgb bg = ImageOptions{}.background;
  // Stripes stay distinguishable as lines on the default background.
  ASSERT_EQ(pathLineColor(kRed, bg), kRed);
  ASSERT_EQ(pathLineColor(kBlue, bg), kBlue);
  int background = 0;
  int red = 0;
  int blue = 0;
  int dots = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) {
      const Rgb c = r.image.color(x, y);
      background += colorDistance(c, bg) < 0.03F ? 1 : 0;
      red += colorDistance(c, pathLineColor(kRed, bg)) < 0.1F ? 1 : 0;
      blue += colorDistance(c, pathLineColor(kBlue, bg)) < 0.1F ? 1 : 0;
      dots += colorDistance(c, kDataPointColor) < 0.1F ? 1 : 0;
    }
  const double pixels = r.image.width * r.image.height;
  EXPECT_GT(background / pixels, 0.85);  // mostly empty
  EXPECT_GT(red / pixels, 0.002);  // both centrelines drawn in their yarn's colour
  EXPECT_GT(blue / pixels, 0.002);
  EXPECT_GT(dots / pixels, 0.001);  // and the data points
  const Coverage c = coverage(r.image);
  EXPECT_LT(c.covered, 0.1);
  EXPECT_GT(c.covered, 0.005);
}

TEST_F(Rendered, LoopViewShowsOneLoop) {
  const Fabric fabric(stripedSpec(4, 4));
  const Rendering r = render(fabric, View::Loop, CameraPreset::Oblique);
  EXPECT_EQ(r.statistics.instances, 1);
  const Coverage c = coverage(r.image);
  EXPECT_GT(c.covered, 0.05);
  EXPECT_DOUBLE_EQ(c.parity[0], 1.0);  // course 0 only
}

// --- Impostor: loops a few pixels wide ---------------------------------------------------------

struct ImageSummary {
  double covered = 0;  // fraction of pixels that are not the background
  Rgb mean;            // over the whole image
  double redFraction = 0;   // of the covered pixels, clearly red
  double blueFraction = 0;  // of the covered pixels, clearly blue
  std::array<int, 4> extent{};  // first and last covered column, first and last covered row
};

ImageSummary summarize(const Image& image, const Rgb& background) {
  ImageSummary s;
  double r = 0, g = 0, b = 0;
  size_t covered = 0, red = 0, blue = 0;
  s.extent = {image.width, -1, image.height, -1};
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Rgb px = image.color(x, y);
      r += px.r;
      g += px.g;
      b += px.b;
      if (colorDistance(px, background) < 0.06F) continue;
      ++covered;
      s.extent = {std::min(s.extent[0], x), std::max(s.extent[1], x), std::min(s.extent[2], y),
                  std::max(s.extent[3], y)};
      red += px.r > px.b + 0.15F ? 1 : 0;
      blue += px.b > px.r + 0.15F ? 1 : 0;
    }
  const double pixels = static_cast<double>(image.width) * image.height;
  s.covered = static_cast<double>(covered) / pixels;
  s.mean = {static_cast<float>(r / pixels), static_cast<float>(g / pixels),
            static_cast<float>(b / pixels)};
  const double c = std::max<double>(1.0, static_cast<double>(covered));
  s.redFraction = static_cast<double>(red) / c;
  s.blueFraction = static_cast<double>(blue) / c;
  return s;
}

RenderOptions impostorOptions(int width, int height) {
  RenderOptions options;
  options.image.width = width;
  options.image.height = height;
  options.image.samples = 8;
  return options;
}

// The case: 400 × 400 loops at 1280 × 720 are a couple of pixels each, so one tile is
// drawn and repeated; the triangles are the tile's, not 160 000 loops'.
TEST_F(Rendered, TinyLoopsAreDrawnAsAnImpostor) {
  FabricSpec spec;
  spec.courses = spec.wales = 400;
  const Fabric fabric(spec);
  const Rendering r = renderer_->render(fabric, impostorOptions(1280, 720));
  EXPECT_TRUE(r.statistics.impostor);
  EXPECT_LT(r.statistics.triangles, 1'000'000);
  EXPECT_LT(r.statistics.instances, 400);
  const ImageSummary s = summarize(r.image, ImageOptions{}.background);
  EXPECT_GT(s.covered, 0.5);
  EXPECT_LT(s.covered, 0.8);  // the fabric ends where it ends: a background frame around it
  // Large loops keep their geometry, and so does a render that asks for every loop.
  spec.courses = spec.wales = 6;
  EXPECT_FALSE(renderer_->render(Fabric(spec), impostorOptions(320, 240)).statistics.impostor);
  spec.courses = spec.wales = 80;
  RenderOptions every = impostorOptions(320, 240);
  const Fabric small(spec);
  EXPECT_TRUE(renderer_->render(small, every).statistics.impostor);
  every.scene.impostor = false;
  EXPECT_FALSE(renderer_->render(small, every).statistics.impostor);
}

// The impostor and the loops themselves, same view and size: the same coverage and mean colour
// within a few per cent, front and back, plain and striped; stripes a few pixels wide keep both
// colours. The loops are drawn at the sweep the tile is drawn with (no coarsening).
TEST_F(Rendered, ImpostorMatchesTheLoopsItStandsFor) {
  std::mt19937 rng(test::testSeed(7));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Unoptimised (asan preset): one plain front and one striped back view instead of all four.
  const std::vector<int> trials = test::kOptimizedBuild ? std::vector<int>{0, 1, 2, 3}
                                                        : std::vector<int>{0, 3};
  for (const int trial : trials) {
    FabricSpec spec;
    spec.courses = 56 + static_cast<int>(16 * u01(rng));
    spec.wales = 56 + static_cast<int>(16 * u01(rng));
    spec.loop.thickness *= 0.8 + 0.4 * u01(rng);
    const bool striped = trial % 2 == 1;
    if (striped) spec.courseColors = {kRed, kRed, kRed, kRed, kBlue, kBlue, kBlue, kBlue};
    const Fabric fabric(spec);
    RenderOptions options = impostorOptions(320, 240);
    options.scene.sweep.samplesPerLoop = 32;
    options.scene.sweep.sides = 10;
    options.camera.preset = trial < 2 ? CameraPreset::Front : CameraPreset::Back;
    const Rendering tile = renderer_->render(fabric, options);
    options.scene.adaptiveDetail = false;
    const Rendering loops = renderer_->render(fabric, options);
    const std::string where = "trial " + std::to_string(trial) + ": " +
                              std::to_string(spec.courses) + "x" + std::to_string(spec.wales) +
                              " T " + std::to_string(spec.loop.thickness) +
                              (striped ? " striped" : " plain") + (trial < 2 ? " front" : " back");
    ASSERT_TRUE(tile.statistics.impostor) << where;
    ASSERT_FALSE(loops.statistics.impostor) << where;
    const ImageSummary a = summarize(tile.image, options.image.background);
    const ImageSummary b = summarize(loops.image, options.image.background);
    // Blurred by the tile's mipmaps, fewer pixels are quite the background.
    EXPECT_NEAR(a.covered, b.covered, 0.07) << where;
    for (size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(a.extent[k], b.extent[k], 2) << where << " side " << k;
    EXPECT_NEAR(a.mean.r, b.mean.r, 0.03) << where;
    EXPECT_NEAR(a.mean.g, b.mean.g, 0.03) << where;
    EXPECT_NEAR(a.mean.b, b.mean.b, 0.03) << where;
    if (striped) {
      EXPECT_GT(a.redFraction, 0.25) << where;
      EXPECT_GT(a.blueFraction, 0.25) << where;
      EXPECT_NEAR(a.redFraction, b.redFraction, 0.1) << where;
    }
  }
}

// The impostor of a fabric asked at ply detail is drawn from plies and stands for the plies as
// the tube's impostor stands for the tube: the same mean colour within 0.03 a channel, the
// coverage within 0.12 (the plies are under a pixel here, and the tile's mipmaps blur the gaps).
TEST_F(Rendered, PlyImpostorMatchesThePliesItStandsFor) {
  FabricSpec spec;
  spec.courses = spec.wales = 48;
  spec.yarnStructure.plies = 3;
  spec.courseColors = {kRed, kRed, kBlue, kBlue};
  const Fabric fabric(spec);
  RenderOptions options = impostorOptions(320, 240);
  options.scene.detail = YarnDetail::Ply;
  options.scene.sweep.samplesPerLoop = 16;
  options.scene.sweep.sides = 8;
  const Rendering tile = renderer_->render(fabric, options);
  ASSERT_TRUE(tile.statistics.impostor);
  EXPECT_EQ(tile.detail, YarnDetail::Ply);
  options.scene.adaptiveDetail = false;  // every loop, as plies
  const Rendering loops = renderer_->render(fabric, options);
  ASSERT_FALSE(loops.statistics.impostor);
  EXPECT_EQ(loops.detail, YarnDetail::Ply);
  const ImageSummary a = summarize(tile.image, options.image.background);
  const ImageSummary b = summarize(loops.image, options.image.background);
  EXPECT_NEAR(a.mean.r, b.mean.r, 0.03);
  EXPECT_NEAR(a.mean.g, b.mean.g, 0.03);
  EXPECT_NEAR(a.mean.b, b.mean.b, 0.03);
  EXPECT_NEAR(a.covered, b.covered, 0.12);
  EXPECT_GT(a.redFraction, 0.25);
  EXPECT_GT(a.blueFraction, 0.25);
}

// Several renderers in one process, as the Python module will have: each draws in its own
// context whatever was current before, and destroying one leaves the others drawing the same
// pictures (it was: the first destructor terminated the shared EGL display, and render()
// drew in whichever context was current).
TEST(Renderers, SeveralInOneProcessEachDrawsAndOneGoingLeavesTheOthers) {
  const Fabric striped(stripedSpec(8, 8));
  FabricSpec plainSpec;
  plainSpec.courses = plainSpec.wales = 5;
  const Fabric plain(plainSpec);
  RenderOptions options;
  options.scene.sweep.samplesPerLoop = 32;
  options.scene.sweep.sides = 10;
  options.image.width = 160;
  options.image.height = 120;
  options.image.samples = 4;
  options.image.courseIds = true;

  auto a = std::make_unique<OffscreenRenderer>();
  const Image stripedAlone = a->render(striped, options).image;
  auto b = std::make_unique<OffscreenRenderer>();
  const Image plainAlone = b->render(plain, options).image;
  ASSERT_NE(stripedAlone.rgba, plainAlone.rgba);
  // Interleaved, each keeps its own scene in its own context.
  EXPECT_EQ(a->render(striped, options).image.rgba, stripedAlone.rgba);
  EXPECT_EQ(b->render(plain, options).image.rgba, plainAlone.rgba);
  a.reset();
  const Rendering after = b->render(plain, options);
  EXPECT_EQ(after.image.rgba, plainAlone.rgba) << "the survivor's picture changed";
  EXPECT_GT(coverage(after.image).covered, 0.3);
  // And a new one beside the survivor, then the survivor going first.
  auto c = std::make_unique<OffscreenRenderer>();
  EXPECT_EQ(c->render(striped, options).image.rgba, stripedAlone.rgba);
  b.reset();
  EXPECT_EQ(c->render(striped, options).image.rgba, stripedAlone.rgba);
}

// A framebuffer the driver refuses while the impostor is drawn: RenderError, and the tile's
// texture is freed with it (it was: it leaked); the renderer still draws afterwards.
TEST_F(Rendered, RefusedImpostorFramebufferLeavesNoTexture) {
  FabricSpec spec;
  spec.courses = spec.wales = 80;
  const Fabric fabric(spec);
  const RenderOptions options = impostorOptions(320, 240);
  const Rendering good = renderer_->render(fabric, options);
  ASSERT_TRUE(good.statistics.impostor);
  const long textures = testing::liveTextures();
  for (const char* which : {"impostor texture", "impostor tile"}) {
    testing::failFramebufferCheck(which);
    EXPECT_THROW((void)renderer_->render(fabric, options), RenderError) << which;
    EXPECT_EQ(testing::liveTextures(), textures) << "a texture left behind by a refused " << which;
  }
  testing::failFramebufferCheck("");
  EXPECT_EQ(renderer_->render(fabric, options).image.rgba, good.image.rgba);
}

// --- The command --------------------------------------------------------------------------------

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

TEST(RenderCommand, WritesAPngOfTheAskedSize) {
  const auto dir = std::filesystem::temp_directory_path() / ("knitsim_render_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto out = dir / "f.png";
  auto r = knitsim("render '" + out.string() + "' -m 3 -n 3 --width 96 --height 64 --camera oblique");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string png = test::readFile(out);
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto be32 = [&](size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 96u);  // IHDR width
  EXPECT_EQ(be32(20), 64u);  // IHDR height
  // Bad input: exit 2 with the field named, and no file left behind.
  r = knitsim("render '" + (dir / "g.png").string() + "' --background '#12345'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("background"), std::string::npos) << r.err;
  r = knitsim("render '" + (dir / "g.png").string() + "' --width 0");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("width"), std::string::npos) << r.err;
  for (const char* option : {"--shadows", "--grooves"}) {
    r = knitsim("render '" + (dir / "g.png").string() + "' " + option + " maybe");
    EXPECT_EQ(r.exitCode, 2) << option;
    EXPECT_NE(r.err.find(option + 2), std::string::npos) << r.err;
  }
  r = knitsim("render '" + (dir / "g.png").string() + "' -m 2 -n 2 --width 64 --height 48 --shadows off --grooves off");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::filesystem::remove(dir / "g.png");
  r = knitsim("render '" + (dir / "g.jpg").string() + "'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "g.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace knitsim::render
