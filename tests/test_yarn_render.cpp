// The yarn board (render --view yarn) and ply detail, rendered headless on llvmpipe: the ply
// crests repeat at the ply pitch (a DFT of the brightness along the yarn), the crests slope '/'
// for S and '\' for Z (the structure tensor), and ply detail where plies are wide enough.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>

#include "knitsim/fabric.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/render/scene.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/surface/ply.hpp"
#include "test_support.hpp"

namespace knitsim::render {
namespace {

using std::numbers::pi;

class YarnBoard : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = std::make_unique<OffscreenRenderer>(); }
  static void TearDownTestSuite() { renderer_.reset(); }

  static Rendering board(const Fabric& fabric, double lengthMm, int width, int height) {
    RenderOptions options;
    options.scene.view = View::Yarn;
    options.scene.detail = YarnDetail::Ply;
    options.scene.yarnLength = lengthMm;
    options.scene.sweep.sides = 16;
    options.image.width = width;
    options.image.height = height;
    options.image.samples = 4;
    options.image.background = Rgb{0.07F, 0.07F, 0.07F};
    Rendering r = renderer_->render(fabric, options);
    keep(r.image);
    return r;
  }

  // KNITSIM_TEST_PNG_DIR=folder keeps every test image for a look.
  static void keep(const Image& image) {
    if (const char* dir = std::getenv("KNITSIM_TEST_PNG_DIR")) {
      const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
      writePng(std::filesystem::path(dir) /
                   (std::string(info->name()) + "_" + std::to_string(++count_) + ".png"),
               image);
    }
  }

  static inline int count_ = 0;
  static inline std::unique_ptr<OffscreenRenderer> renderer_;
};

