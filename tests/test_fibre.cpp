// Fibre detail: fibre curves on the ply surface at the fibre twist and its direction, hairs as a
// Poisson process of the hairiness with exponential lengths, ribbons, the hairs outside the yarn's
// body on a yarn board, front and back depth order with fibres drawn, glTF with TANGENT and
// KHR_materials_sheen through the glTF-Validator, BCC curves read back, and bad input.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <unistd.h>

#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/io/curves.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/render/render_error.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/surface/fibre.hpp"
#include "knitsim/surface/ply.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using std::numbers::pi;
using test::kOptimizedBuild;

FabricSpec yarnSpec(int plies, double twist, TwistDirection direction) {
  FabricSpec spec;
  spec.courses = spec.wales = 1;
  spec.yarnStructure.plies = plies;
  spec.yarnStructure.twist = twist;
  spec.yarnStructure.direction = direction;
  return spec;
}

// Distance from p to the polyline's nearest segment.
double distanceToPolyline(const Vec3& p, const std::vector<Vec3>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const Vec3 a = line[k];
    const Vec3 ab = line[k + 1] - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-30), 0.0, 1.0);
    best = std::min(best, (p - (a + t * ab)).norm());
  }
  return best;
}

// --- Geometry (no GL) ----------------------------------------------------------------------------

// On curved loops of random shape, every fibre point lies on a ply's surface: at R ± df/2 from the
// nearest ply centreline (it dives to R - df/2 and lies on top at R + df/2), plus the polyline's
// sag.
TEST(FibreGeometry, FibresLieOnThePlySurface) {
  std::mt19937 rng(test::testSeed(31));
  std::uniform_real_distribution<double> twist(300.0, 1200.0);
  const int trials = kOptimizedBuild ? 6 : 2;
  for (int trial = 0; trial < trials; ++trial) {
    FabricSpec spec;
    spec.courses = 2;
    spec.wales = 2;
    spec.loop = test::randomLoop(rng);
    spec.loop.yarnDiameter = std::min(spec.loop.yarnDiameter, 0.2 * spec.loop.loopWidth);
    spec.yarnStructure.plies = 1 + trial % 3;
    spec.yarnStructure.twist = std::min(twist(rng), 500.0 / spec.loop.yarnDiameter);
    const Fabric fabric(spec);
    const ResolvedYarn yarn = resolveYarnStructure(spec);
    const FibreStructure st = fibreStructure(spec, yarn, spec.loop.yarnDiameter);
    const CourseFibres f = courseFibres(fabric, 1, 0, SweepOptions{}, yarn);
    const int perLoop = fibreSamplesPerLoop(st, yarn.twistPerMetre / 1000.0,
                                            courseLoopLength(fabric, 1, 0), SweepOptions{}.samplesPerLoop);
    const CourseYarnFrames laid = courseYarnFrames(fabric, 1, 0, perLoop, yarn);
    const PlyCentrelines lines =
        plyCentrelines(laid.frames, frameArcLengths(laid.frames), laid.layout, laid.twist);
    const double radius = 0.5 * laid.layout.plyDiameter;
    const FibreCurves& c = f.fibres.fibres;
    ASSERT_GT(c.curveCount(), 10u) << spec.loop;
    const size_t step = std::max<size_t>(1, c.points.size() / 400);
    for (size_t k = 0; k < c.points.size(); k += step) {
      // The ply it lies on: plies wound at a steep helix angle come closer than dp to each other
      // (their sections are round in their own normal planes), so the nearest centreline may be
      // a neighbour's.
      double fromAxis = std::numeric_limits<double>::infinity();
      for (const auto& line : lines.points) {
        const double dist = distanceToPolyline(c.points[k].cast<double>(), line);
        if (std::abs(dist - radius) < std::abs(fromAxis - radius)) fromAxis = dist;
      }
      EXPECT_NEAR(fromAxis, radius, 0.5 * st.fibreDiameter + 0.03 * radius)
          << "point " << k << " plies " << yarn.plies << " " << spec.loop;
      EXPECT_GE(c.coverage[k], 0.0F);
      EXPECT_LE(c.coverage[k], 1.0F);
    }
  }
}

