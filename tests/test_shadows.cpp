// Light and surface detail, rendered headless on llvmpipe and measured by values: the key light's
// shadow map darkens the yarn that lies under another one as seen from the light and leaves the
// yarn the light reaches as it was; the fibre grooves of ply detail show as a peak of the
// brightness's spectrum across the ply at the groove count, and not without them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/render/headless_context.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/render/renderer.hpp"
#include "knitsim/render/scene.hpp"
#include "knitsim/surface/ply.hpp"
#include "test_support.hpp"

namespace knitsim::render {
namespace {

using std::numbers::pi;

class Lighting : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = std::make_unique<OffscreenRenderer>(); }
  static void TearDownTestSuite() { renderer_.reset(); }

  static Rendering render(const Fabric& fabric, const RenderOptions& options) {
    Rendering r = renderer_->render(fabric, options);
    // KNITSIM_TEST_PNG_DIR=folder keeps every test image for a look.
    if (const char* dir = std::getenv("KNITSIM_TEST_PNG_DIR")) {
      const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
      writePng(std::filesystem::path(dir) /
                   (std::string(info->name()) + "_" + std::to_string(++count_) + ".png"),
               r.image);
    }
    return r;
  }

  static inline int count_ = 0;
  static inline std::unique_ptr<OffscreenRenderer> renderer_;
};

double luminance(const Image& image, int x, int y) {
  const Rgb c = image.color(x, y);
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

// Centreline samples of every course, for the test's own ray cast toward the light.
struct Centrelines {
  std::vector<Vec3> points;
  std::vector<int> course;
};

Centrelines centrelines(const Fabric& fabric, int perWale) {
  Centrelines c;
  for (int i = 0; i < fabric.courses(); ++i)
    for (int k = 0; k <= fabric.wales() * perWale; ++k) {
      c.points.push_back(fabric.coursePoint(i, static_cast<double>(k) / perWale));
      c.course.push_back(i);
    }
  return c;
}

// Whether the ray from p toward the light passes within a yarn radius of a centreline point
// other than those of p's own stretch of yarn (within 0.8 d of p).
bool underAnotherYarn(const Centrelines& c, const Vec3& p, const Vec3& toLight, double d) {
  for (const Vec3& q : c.points) {
    const Vec3 pq = q - p;
    if (pq.norm() < 0.8 * d) continue;
    const double t = pq.dot(toLight);
    if (t <= 0.0) continue;
    if ((pq - t * toLight).squaredNorm() < 0.25 * d * d) return true;
  }
  return false;
}

// A close-up of jersey with shadows on and off. The test finds, on the yarn surfaces (the loop
// mesh's vertices moved to each loop), points that face the light and the camera and are seen in
// the picture, and casts its own ray from each toward the key light against the yarns'
// centrelines: those under another yarn must be darker with shadows, those in the open the same.
TEST_F(Lighting, ShadowsDarkenTheYarnUnderAnotherAndLeaveTheLitYarn) {
  std::mt19937 rng(test::testSeed(71));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    FabricSpec spec;
    spec.courses = spec.wales = 4;
    if (trial > 0) {
      // Jerseys about the defaults' proportions (a loose random loop may hide no yarn under another).
      const auto vary = [&](double& v) { v *= 0.85 + 0.3 * u01(rng); };
      vary(spec.loop.loopWidth);
      vary(spec.loop.loopHeight);
      vary(spec.loop.courseSpacing);
      vary(spec.loop.thickness);
      vary(spec.loop.yarnDiameter);
    }
    const Fabric fabric(spec);
    RenderOptions options;
    options.scene.sweep.samplesPerLoop = 48;
    options.scene.sweep.sides = 16;
    options.scene.adaptiveDetail = false;  // the mesh below is the one drawn
    options.camera.preset = trial == 2 ? CameraPreset::Oblique : CameraPreset::Front;
    options.camera.zoom = 1.6;
    options.image.width = 480;
    options.image.height = 360;
    options.image.samples = 4;
    options.image.courseIds = true;
    const Rendering on = render(fabric, options);
    options.scene.shadows = false;
    const Rendering off = render(fabric, options);
    std::ostringstream where;
    where << "trial " << trial << " " << spec.loop;
    ASSERT_TRUE(on.statistics.shadows) << where.str();
    ASSERT_FALSE(off.statistics.shadows) << where.str();
    EXPECT_GT(on.statistics.shadowTriangles, 0);
    // The geometry is the same: every pixel shows the same course.
    ASSERT_EQ(on.image.courseIds, off.image.courseIds) << where.str();

    SceneOptions sceneOptions = options.scene;
    const Scene scene = buildScene(fabric, sceneOptions, options.image.background);
    const Camera& cam = on.camera;
    const Vec3 toLight = keyLightDirection(cam);
    const Vec3 eye = cam.eye;
    const double d = fabric.loop().yarnDiameter;
    const Centrelines lines = centrelines(fabric, 160);
    const int w = on.image.width;
    const int h = on.image.height;
    std::vector<double> shadowedRatio;
    std::vector<double> litChange;
    for (const MeshBatch& batch : scene.meshes)
      for (const LoopInstance& inst : batch.instances)
        for (size_t v = 0; v < batch.mesh.positions.size(); ++v) {
          const Vec3 p = (batch.mesh.positions[v] + inst.offset).cast<double>();
          const Vec3 n = batch.mesh.normals[v].cast<double>();
          if (n.dot(toLight) < 0.35 || n.dot((eye - p).normalized()) < 0.4) continue;
          const Vec3 px = cam.project(p, w, h);
          const int x = static_cast<int>(px.x());
          const int y = static_cast<int>(px.y());
          if (x < 2 || y < 2 || x >= w - 2 || y >= h - 2) continue;
          // Seen: the pixel and its neighbours show this course (not a yarn in front of it).
          bool seen = true;
          for (int dy = -1; dy <= 1 && seen; ++dy)
            for (int dx = -1; dx <= 1 && seen; ++dx)
              seen = on.image.courseId(x + dx, y + dy) == inst.course + 1;
          if (!seen) continue;
          const double a = luminance(on.image, x, y);
          const double b = luminance(off.image, x, y);
          if (b < 0.02) continue;
          if (underAnotherYarn(lines, p + 0.02 * d * n, toLight, d))
            shadowedRatio.push_back(a / b);
          else
            litChange.push_back(std::abs(a - b) / b);
        }
    ASSERT_GT(shadowedRatio.size(), 20u) << where.str();
    ASSERT_GT(litChange.size(), 100u) << where.str();
    std::sort(shadowedRatio.begin(), shadowedRatio.end());
    std::sort(litChange.begin(), litChange.end());
    const auto quantile = [](const std::vector<double>& s, double q) {
      return s[static_cast<size_t>(q * static_cast<double>(s.size() - 1))];
    };
    std::cout << where.str() << ": " << shadowedRatio.size() << " points under a yarn, median ratio "
              << quantile(shadowedRatio, 0.5) << "; " << litChange.size()
              << " in the open, median change " << quantile(litChange, 0.5) << ", 90th percentile "
              << quantile(litChange, 0.9) << "\n";
    // Under a yarn: most points clearly darker (the rest lie in the penumbra or near where the
    // test's spheres and the swept tubes differ).
    EXPECT_LT(quantile(shadowedRatio, 0.5), 0.8) << where.str();
    EXPECT_LT(quantile(shadowedRatio, 0.75), 0.95) << where.str();
    // In the open: nearly unchanged.
    EXPECT_LT(quantile(litChange, 0.5), 0.02) << where.str();
    EXPECT_LT(quantile(litChange, 0.9), 0.08) << where.str();
  }
}