double luminance(const Image& image, int x, int y) {
  const Rgb c = image.color(x, y);
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

Fabric yarn(int plies, double twistPerMetre, TwistDirection direction) {
  FabricSpec spec;
  spec.courses = spec.wales = 1;
  spec.yarnStructure.plies = plies;
  spec.yarnStructure.twist = twistPerMetre;
  spec.yarnStructure.direction = direction;
  return Fabric(spec);
}

// Where the yarn's front lies in the picture: columns of x = 0 and x = L, and the row of y = 0, at
// z = d/2, where the crests are seen (the yarn board's camera is close: nearer is larger).
struct Axis {
  double x0, x1, row, pixelsPerMm;
};

Axis axisOf(const Rendering& r, double length, double diameter) {
  const Vec3 a = r.camera.project(Vec3(0.0, 0.0, diameter / 2), r.image.width, r.image.height);
  const Vec3 b = r.camera.project(Vec3(length, 0.0, diameter / 2), r.image.width, r.image.height);
  return {a.x(), b.x(), 0.5 * (a.y() + b.y()), (b.x() - a.x()) / length};
}

// Brightness along the yarn, averaged over the rows within `halfRows` of the axis, between 10 %
// and 90 % of its length; rows from the top, as Camera::project and Image count them.
std::vector<double> profile(const Rendering& r, const Axis& axis, int halfRows) {
  const int first = static_cast<int>(std::ceil(axis.x0 + 0.1 * (axis.x1 - axis.x0)));
  const int last = static_cast<int>(std::floor(axis.x0 + 0.9 * (axis.x1 - axis.x0)));
  std::vector<double> p;
  for (int x = first; x <= last; ++x) {
    double sum = 0.0;
    int n = 0;
    for (int dy = -halfRows; dy <= halfRows; ++dy) {
      const int y = static_cast<int>(std::lround(axis.row)) + dy;
      if (y < 0 || y >= r.image.height) continue;
      sum += luminance(r.image, x, y);
      ++n;
    }
    p.push_back(n ? sum / n : 0.0);
  }
  return p;
}

// The frequency (cycles per sample) of the largest DFT magnitude of the mean-free, Hann-windowed
// signal, searched on a fine grid between fMin and fMax and refined by a parabola.
double dominantFrequency(std::vector<double> s, double fMin, double fMax) {
  double mean = 0.0;
  for (double v : s) mean += v;
  mean /= static_cast<double>(s.size());
  const double n = static_cast<double>(s.size());
  for (size_t i = 0; i < s.size(); ++i)
    s[i] = (s[i] - mean) * (0.5 - 0.5 * std::cos(2 * pi * static_cast<double>(i) / (n - 1)));
  const auto power = [&](double f) {
    std::complex<double> sum = 0.0;
    for (size_t i = 0; i < s.size(); ++i)
      sum += s[i] * std::polar(1.0, -2 * pi * f * static_cast<double>(i));
    return std::norm(sum);
  };
  const int steps = 2000;
  double best = fMin, bestPower = -1.0;
  for (int k = 0; k <= steps; ++k) {
    const double f = fMin + (fMax - fMin) * k / steps;
    const double p = power(f);
    if (p > bestPower) {
      bestPower = p;
      best = f;
    }
  }
  const double h = (fMax - fMin) / steps;
  const double a = power(best - h), b = bestPower, c = power(best + h);
  const double denom = a - 2 * b + c;
  return denom < 0.0 ? best + 0.5 * h * (a - c) / denom : best;
}

TEST_F(YarnBoard, PlyCrestsRepeatAtThePlyPitch) {
  std::mt19937 rng(2027);
  std::uniform_real_distribution<double> twistDist(400.0, 1400.0);
  for (int trial = 0; trial < 4; ++trial) {
    const int plies = 2 + trial % 2;
    const double tpm = twistDist(rng);
    const TwistDirection dir = trial < 2 ? TwistDirection::S : TwistDirection::Z;
    const double crest = 1000.0 / (plies * tpm);  // mm between ply crests
    const double length = 12.0 * crest;
    const Fabric f = yarn(plies, tpm, dir);
    const Rendering r = board(f, length, 960, 200);
    const double d = f.loop().yarnDiameter;
    const Axis axis = axisOf(r, length, d);
    const auto p = profile(r, axis, std::max(1, static_cast<int>(0.15 * d * axis.pixelsPerMm)));
    // Search a wide band, from a third to three times the expected frequency.
    const double expected = 1.0 / (crest * axis.pixelsPerMm);  // cycles per pixel
    const double found = dominantFrequency(p, expected / 3.0, std::min(0.45, 3.0 * expected));
    const double measuredCrest = 1.0 / (found * axis.pixelsPerMm);
    EXPECT_NEAR(measuredCrest, crest, 0.08 * crest)
        << "plies " << plies << " twist " << tpm << " " << toString(dir) << ": crests every "
        << measuredCrest << " mm, expected " << crest;
  }
}

// Orientation of the yarn's stripes from the structure tensor of the brightness over the yarn:
// J = Σ ∇I ∇Iᵀ with y up. Stripes running '/' have gradients along (1, -1): Jxy < 0.
double stripeShear(const Rendering& r, const Axis& axis, double halfHeightPixels) {
  double jxx = 0.0, jyy = 0.0, jxy = 0.0;
  const int first = static_cast<int>(axis.x0 + 0.1 * (axis.x1 - axis.x0));
  const int last = static_cast<int>(axis.x0 + 0.9 * (axis.x1 - axis.x0));
  const int row = static_cast<int>(std::lround(axis.row));
  const int h = static_cast<int>(halfHeightPixels);
  const auto at = [&](int x, int yDown) { return luminance(r.image, x, yDown); };
  for (int yDown = row - h; yDown <= row + h; ++yDown)
    for (int x = first; x <= last; ++x) {
      const double gx = 0.5 * (at(x + 1, yDown) - at(x - 1, yDown));
      const double gyUp = 0.5 * (at(x, yDown - 1) - at(x, yDown + 1));  // y up: the row above
      jxx += gx * gx;
      jyy += gyUp * gyUp;
      jxy += gx * gyUp;
    }
  return jxy / std::sqrt(jxx * jyy);  // normalised: the correlation of the gradient components
}

TEST_F(YarnBoard, CrestsSlopeLikeSlashForSAndBackslashForZ) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> twistDist(500.0, 1500.0);
  for (int trial = 0; trial < 4; ++trial) {
    const int plies = 2 + trial % 2;
    const double tpm = twistDist(rng);
    const double length = 6.0 * 1000.0 / (plies * tpm);
    double shear[2] = {0.0, 0.0};
    for (const TwistDirection dir : {TwistDirection::S, TwistDirection::Z}) {
      const Fabric f = yarn(plies, tpm, dir);
      const Rendering r = board(f, length, 800, 400);
      const Axis axis = axisOf(r, length, f.loop().yarnDiameter);
      shear[dir == TwistDirection::Z] =
          stripeShear(r, axis, 0.35 * f.loop().yarnDiameter * axis.pixelsPerMm);
    }
    // ISO 2 along x: S runs '/', Z runs '\'.
    EXPECT_LT(shear[0], -0.05) << "S, plies " << plies << " twist " << tpm;
    EXPECT_GT(shear[1], 0.05) << "Z, plies " << plies << " twist " << tpm;
  }
}