// On a straight single along x seen from the front (+z), the fibres on the front run '\' for Z
// and '/' for S (ISO 2 held horizontally), at the helix angle atan(2π ρ Tf) of their radius ρ.
TEST(FibreGeometry, FibresFollowTheTwistDirectionAtTheHelixAngle) {
  std::mt19937 rng(test::testSeed(32));
  std::uniform_real_distribution<double> twist(300.0, 1500.0);
  for (int trial = 0; trial < 6; ++trial) {
    const double tpm = twist(rng);
    for (const TwistDirection dir : {TwistDirection::S, TwistDirection::Z}) {
      const FabricSpec spec = yarnSpec(1, tpm, dir);
      const Fabric fabric(spec);
      const YarnFibres f = straightYarnFibres(fabric, 3.0);
      const FibreStructure st =
          fibreStructure(spec, resolveYarnStructure(spec), spec.loop.yarnDiameter);
      EXPECT_EQ(st.direction, dir);
      const double radius = 0.5 * spec.loop.yarnDiameter;
      double slopeSum = 0.0;
      int front = 0;
      for (size_t k = 0; k < f.fibres.points.size(); ++k) {
        if (f.fibres.normals[k].z() < 0.95F) continue;  // on the front
        const Vec3f& t = f.fibres.tangents[k];
        const double slope = t.y() / t.x();
        const double rho = std::hypot(f.fibres.points[k].y(), f.fibres.points[k].z());
        // Within the helix angles of the radii the drawn fibre spans.
        EXPECT_GT(std::abs(slope), 0.9 * 2 * pi * std::min(rho, radius - 0.5 * st.fibreDiameter) * tpm / 1000.0);
        EXPECT_LT(std::abs(slope), 1.1 * 2 * pi * rho * tpm / 1000.0);
        slopeSum += slope;
        ++front;
      }
      ASSERT_GT(front, 50) << tpm;
      if (dir == TwistDirection::Z) EXPECT_LT(slopeSum, 0.0) << "Z should run '\\', twist " << tpm;
      else EXPECT_GT(slopeSum, 0.0) << "S should run '/', twist " << tpm;
    }
  }
}

// A plied yarn's singles are twisted the other way to the ply twist, at the preset's singles
// factor on the singles' count.
TEST(FibreGeometry, PliedSinglesTurnTheOtherWay) {
  for (const TwistDirection dir : {TwistDirection::S, TwistDirection::Z}) {
    FabricSpec spec = yarnSpec(2, 500.0, dir);
    spec.yarnStructure.preset = "worsted-wool";
    const ResolvedYarn yarn = resolveYarnStructure(spec);
    const FibreStructure st = fibreStructure(spec, yarn, spec.loop.yarnDiameter);
    EXPECT_NE(st.direction, dir);
    const double singlesTex = yarn.tex / 2.0;
    EXPECT_NEAR(st.twistPerMm, 80.0 * std::sqrt(1000.0 / singlesTex) / 1000.0, 1e-9);
    EXPECT_EQ(st.outsideDirection, dir);
  }
}