// A plain front render covers what it covered without shadows.
TEST_F(Lighting, ShadowsLeaveCoverageAsItWas) {
  FabricSpec spec;
  spec.courses = spec.wales = 10;
  RenderOptions options;
  options.image.width = 320;
  options.image.height = 240;
  options.image.samples = 4;
  options.image.courseIds = true;
  const Fabric fabric(spec);
  const Rendering on = render(fabric, options);
  options.scene.shadows = false;
  const Rendering off = render(fabric, options);
  EXPECT_EQ(on.image.courseIds, off.image.courseIds);
  size_t covered = 0;
  for (std::uint32_t id : on.image.courseIds) covered += id != 0;
  EXPECT_GT(covered, on.image.courseIds.size() / 4);
  // Far away, yarns under kShadowMinPixels wide: no shadow pass (and the same picture).
  spec.courses = spec.wales = 120;
  const Fabric big(spec);
  options.image.courseIds = false;
  const Rendering farOff = render(big, options);
  options.scene.shadows = true;
  const Rendering farOn = render(big, options);
  EXPECT_TRUE(farOn.statistics.impostor);
  EXPECT_FALSE(farOn.statistics.shadows);
  EXPECT_EQ(farOn.image.rgba, farOff.image.rgba);
}

// The impostor's tile is lit as the loops are, shadows included, where the yarns are wide enough
// (the viewer draws big loops as an impostor when they would cost too many triangles): the
// shadows darken the picture as they darken the loops it stands for, and cover what they covered.
TEST(LightingImpostor, TileIsShadowedLikeTheLoops) {
  HeadlessContext context;
  context.makeCurrent();
  Renderer renderer;
  FabricSpec spec;
  spec.courses = spec.wales = 12;
  const Fabric fabric(spec);
  ImageOptions image;
  image.width = 320;
  image.height = 240;
  image.samples = 4;
  const auto summary = [&](const Image& im) {
    double sum = 0.0;
    size_t covered = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const Rgb c = im.color(x, y);
        const Rgb& bg = image.background;
        if (std::abs(c.r - bg.r) + std::abs(c.g - bg.g) + std::abs(c.b - bg.b) < 0.06F) continue;
        ++covered;
        sum += luminance(im, x, y);
      }
    return std::pair{static_cast<double>(covered) / static_cast<double>(im.width * im.height),
                     sum / static_cast<double>(std::max<size_t>(covered, 1))};
  };
  std::map<std::pair<bool, bool>, std::pair<double, double>> seen;  // (impostor, shadows)
  for (const bool shadows : {false, true}) {
    SceneOptions options;
    options.sweep.samplesPerLoop = 32;
    options.sweep.sides = 10;
    options.shadows = shadows;
    const Scene loops = buildScene(fabric, options, image.background);
    const Camera camera = frameBounds(loops.bounds, CameraOptions{}, image.width, image.height);
    ASSERT_GT(fabric.loop().yarnDiameter / camera.worldPerPixel(image.height), kShadowMinPixels);
    renderer.setScene(loops);
    seen[{false, shadows}] = summary(renderer.renderImage(camera, image));
    EXPECT_EQ(renderer.statistics().shadows, shadows);
    renderer.setScene(buildImpostorScene(fabric, options));
    seen[{true, shadows}] = summary(renderer.renderImage(camera, image));
    EXPECT_TRUE(renderer.statistics().impostor);
    EXPECT_EQ(renderer.statistics().shadows, shadows);
  }
  for (const bool impostor : {false, true}) {
    const auto [coverOff, lumOff] = seen[{impostor, false}];
    const auto [coverOn, lumOn] = seen[{impostor, true}];
    std::cout << (impostor ? "impostor" : "loops") << ": mean brightness " << lumOff << " without, "
              << lumOn << " with shadows; coverage " << coverOff << ", " << coverOn << "\n";
    EXPECT_NEAR(coverOn, coverOff, 0.01) << impostor;
    EXPECT_LT(lumOn, lumOff - 0.01) << impostor;
  }
  // The tile darkens as the loops darken, within a quarter of the loops' change.
  const double loops = seen[{false, false}].second - seen[{false, true}].second;
  const double tile = seen[{true, false}].second - seen[{true, true}].second;
  EXPECT_NEAR(tile, loops, 0.25 * loops);
}