TEST(YarnBoardScene, PliesCarryTheirTangentsForTheAnisotropicHighlight) {
  // Without GL: the yarn view's batch has one tangent per vertex, unit along the ply and at right
  // angles to the surface normal, and the helix angle between it and the yarn's axis.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> twistDist(300.0, 2000.0);
  for (int trial = 0; trial < 6; ++trial) {
    const int plies = 2 + trial % 3;
    const double tpm = twistDist(rng);
    const Fabric f = yarn(plies, tpm, trial % 2 ? TwistDirection::S : TwistDirection::Z);
    SceneOptions options;
    options.view = View::Yarn;
    options.detail = YarnDetail::Ply;
    const Scene scene = buildScene(f, options, Rgb{0.0F, 0.0F, 0.0F});
    ASSERT_EQ(scene.meshes.size(), 1u);
    const MeshBatch& b = scene.meshes[0];
    ASSERT_EQ(b.tangents.size(), b.mesh.positions.size());
    const PlyLayout layout = plyLayout(plies, f.loop().yarnDiameter);
    // The ply centreline's helix angle (tan = 2π r T) and the yarn surface's (tan = π d T): a
    // line on a ply lies between the axis and the surface, so it leans at most the latter.
    const double helix = std::atan(2 * pi * layout.helixRadius * tpm / 1000.0);
    const double surface = surfaceHelixAngle(f.loop().yarnDiameter, tpm);
    size_t along = 0;
    double meanLean = 0.0;
    for (size_t k = 0; k < b.tangents.size(); ++k) {
      const Vec3f& t = b.tangents[k];
      if (t.isZero()) continue;  // the caps
      ++along;
      ASSERT_NEAR(t.norm(), 1.0F, 1e-4F);
      EXPECT_LT(std::abs(t.dot(b.mesh.normals[k])), 0.2F) << "vertex " << k;
      const double lean = std::acos(std::min(1.0, std::abs(static_cast<double>(t.x()))));
      EXPECT_LT(lean, surface + 0.02) << "vertex " << k << " twist " << tpm;
      meanLean += lean;
    }
    ASSERT_GT(along, b.tangents.size() * 9 / 10);
    meanLean /= static_cast<double>(along);
    EXPECT_NEAR(meanLean, helix, 0.3 * helix) << "plies " << plies << " twist " << tpm;
  }
}

TEST_F(YarnBoard, PlyDetailWhereThePliesAreWideEnough) {
  FabricSpec spec;
  spec.courses = spec.wales = 4;
  spec.yarnStructure.plies = 3;
  RenderOptions options;
  options.scene.detail = YarnDetail::Ply;
  options.image.width = 320;
  options.image.height = 240;
  options.image.samples = 2;
  options.image.courseIds = true;
  const Rendering near = renderer_->render(Fabric(spec), options);
  keep(near.image);
  EXPECT_EQ(near.detail, YarnDetail::Ply);
  options.scene.detail = YarnDetail::Tube;
  const Rendering tube = renderer_->render(Fabric(spec), options);
  EXPECT_EQ(tube.detail, YarnDetail::Tube);
  // The plies fill the tube's envelope, less the gaps between them.
  const auto covered = [](const Image& im) {
    size_t n = 0;
    for (std::uint32_t id : im.courseIds) n += id != 0;
    return static_cast<double>(n) / static_cast<double>(im.courseIds.size());
  };
  EXPECT_GT(covered(near.image), 0.8 * covered(tube.image));
  EXPECT_LT(covered(near.image), 1.02 * covered(tube.image));
  // Farther, the plies are under kPlyMinPixels: the tube is drawn; farther still the impostor,
  // its tile drawn from plies.
  spec.courses = spec.wales = 40;
  options.scene.detail = YarnDetail::Ply;
  options.image.courseIds = false;
  const Rendering far = renderer_->render(Fabric(spec), options);
  EXPECT_FALSE(far.statistics.impostor);
  EXPECT_EQ(far.detail, YarnDetail::Tube);
  spec.courses = spec.wales = 200;
  const Rendering farther = renderer_->render(Fabric(spec), options);
  EXPECT_TRUE(farther.statistics.impostor);
  EXPECT_EQ(farther.detail, YarnDetail::Ply);
}