// Hairs are a Poisson process: the count over L mm is within 4 standard deviations (sqrt(h L)) of
// h L; their lengths are exponential with the asked mean (the chord base to tip is the length
// times 1 to 1.17 for the bend); none when hairiness is 0.
TEST(FibreHairs, CountPerMmMatchesTheHairinessAndLengthsTheMean) {
  std::mt19937 rng(test::testSeed(33));
  std::uniform_real_distribution<double> hairiness(0.5, 8.0), mean(0.3, 3.0);
  const double length = kOptimizedBuild ? 60.0 : 20.0;
  const std::vector<Frame> frames = straightYarnFrames(length, 400);
  for (int trial = 0; trial < 8; ++trial) {
    FibreStructure st;
    st.drawnFibresPerPly = 1;
    st.plyDiameter = st.yarnDiameter = 0.2;
    st.fibreDiameter = 0.01;
    st.migrationPeriod = 3.0;
    st.twistPerMm = st.outsideTwistPerMm = 0.7;
    st.hairiness = hairiness(rng);
    st.hairLengthMm = mean(rng);
    const YarnFibres f =
        fibresAlongFrames(frames, plyLayout(1, 0.2), PlyTwist{0.7, TwistDirection::Z, 0.0}, st,
                          static_cast<std::uint64_t>(trial) + 99);
    const double expected = st.hairiness * length;
    const auto n = static_cast<double>(f.hairs.curveCount());
    EXPECT_NEAR(n, expected, 4.0 * std::sqrt(expected))
        << "hairiness " << st.hairiness << " over " << length << " mm";
    double chord = 0.0;
    for (size_t c = 0; c < f.hairs.curveCount(); ++c) {
      const Vec3f base = f.hairs.points[f.hairs.first[c]];
      const Vec3f tip = f.hairs.points[f.hairs.first[c] + f.hairs.count[c] - 1];
      chord += (tip - base).norm();
      // Hairs start on the envelope and leave it.
      EXPECT_NEAR(std::hypot(base.y(), base.z()), 0.1, 1e-4);
      EXPECT_GE(std::hypot(tip.y(), tip.z()), 0.1 - 1e-4);
    }
    chord /= std::max(1.0, n);
    const double spread = 4.0 / std::sqrt(std::max(1.0, n));  // the exponential's sd is its mean
    EXPECT_GT(chord, st.hairLengthMm * (1.0 - spread)) << "mean length " << st.hairLengthMm;
    EXPECT_LT(chord, 1.17 * st.hairLengthMm * (1.0 + spread)) << "mean length " << st.hairLengthMm;
    // The same seed gives the same hairs.
    const YarnFibres again =
        fibresAlongFrames(frames, plyLayout(1, 0.2), PlyTwist{0.7, TwistDirection::Z, 0.0}, st,
                          static_cast<std::uint64_t>(trial) + 99);
    EXPECT_EQ(again.hairs.points, f.hairs.points);
    st.hairiness = 0.0;
    EXPECT_EQ(fibresAlongFrames(frames, plyLayout(1, 0.2), PlyTwist{0.7, TwistDirection::Z, 0.0}, st, 1)
                  .hairs.curveCount(),
              0u);
  }
}

// Ribbons: two vertices a point, a fibre diameter apart across the curve; two triangles a segment,
// facing the curve's normal.
TEST(FibreRibbons, TwoTrianglesASegmentAFibreWide) {
  FabricSpec spec = yarnSpec(2, 600.0, TwistDirection::S);
  const YarnFibres f = straightYarnFibres(Fabric(spec), 2.0);
  const TriangleMesh m = fibreRibbons(f.fibres);
  ASSERT_EQ(m.positions.size(), 2 * f.fibres.points.size());
  ASSERT_EQ(m.triangleCount(), 2 * f.fibres.segmentCount());
  for (size_t k = 0; k < f.fibres.points.size(); ++k)
    ASSERT_NEAR((m.positions[2 * k + 1] - m.positions[2 * k]).norm(), f.fibres.width, 1e-6);
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3f a = m.positions[m.indices[3 * t]];
    const Vec3f n = (m.positions[m.indices[3 * t + 1]] - a).cross(m.positions[m.indices[3 * t + 2]] - a);
    if (n.norm() < 1e-12F) continue;
    ASSERT_GT(n.dot(m.normals[m.indices[3 * t]]), 0.0F) << "triangle " << t;
  }
}

// --- Rendered (llvmpipe) ------------------------------------------------------------------------

class FibreRendered : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!renderer_) {
      try {
        renderer_ = std::make_unique<render::OffscreenRenderer>();
      } catch (const render::RenderError& e) {
        GTEST_SKIP() << "no OpenGL context here: " << e.what();
      }
    }
  }
  static void TearDownTestSuite() { renderer_.reset(); }
  static void keep(const render::Image& image) {
    if (const char* dir = std::getenv("KNITSIM_TEST_PNG_DIR")) {
      const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
      render::writePng(fs::path(dir) / (std::string(info->name()) + "_" + std::to_string(++count_) + ".png"),
                       image);
    }
  }
  static inline int count_ = 0;
  static inline std::unique_ptr<render::OffscreenRenderer> renderer_;
};