// --- Fibre grooves ------------------------------------------------------------------------------

// The magnitude of the DFT of the mean-free, Hann-windowed signal at f cycles per sample.
double dftMagnitude(const std::vector<double>& s, double f) {
  double mean = 0.0;
  for (double v : s) mean += v;
  mean /= static_cast<double>(s.size());
  std::complex<double> sum = 0.0;
  const double n = static_cast<double>(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    const double hann = 0.5 - 0.5 * std::cos(2 * pi * static_cast<double>(i) / (n - 1));
    sum += (s[i] - mean) * hann * std::polar(1.0, -2 * pi * f * static_cast<double>(i));
  }
  return std::abs(sum);
}

// Brightness across the yarn board's single yarn, resampled at equal steps of the angle about its
// axis (a point at angle φ from the front is seen at y = r sin φ), from -60° to 60°, averaged over
// the columns from 20 % to 80 % of its length. Along the yarn a fibre turns T turns a mm, so each
// column is sampled turned with it (less whole grooves): the grooves add up only if they keep
// their phase along fibres of the yarn's hand, else they average away.
std::vector<double> aroundProfile(const Rendering& r, double length, double diameter, int steps,
                                  const FibreGrooves& grooves) {
  const int w = r.image.width;
  const int h = r.image.height;
  std::vector<double> out(static_cast<size_t>(steps), 0.0);
  int columns = 0;
  const double groove = 2 * pi / grooves.grooves;
  for (double x = 0.2 * length; x <= 0.8 * length; x += length / 200.0) {
    ++columns;
    // φ runs from the front (+z) toward +y, against the right-handed turn about +x (from +y
    // toward +z) in which a Z fibre advances: a fibre at φ0 at the first column is at φ0 - 2π T Δx.
    const double turn = std::fmod(-2 * pi * grooves.turnsPerMm * (x - 0.2 * length), groove);
    for (int k = 0; k < steps; ++k) {
      const double phi = (-60.0 + 120.0 * k / (steps - 1)) * pi / 180.0 + turn;
      const Vec3 p(x, 0.5 * diameter * std::sin(phi), 0.5 * diameter * std::cos(phi));
      const Vec3 px = r.camera.project(p, w, h);
      // Bilinear in the picture.
      const double fx = px.x() - 0.5;
      const double fy = px.y() - 0.5;
      const int x0 = static_cast<int>(std::floor(fx));
      const int y0 = static_cast<int>(std::floor(fy));
      const double ax = fx - x0;
      const double ay = fy - y0;
      const auto at = [&](int i, int j) {
        return luminance(r.image, std::clamp(i, 0, w - 1), std::clamp(j, 0, h - 1));
      };
      out[static_cast<size_t>(k)] += (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
                                     ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
    }
  }
  for (double& v : out) v /= columns;
  return out;
}

// A single yarn on the yarn board at ply detail (the yarn is its one ply): the brightness across
// it, per angle, has a clear peak at the groove count with the grooves and none without. Random
// fibre counts, twists and directions; the profile follows the fibres along the yarn.
TEST_F(Lighting, FibreGroovesPeakAtTheGrooveFrequencyAcrossThePly) {
  std::mt19937 rng(test::testSeed(73));
  std::uniform_int_distribution<int> fibres(40, 160);
  std::uniform_real_distribution<double> twist(300.0, 900.0);
  for (int trial = 0; trial < 3; ++trial) {
    FabricSpec spec;
    spec.courses = spec.wales = 1;
    spec.yarnStructure.plies = 1;
    spec.yarnStructure.fibres = fibres(rng);
    spec.yarnStructure.twist = twist(rng);
    spec.yarnStructure.direction = trial % 2 ? TwistDirection::S : TwistDirection::Z;
    const Fabric fabric(spec);
    const FibreGrooves grooves = fibreGrooves(fabric, fabric.loop().yarnDiameter);
    const double d = fabric.loop().yarnDiameter;
    // Short enough that the yarn is tall in the picture: grooves several pixels apart.
    const double length = 1.2;
    RenderOptions options;
    options.scene.view = View::Yarn;
    options.scene.detail = YarnDetail::Ply;
    options.scene.yarnLength = length;
    options.scene.sweep.sides = 48;
    options.scene.shadows = false;
    options.image.width = 1280;
    options.image.height = 400;
    options.image.samples = 4;
    options.image.background = Rgb{0.07F, 0.07F, 0.07F};
    const Rendering with = render(fabric, options);
    options.scene.fibreGrooves = false;
    const Rendering without = render(fabric, options);
    // Fibres around the yarn: the grooves' expected frequency in the profile over 120°.
    const int steps = 512;
    const double perSample = grooves.grooves * (120.0 / 360.0) / steps;
    const std::vector<double> a = aroundProfile(with, length, d, steps, grooves);
    const std::vector<double> b = aroundProfile(without, length, d, steps, grooves);
    // The peak against the spectrum's neighbourhood (the shading's slow change across the yarn
    // falls off fast with frequency).
    const auto contrast = [&](const std::vector<double>& s) {
      const double peak = std::max({dftMagnitude(s, perSample), dftMagnitude(s, 0.98 * perSample),
                                    dftMagnitude(s, 1.02 * perSample)});
      double around = 0.0;
      int n = 0;
      for (double f = 0.6; f <= 1.4; f += 0.05) {
        if (std::abs(f - 1.0) < 0.15) continue;
        around += dftMagnitude(s, f * perSample);
        ++n;
      }
      return peak / (around / n + 1e-9);
    };
    const double on = contrast(a);
    const double off = contrast(b);
    std::cout << "fibres " << *spec.yarnStructure.fibres << ", twist " << *spec.yarnStructure.twist
              << ": " << grooves.grooves << " grooves, peak over its neighbours " << on
              << " with the map, " << off << " without\n";
    // Followed the other way round (a fibre helix of the wrong hand) the peak is 5 to 8.
    EXPECT_GT(on, 15.0) << "grooves " << grooves.grooves << " fibres " << *spec.yarnStructure.fibres;
    EXPECT_LT(off, 2.0) << "grooves " << grooves.grooves;
  }
}

}  // namespace
}  // namespace knitsim::render