// Ply detail's occlusion between yarns (the bake of the tube's cells, on every ply vertex): where
// a ply faces another course's yarn close by (a leg passing under a head) it is darker than on
// the fabric's front face, ambientOcclusion off (--no-occlusion) leaves none, and a front render
// covers exactly the same pixels either way, only darker with the occlusion.
TEST_F(YarnBoard, PliesAreOccludedByTheNeighbouringYarns) {
  const std::uint32_t seed = test::testSeed(71);
  std::mt19937 rng(seed);
  const int trials = test::kOptimizedBuild ? 2 : 1;
  for (int trial = 0; trial < trials; ++trial) {
    FabricSpec spec;
    spec.courses = 4;
    spec.wales = 5;  // wide enough that the inner loops take the baked repeat's values
    spec.yarnStructure.plies = 2 + static_cast<int>(rng() % 3);
    spec.yarnStructure.direction = rng() % 2 ? TwistDirection::S : TwistDirection::Z;
    const Fabric fabric(spec);
    const double d = fabric.loop().yarnDiameter;
    const std::string inputs = std::to_string(*spec.yarnStructure.plies) + " plies " +
                               std::string(toString(*spec.yarnStructure.direction)) + ", seed " +
                               std::to_string(seed) + " trial " + std::to_string(trial);
    RenderOptions options;
    options.scene.detail = YarnDetail::Ply;
    options.scene.adaptiveDetail = false;
    options.scene.sweep.samplesPerLoop = 24;
    options.scene.sweep.sides = 8;
    const Scene lit = buildScene(fabric, options.scene, {});
    RenderOptions plainOptions = options;
    plainOptions.scene.ambientOcclusion = false;
    const Scene plain = buildScene(fabric, plainOptions.scene, {});
    for (const MeshBatch& b : plain.meshes) EXPECT_TRUE(b.occlusion.empty()) << inputs;

    // Course 1's yarn, with courses on both sides, against the centrelines of the others.
    std::vector<Vec3> others;
    for (int i = 0; i < fabric.courses(); ++i) {
      if (i == 1) continue;
      const CoursePath& path = fabric.coursePath(i, 0);
      for (int j = 0; j < fabric.wales(); ++j)
        for (int k = 0; k < 64; ++k)
          others.push_back(fabric.courseOrigin(i) +
                           static_cast<double>(j / path.columns()) * path.curve.drift() +
                           path.curve.point((j % path.columns() + k / 64.0) / path.columns()));
    }
    float front = -1e9F;
    for (const MeshBatch& b : lit.meshes)
      for (const Vec3f& p : b.mesh.positions) front = std::max(front, p.z());
    double crevice = 0.0, open = 0.0;
    int creviceCount = 0, openCount = 0;
    for (const MeshBatch& b : lit.meshes) {
      if (b.instances.front().course != 1) continue;
      ASSERT_EQ(b.occlusion.size(), b.mesh.positions.size()) << inputs;
      for (size_t v = 0; v < b.occlusion.size(); ++v) {
        EXPECT_GE(b.occlusion[v], 0.0F);
        EXPECT_LE(b.occlusion[v], 1.0F);
        const Vec3 p = b.mesh.positions[v].cast<double>();
        const Vec3 n = b.mesh.normals[v].cast<double>().normalized();
        bool facing = false;
        for (const Vec3& c : others)
          facing |= (c - p).norm() < 0.7 * d && (c - p).dot(n) > 0.3 * (c - p).norm();
        if (facing) {
          crevice += b.occlusion[v];
          ++creviceCount;
        } else if (n.z() > 0.9 && p.z() > front - 0.25 * d) {
          open += b.occlusion[v];
          ++openCount;
        }
      }
    }
    ASSERT_GT(creviceCount, 0) << inputs;
    ASSERT_GT(openCount, 0) << inputs;
    crevice /= creviceCount;
    open /= openCount;
    EXPECT_GT(crevice, open + 0.15) << "mean occlusion facing another yarn " << crevice
                                    << ", on the front face " << open << "; " << inputs;

    options.camera.preset = CameraPreset::Front;
    options.image.width = 240;
    options.image.height = 180;
    options.image.samples = 1;
    options.image.courseIds = true;
    plainOptions.camera = options.camera;
    plainOptions.image = options.image;
    const Rendering a = renderer_->render(fabric, options);
    const Rendering b = renderer_->render(fabric, plainOptions);
    keep(a.image);
    EXPECT_EQ(a.image.courseIds, b.image.courseIds) << "occlusion changed the coverage; " << inputs;
    double la = 0.0, lb = 0.0;
    for (int y = 0; y < a.image.height; ++y)
      for (int x = 0; x < a.image.width; ++x) {
        la += luminance(a.image, x, y);
        lb += luminance(b.image, x, y);
      }
    EXPECT_LT(la, lb) << "the occluded picture should be darker; " << inputs;
  }
}

}  // namespace
}  // namespace knitsim::render