double luminance(const Rgb& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// On the yarn board, pixels lit outside the yarn's body (more than 2 pixels beyond d/2 from the
// axis) are hairs: none at hairiness 0, many at the default ring-cotton 3 a mm.
TEST_F(FibreRendered, HairsShowOutsideTheYarnOnlyWhenHairy) {
  size_t outside[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    FabricSpec spec;
    spec.courses = spec.wales = 1;
    if (k == 0) spec.yarnStructure.hairiness = 0.0;
    const Fabric fabric(spec);
    render::RenderOptions options;
    options.scene.view = render::View::Yarn;
    options.scene.detail = YarnDetail::Fibre;
    options.scene.yarnLength = 5.0;
    options.image.width = 640;
    options.image.height = 320;
    options.image.samples = 4;
    options.image.background = Rgb{0.07F, 0.07F, 0.07F};
    const render::Rendering r = renderer_->render(fabric, options);
    keep(r.image);
    EXPECT_EQ(r.detail, YarnDetail::Fibre);
    const double d = spec.loop.yarnDiameter;
    const Vec3 top = r.camera.project(Vec3(2.5, d / 2, 0.0), r.image.width, r.image.height);
    const Vec3 bottom = r.camera.project(Vec3(2.5, -d / 2, 0.0), r.image.width, r.image.height);
    const Vec3 front = r.camera.project(Vec3(2.5, d / 2, d / 2), r.image.width, r.image.height);
    const double upper = std::min({top.y(), bottom.y(), front.y()}) - 2.0;
    const double lower = std::max({top.y(), bottom.y(),
                                   r.camera.project(Vec3(2.5, -d / 2, d / 2), r.image.width, r.image.height).y()}) + 2.0;
    const double background = luminance(options.image.background);
    for (int y = 0; y < r.image.height; ++y) {
      if (y > upper && y < lower) continue;
      for (int x = 0; x < r.image.width; ++x)
        outside[k] += luminance(r.image.color(x, y)) > background + 0.08 ? 1u : 0u;
    }
  }
  EXPECT_EQ(outside[0], 0u) << "lit pixels outside a hairless yarn";
  EXPECT_GT(outside[1], 200u) << "hair pixels outside the default yarn";
}

// As at tube detail: where two courses' centrelines cross, the nearer covers the crossing (course
// ids and colour), from the front and from the back, with fibres and hairs drawn (hairs of other
// courses may cross a few).
TEST_F(FibreRendered, NearerYarnCoversTheCrossingFromEitherSide) {
  const Rgb red{0.80F, 0.12F, 0.10F}, blue{0.10F, 0.25F, 0.85F};
  const auto distance = [](const Rgb& a, const Rgb& b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
  };
  std::mt19937 rng(test::testSeed(34));
  const int trials = kOptimizedBuild ? 2 : 1;
  for (int trial = 0; trial < trials; ++trial) {
    FabricSpec spec;
    // Two courses: a third would cover some of their crossings from the back where loops are
    // tall (H over C above 2), and share a colour with one of them.
    spec.courses = 2;
    spec.wales = 4;
    spec.courseColors = {red, blue};
    spec.loop = test::randomLoop(rng);
    spec.loop.yarnDiameter = std::min(spec.loop.yarnDiameter, 0.2 * spec.loop.loopWidth);
    // Thick enough that the courses cross a yarn diameter apart in z somewhere.
    spec.loop.thickness = std::max(spec.loop.thickness, 3.0 * spec.loop.yarnDiameter);
    spec.yarnStructure.plies = 1 + trial % 2;
    const Fabric fabric(spec);
    const double d = spec.loop.yarnDiameter;
    std::array<std::vector<Vec3>, 2> points;
    for (int k = 0; k < 2; ++k)
      for (int s = 0; s <= 2 * 300; ++s)
        points[static_cast<size_t>(k)].push_back(fabric.coursePoint(k, 1.0 + s / 300.0));
    for (const render::CameraPreset preset : {render::CameraPreset::Front, render::CameraPreset::Back}) {
      render::RenderOptions options;
      options.scene.detail = YarnDetail::Fibre;
      options.camera.preset = preset;
      options.image.width = options.image.height = 400;
      options.scene.sweep.sides = 12;
      options.image.samples = 4;
      options.image.courseIds = true;
      const render::Rendering r = renderer_->render(fabric, options);
      keep(r.image);
      ASSERT_EQ(r.detail, YarnDetail::Fibre) << spec.loop;
      options.scene.detail = YarnDetail::Ply;
      const render::Rendering plied = renderer_->render(fabric, options);
      options.scene.detail = YarnDetail::Tube;
      const render::Rendering tube = renderer_->render(fabric, options);
      const double facing = preset == render::CameraPreset::Front ? 1.0 : -1.0;
      // At each crossing: does the nearer course's id, and its colour, show?
      struct Shown {
        int crossings = 0, nearer = 0, colour = 0;
      };
      const auto shown = [&](const render::Rendering& at) {
        Shown out;
        for (const Vec3& p : points[1])
          for (const Vec3& q : points[0]) {
            if ((p - q).head<2>().norm() > 0.15 * d || std::abs(p.z() - q.z()) < 0.5 * d) continue;
            const bool upperNearer = facing * (p.z() - q.z()) > 0;
            const Vec3 px = at.camera.project(upperNearer ? p : q, at.image.width, at.image.height);
            const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
            if (x < 0 || x >= at.image.width || y < 0 || y >= at.image.height) continue;
            const int mine = upperNearer ? 1 : 0;
            ++out.crossings;
            out.nearer += at.image.courseId(x, y) == static_cast<std::uint32_t>(mine + 1) ? 1 : 0;
            const Rgb c = at.image.color(x, y);
            out.colour += distance(c, fabric.courseYarn(mine).color) <
                                  distance(c, fabric.courseYarn(1 - mine).color)
                              ? 1
                              : 0;
          }
        return out;
      };
      const Shown fibre = shown(r);
      // Against the plies the fibres lie on (drawn the same with or without them); on thick,
      // interpenetrating yarns the plies themselves can miss a few crossings the tube shows.
      const Shown plain = shown(plied);
      if (std::getenv("KNITSIM_TEST_VERBOSE"))
        std::printf("%splies %d: fibre %d, ply %d, tube %d of %d\n", preset == render::CameraPreset::Front ? "front " : "back ",
                    *spec.yarnStructure.plies, fibre.nearer, plain.nearer, shown(tube).nearer, fibre.crossings);
      const char* side = preset == render::CameraPreset::Front ? "front " : "back ";
      EXPECT_GT(fibre.crossings, 10) << side << spec.loop;
      // As the tube's test asks (nine in ten), or within 3 % of what ply detail shows.
      const auto enough = [&](int got, int tubeGot) {
        return got >= std::min(fibre.crossings * 9 / 10, tubeGot - fibre.crossings * 3 / 100);
      };
      EXPECT_TRUE(enough(fibre.nearer, plain.nearer))
          << side << "plies " << *spec.yarnStructure.plies << ": " << fibre.nearer << " of " << fibre.crossings << " crossings show the nearer course (ply detail "
          << plain.nearer << ") " << spec.loop;
      EXPECT_TRUE(enough(fibre.colour, plain.colour))
          << side << fibre.colour << " of " << fibre.crossings << " crossings show its colour (ply detail "
          << plain.colour << ") " << spec.loop;
      // Coverage: the plies and their fibres cover about what the tube covers (the plies leave
      // gaps between them; the fibres lie a little outside them and are drawn at least a pixel
      // wide, which on a yarn a few pixels across adds up to a quarter).
      const auto covered = [](const render::Image& im) {
        size_t n = 0;
        for (const std::uint32_t id : im.courseIds) n += id != 0 ? 1u : 0u;
        return static_cast<double>(n);
      };
      EXPECT_GT(covered(r.image), 0.8 * covered(tube.image)) << side << spec.loop;
      EXPECT_LT(covered(r.image), 1.25 * covered(tube.image)) << side << spec.loop;
    }
  }
}

// Scene without GL: fibre detail holds the plies and one fibre set a yarn piece.
TEST(FibreScene, OneFibreSetAYarnPieceOverThePlies) {
  FabricSpec spec;
  spec.courses = 3;
  spec.wales = 2;
  spec.yarnStructure.plies = 2;
  const Fabric fabric(spec);
  render::SceneOptions options;
  options.detail = YarnDetail::Fibre;
  const render::Scene scene = render::buildScene(fabric, options, Rgb{0.0F, 0.0F, 0.0F});
  ASSERT_EQ(scene.fibres.size(), 3u);
  ASSERT_EQ(scene.meshes.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(scene.fibres[k].course, k);
    EXPECT_GT(scene.fibres[k].curves.fibres.curveCount(), 0u);
    EXPECT_GT(scene.fibres[k].curves.hairs.curveCount(), 0u);
  }
  options.detail = YarnDetail::Ply;
  EXPECT_TRUE(render::buildScene(fabric, options, Rgb{0.0F, 0.0F, 0.0F}).fibres.empty());
}

// --- Files and the command line -----------------------------------------------------------------

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("knitsim_fibre_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(std::rand()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string knitsim() { return std::string("'") + KNITSIM_EXE + "'"; }

// The JSON chunk of a GLB.
nlohmann::json glbJson(const fs::path& file) {
  const std::string bytes = test::readFile(file);
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return nlohmann::json::parse(bytes.substr(20, length));
}

TEST(FibreExport, GlbWithTangentsAndSheenPassesTheValidator) {
  TempDir dir;
  const fs::path glb = dir.path / "fibre.glb";
  const auto r = test::runCommand(knitsim() + " export '" + glb.string() +
                                  "' -m 2 -n 2 --detail fibre --yarn-preset worsted-wool");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json doc = glbJson(glb);
  ASSERT_TRUE(doc.contains("extensionsUsed"));
  EXPECT_NE(std::find(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end(), "KHR_materials_sheen"),
            doc["extensionsUsed"].end());
  for (const auto& m : doc["materials"]) EXPECT_TRUE(m["extensions"].contains("KHR_materials_sheen")) << m;
  // Plies and fibre ribbons: every primitive has a TANGENT, a VEC4.
  int fibreMeshes = 0;
  for (const auto& mesh : doc["meshes"]) {
    fibreMeshes += mesh["name"].get<std::string>().ends_with("_fibres") ? 1 : 0;
    const auto& attributes = mesh["primitives"][0]["attributes"];
    ASSERT_TRUE(attributes.contains("TANGENT")) << mesh["name"];
    EXPECT_EQ(doc["accessors"][attributes["TANGENT"].get<size_t>()]["type"], "VEC4");
  }
  EXPECT_EQ(fibreMeshes, 2);
  const auto v = test::runCommand("node '" + std::string(KNITSIM_SOURCE_DIR) +
                                  "/tools/gltf-validator/validate.mjs' '" + glb.string() + "'");
  ASSERT_EQ(v.exitCode, 0) << "glTF-Validator: " << v.err << v.out.substr(0, 4000);
  const nlohmann::json report = nlohmann::json::parse(v.out);
  EXPECT_EQ(report["issues"]["numErrors"], 0) << report.dump(1);
  EXPECT_GT(report["info"]["totalVertexCount"].get<int>(), 0);
  // The other mesh formats carry the ribbons too: more than the plies alone.
  for (const char* ext : {".ply", ".obj"}) {
    const fs::path fibre = dir.path / (std::string("fibre") + ext);
    const fs::path ply = dir.path / (std::string("ply") + ext);
    ASSERT_EQ(test::runCommand(knitsim() + " export '" + fibre.string() + "' -m 2 -n 2 --detail fibre").exitCode, 0);
    ASSERT_EQ(test::runCommand(knitsim() + " export '" + ply.string() + "' -m 2 -n 2 --detail ply").exitCode, 0);
    EXPECT_GT(fs::file_size(fibre), fs::file_size(ply) * 3 / 2) << ext;
  }
}

// The curves as BCC, read back: the fibres and hairs of every yarn piece, point for point; and the
// command's file reads back as curves within the fabric.
TEST(FibreExport, BccCurvesReadBack) {
  FabricSpec spec;
  spec.courses = 2;
  spec.wales = 3;
  spec.yarnStructure.plies = 2;
  std::vector<FibreCurves> sets;
  std::vector<std::vector<Vec3f>> expected;
  for (const CourseFibres& f : fabricFibres(Fabric(spec), SweepOptions{}))
    for (const FibreCurves* set : {&f.fibres.fibres, &f.fibres.hairs}) {
      sets.push_back(*set);
      for (size_t c = 0; c < set->curveCount(); ++c)
        expected.emplace_back(set->points.begin() + set->first[c],
                              set->points.begin() + set->first[c] + set->count[c]);
    }
  std::stringstream file;
  writeBcc(file, sets);
  const std::string bytes = file.str();
  // The header: the sign, 4-byte types, polylines, three dimensions, y up, the counts.
  ASSERT_GT(bytes.size(), kBccHeaderBytes);
  EXPECT_EQ(bytes.substr(0, 8), std::string("BCC\x44PL\x03\x01", 8));
  std::uint64_t curveCount = 0;
  std::memcpy(&curveCount, bytes.data() + 8, 8);
  EXPECT_EQ(curveCount, expected.size());
  const std::vector<std::vector<Vec3f>> curves = readBcc(file);
  ASSERT_EQ(curves.size(), expected.size());
  EXPECT_TRUE(curves == expected) << "the points read back differ from those written";
  std::istringstream broken(bytes.substr(0, 70));
  EXPECT_THROW((void)readBcc(broken), InvalidInputError);

  TempDir dir;
  const fs::path bcc = dir.path / "fibres.bcc";
  const auto r = test::runCommand(knitsim() + " export '" + bcc.string() +
                                  "' -m 2 -n 3 --detail fibre --plies 2 --hairiness 0");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(bcc, std::ios::binary);
  const std::vector<std::vector<Vec3f>> written = readBcc(in);
  ASSERT_GT(written.size(), 100u);
  const Fabric fabric(spec);
  const double margin = fabric.loop().yarnDiameter;
  for (const auto& curve : written)
    for (const Vec3f& p : curve) {
      ASSERT_GE(p.x(), -margin);
      ASSERT_LE(p.x(), 3 * fabric.loop().loopWidth + margin);
      ASSERT_GE(p.z(), -margin);
    }
  // Without fibre detail a .bcc is refused, naming detail.
  const auto tube = test::runCommand(knitsim() + " export '" + bcc.string() + "'");
  EXPECT_EQ(tube.exitCode, 2);
  EXPECT_NE(tube.err.find("detail"), std::string::npos) << tube.err;
}

TEST(FibreCli, BadInputExitsTwoNamingTheKey) {
  TempDir dir;
  const std::string out = "'" + (dir.path / "x.ply").string() + "'";
  const std::string png = "'" + (dir.path / "x.png").string() + "'";
  const std::pair<std::string, std::string> cases[] = {
      {"export " + out + " --detail fibre --fibres 0", "fibres"},
      {"export " + out + " --detail fibre --hairiness -1", "hairiness"},
      {"export " + out + " --detail fibre --hair-length -2", "hair_length"},
      {"export " + out + " --detail fibres", "detail"},
      {"render " + png + " --detail fibre --fibres 0", "fibres"},
      {"render " + png + " --view yarn --detail fibre --hairiness -0.5", "hairiness"},
      {"export '" + (dir.path / "x.glb").string() + "' --detail fibre --instancing", "detail"},
  };
  for (const auto& [args, key] : cases) {
    const auto r = test::runCommand(knitsim() + " " + args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(key + ":"), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_EQ(test::fieldOf([] { (void)parseYarnDetail("fibres"); }), "detail");
  EXPECT_EQ(parseYarnDetail("fibre"), YarnDetail::Fibre);
  EXPECT_EQ(toString(YarnDetail::Fibre), "fibre");
}

}  // namespace
}  // namespace knitsim
