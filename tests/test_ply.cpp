// Plied and twisted yarns: the yarn-structure keys, the ply layout, the ply helices on the sweep's
// frames (distance, pitch, handedness by ISO 2) and the ply tubes; the keys through the CLI.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <unistd.h>

#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/spec/spec.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/surface/ply.hpp"
#include "knitsim/surface/sweep.hpp"
#include "process.hpp"

namespace knitsim {
namespace {

using std::numbers::pi;

std::string fieldOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameterError& e) {
    return e.field();
  }
  return "<no error>";
}

// --- Layout -------------------------------------------------------------------------------------

TEST(PlyLayout, PliesTouchAndFillTheEnvelope) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> diameter(0.05, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double d = diameter(rng);
    for (int p = 2; p <= kMaxYarnPlies; ++p) {
      const PlyLayout l = plyLayout(p, d);
      SCOPED_TRACE("d " + std::to_string(d) + " plies " + std::to_string(p));
      EXPECT_NEAR(l.plyDiameter + 2.0 * l.helixRadius, d, 1e-12 * d);
      // Neighbouring ply centres, 2π/p apart on the circle of radius r, are one ply diameter apart.
      EXPECT_NEAR(2.0 * l.helixRadius * std::sin(pi / p), l.plyDiameter, 1e-12 * d);
    }
    EXPECT_NEAR(plyLayout(2, d).helixRadius, plyLayout(2, d).plyDiameter / 2.0, 1e-12);
    EXPECT_NEAR(plyLayout(3, d).helixRadius, plyLayout(3, d).plyDiameter / std::sqrt(3.0), 1e-12);
    EXPECT_EQ(plyLayout(1, d).helixRadius, 0.0);
    EXPECT_EQ(plyLayout(1, d).plyDiameter, d);
  }
  EXPECT_EQ(fieldOf([] { (void)plyLayout(0, 0.2); }), "plies");
  EXPECT_EQ(fieldOf([] { (void)plyLayout(7, 0.2); }), "plies");
  EXPECT_EQ(fieldOf([] { (void)plyLayout(2, -1.0); }), "yarn_diameter");
}

// --- Helices ------------------------------------------------------------------------------------

// On a straight yarn along x, the front of the yarn faces +z.
struct StraightPlies {
  std::vector<Frame> frames;
  PlyCentrelines lines;
};

StraightPlies straight(double length, int samples, const PlyLayout& layout, const PlyTwist& twist) {
  StraightPlies s{straightYarnFrames(length, samples), {}};
  s.lines = plyCentrelines(s.frames, frameArcLengths(s.frames), layout, twist);
  return s;
}

TEST(PlyHelix, PitchAlongAStraightYarnIsOneTurnPerThousandOverTwistMm) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> twistDist(100.0, 2000.0), phase(0.0, 2 * pi);
  for (int trial = 0; trial < 30; ++trial) {
    const int plies = 2 + trial % 5;
    const double tpm = twistDist(rng);
    const TwistDirection dir = trial % 2 ? TwistDirection::S : TwistDirection::Z;
    const PlyLayout layout = plyLayout(plies, 0.2);
    const double pitch = 1000.0 / tpm;  // mm per turn
    const double length = 4.0 * pitch;
    const StraightPlies s = straight(length, 4000, layout, {tpm / 1000.0, dir, phase(rng)});
    SCOPED_TRACE("plies " + std::to_string(plies) + " twist " + std::to_string(tpm) + " " +
                 std::string(toString(dir)));
    // Turns of ply 0 about the axis: its angle in the (y, z) plane unwrapped.
    double turned = 0.0;
    const auto& p = s.lines.points[0];
    for (size_t i = 1; i < p.size(); ++i) {
      double a = std::atan2(p[i].z(), p[i].y()) - std::atan2(p[i - 1].z(), p[i - 1].y());
      if (a > pi) a -= 2 * pi;
      if (a < -pi) a += 2 * pi;
      turned += a;
    }
    EXPECT_NEAR(std::abs(turned) / (2 * pi), length / pitch, 1e-6);
    // Crests: where some ply is frontmost (z largest), one per ply per turn.
    std::vector<double> crests;
    for (const auto& q : s.lines.points)
      for (size_t i = 1; i + 1 < q.size(); ++i)
        if (q[i].z() > q[i - 1].z() && q[i].z() >= q[i + 1].z()) crests.push_back(q[i].x());
    std::sort(crests.begin(), crests.end());
    ASSERT_GE(crests.size(), static_cast<size_t>(4 * plies - 1));
    const double spacing = (crests.back() - crests.front()) / static_cast<double>(crests.size() - 1);
    EXPECT_NEAR(spacing, 1000.0 / (plies * tpm), 2e-3 * spacing);
    for (size_t i = 1; i < crests.size(); ++i)
      EXPECT_NEAR(crests[i] - crests[i - 1], spacing, 0.01 * spacing);
  }
}

TEST(PlyHelix, SRunsLikeSlashAndZLikeBackslashOnAHorizontalYarn) {
  // ISO 2: a Z yarn held vertically shows '/', an S yarn '\'; held along x, S shows '/' and Z
  // '\'. Seen from the front (+z) at a ply's frontmost point, S climbs (dy/dx > 0), Z falls.
  for (const TwistDirection dir : {TwistDirection::S, TwistDirection::Z})
    for (int plies = 2; plies <= 6; ++plies) {
      const StraightPlies s = straight(3.0, 3000, plyLayout(plies, 0.3), {0.8, dir, 0.3});
      int climbing = 0, falling = 0;
      for (const auto& q : s.lines.points)
        for (size_t i = 1; i + 1 < q.size(); ++i)
          if (q[i].z() > q[i - 1].z() && q[i].z() >= q[i + 1].z())
            (q[i + 1].y() > q[i - 1].y() ? climbing : falling)++;
      SCOPED_TRACE(std::string(toString(dir)) + " plies " + std::to_string(plies));
      EXPECT_GT(climbing + falling, 0);
      if (dir == TwistDirection::S) EXPECT_EQ(falling, 0);
      else EXPECT_EQ(climbing, 0);
      // And as a helix: Z is right-handed about the tangent, (radial × ply tangent) · T > 0.
      const auto& p = s.lines.points[0];
      const auto& t = s.lines.tangents[0];
      for (size_t i = 0; i < p.size(); i += 100) {
        const Vec3 radial = p[i] - s.frames[i].point;
        const double w = radial.cross(t[i]).dot(s.frames[i].tangent);
        EXPECT_EQ(w > 0, dir == TwistDirection::Z) << "sample " << i;
      }
    }
}

TEST(PlyHelix, PliesStayAtTheHelixRadiusFromACurvedCentreline) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> w(0.6, 1.0), h(0.8, 1.3), t(0.2, 0.4), tw(300.0, 1500.0);
  for (int trial = 0; trial < 12; ++trial) {
    FabricSpec spec;
    spec.loop.loopWidth = w(rng);
    spec.loop.loopHeight = h(rng);
    spec.loop.thickness = t(rng);
    spec.courses = spec.wales = 1;
    const Fabric fabric(spec);
    const double rho = minRadiusOfCurvature(fabric.centerline(), 512);
    const int plies = 2 + trial % 4;
    // A yarn thin enough for the helix to stay inside the bends.
    const PlyLayout layout = plyLayout(plies, 0.5 * rho);
    const std::vector<Frame> frames = periodFrames(fabric.centerline().curve, 2048);
    const PlyTwist twist{tw(rng) / 1000.0, trial % 2 ? TwistDirection::S : TwistDirection::Z, 0.0};
    const PlyCentrelines lines = plyCentrelines(frames, frameArcLengths(frames), layout, twist);
    // The nearest point of the (densely sampled) centreline is the helix radius away.
    std::vector<Vec3> dense(8192);
    for (size_t k = 0; k < dense.size(); ++k)
      dense[k] = fabric.centerline().curve.point(static_cast<double>(k) / static_cast<double>(dense.size()));
    SCOPED_TRACE("W " + std::to_string(spec.loop.loopWidth) + " H " +
                 std::to_string(spec.loop.loopHeight) + " T " + std::to_string(spec.loop.thickness) +
                 " plies " + std::to_string(plies));
    for (const auto& ply : lines.points)
      for (size_t i = 0; i + 1 < ply.size(); i += 97) {
        double nearest = 1e9;
        for (const Vec3& c : dense) nearest = std::min(nearest, (c - ply[i]).norm());
        EXPECT_NEAR(nearest, layout.helixRadius, 0.01 * layout.helixRadius) << "sample " << i;
      }
  }
}

TEST(PlyTubes, EachPlyIsAClosedOutwardTubeOfItsDiameter) {
  const PlyLayout layout = plyLayout(3, 0.3);
  const std::vector<Frame> frames = straightYarnFrames(4.0, 800);
  SweepOptions options;
  options.sides = 24;
  const auto meshes = sweepPlies(frames, layout, {0.5, TwistDirection::Z, 0.0}, options);
  ASSERT_EQ(meshes.size(), 3u);
  const PlyCentrelines lines = plyCentrelines(frames, frameArcLengths(frames), layout,
                                              {0.5, TwistDirection::Z, 0.0});
  for (size_t k = 0; k < meshes.size(); ++k) {
    const TriangleMesh& m = meshes[k];
    const auto welded = weldedIndices(m);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (size_t t = 0; t < welded.size(); t += 3)
      for (size_t e = 0; e < 3; ++e) ++edges[{welded[t + e], welded[t + (e + 1) % 3]}];
    for (const auto& [edge, n] : edges) {
      EXPECT_EQ(n, 1);
      EXPECT_EQ(edges.count({edge.second, edge.first}), 1u) << "open edge";
    }
    double plyLength = 0.0;
    for (size_t i = 1; i < lines.points[k].size(); ++i)
      plyLength += (lines.points[k][i] - lines.points[k][i - 1]).norm();
    const double r = layout.plyDiameter / 2.0;
    // The ply's sides are the yarn's scaled to its perimeter; an n-gon's area is (n/2π) sin(2π/n)
    // of the circle's. The first ring and the first cap have u = 0: 2 (n + 1) vertices.
    const double n = static_cast<double>(std::count_if(m.uvs.begin(), m.uvs.end(),
                                                       [](const Vec2f& uv) { return uv.x() == 0.0F; })) /
                         2.0 - 1.0;
    EXPECT_GE(n, 6.0);
    EXPECT_LT(n, 24.0);
    const double polygon = n / (2 * pi) * std::sin(2 * pi / n);
    EXPECT_NEAR(signedVolume(m), polygon * pi * r * r * plyLength, 0.01 * pi * r * r * plyLength);
  }
}

TEST(PlyTubes, AFabricGivesOnePiecePerPlyOfEveryCourse) {
  FabricSpec spec;
  spec.courses = 3;
  spec.wales = 4;
  spec.yarnStructure.plies = 3;
  const Fabric fabric(spec);
  SweepOptions options;
  options.samplesPerLoop = 16;
  options.sides = 8;
  const auto pieces = sweepFabricPlies(fabric, options);
  ASSERT_EQ(pieces.size(), 9u);
  for (size_t k = 0; k < pieces.size(); ++k) {
    EXPECT_EQ(pieces[k].course, static_cast<int>(k / 3));
    EXPECT_FALSE(pieces[k].mesh.indices.empty());
  }
}

// --- Keys ---------------------------------------------------------------------------------------

TEST(YarnKeys, DefaultsFollowTheCountAndTheTwistFactor) {
  FabricSpec spec = resolveFabricSpec(FabricSpec{});
  ResolvedYarn y = resolveYarnStructure(spec);
  EXPECT_EQ(y.plies, 1);
  EXPECT_EQ(y.direction, TwistDirection::Z);
  EXPECT_NEAR(y.tex, 20.0, 1e-9);
  EXPECT_NEAR(y.twistPerMetre, 106.0 * std::sqrt(1000.0 / 20.0), 1e-9);  // αm sqrt(Nm)
  EXPECT_NEAR(y.fibresPerPly, 20.0 / 0.17, 1.0);
  // A plied count gives the plies and S ply twist at the lower ply factor on the resultant.
  setSpecField(spec, "yarn_count", "2/30Nm");
  y = resolveYarnStructure(resolveFabricSpec(spec));
  EXPECT_EQ(y.plies, 2);
  EXPECT_EQ(y.direction, TwistDirection::S);
  EXPECT_NEAR(y.twistPerMetre, 85.0 * std::sqrt(15.0), 1e-9);
  setSpecField(spec, "plies", "3");
  EXPECT_EQ(fieldOf([&] { (void)resolveYarnStructure(spec); }), "plies");
  // Every preset resolves, and a given key wins over it.
  for (const YarnPreset& p : yarnPresets()) {
    FabricSpec s;
    setSpecField(s, "yarn_preset", std::string(p.name));
    const ResolvedYarn r = resolveYarnStructure(resolveFabricSpec(s));
    EXPECT_EQ(r.plies, p.plies) << p.name;
    EXPECT_EQ(r.direction, p.direction) << p.name;
    EXPECT_GT(r.twistPerMetre, 0.0) << p.name;
    EXPECT_EQ(s.fibreDensity, p.fibreDensity) << p.name;
    setSpecField(s, "twist", "321");
    setSpecField(s, "twist_direction", p.direction == TwistDirection::S ? "Z" : "S");
    const ResolvedYarn given = resolveYarnStructure(resolveFabricSpec(s));
    EXPECT_EQ(given.twistPerMetre, 321.0);
    EXPECT_NE(given.direction, p.direction);
  }
}

TEST(YarnKeys, TheHelixAngleLimitNamesTwist) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> diameter(0.05, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    FabricSpec spec;
    spec.loop.yarnDiameter = diameter(rng);
    // tan 60° = π d T: the largest twist allowed.
    const double limit = std::tan(pi / 3.0) / (pi * spec.loop.yarnDiameter) * 1000.0;
    spec.yarnStructure.twist = 0.99 * limit;
    EXPECT_NO_THROW((void)resolveYarnStructure(spec)) << spec.loop.yarnDiameter;
    spec.yarnStructure.twist = 1.01 * limit;
    EXPECT_EQ(fieldOf([&] { (void)resolveYarnStructure(spec); }), "twist") << spec.loop.yarnDiameter;
    EXPECT_EQ(fieldOf([&] { (void)Fabric(spec); }), "twist");
    // Without a twist given, the default suits the yarn drawn: its tex from d keeps the twist
    // factor's helix angle (about 21° for ring cotton); a thicker stripe holds it at the limit.
    spec.yarnStructure.twist.reset();
    const ResolvedYarn y = resolveYarnStructure(spec);
    EXPECT_NEAR(surfaceHelixAngle(spec.loop.yarnDiameter, y.twistPerMetre) * 180 / pi, 20.6, 0.5);
    spec.courseYarnDiameters = {spec.loop.yarnDiameter, 3.0 * spec.loop.yarnDiameter};
    EXPECT_LE(resolveYarnStructure(spec).twistPerMetre, limit / 3.0 * (1 + 1e-12));
  }
}

TEST(YarnKeys, SpecFilesAndTextAgreeAndRoundTrip) {
  const auto fromJson = [](const std::string& text) {
    return parseSpecText(text, "test.json");
  };
  const FabricSpec a = fromJson(R"({"plies": 3, "twist": 450, "twist_direction": "S", "fibres": 40,
                                   "hairiness": 2.5, "hair_length": "1.5mm", "yarn_preset": "acrylic"})");
  FabricSpec b;
  for (const auto& [k, v] : std::map<std::string, std::string>{
           {"yarn_preset", "acrylic"}, {"plies", "3"}, {"twist", "450"}, {"twist_direction", "s"},
           {"fibres", "40"}, {"hairiness", "2.5"}, {"hair_length", "1.5"}})
    setSpecField(b, k, v);
  EXPECT_EQ(a.yarnStructure, b.yarnStructure);
  const FabricSpec c = applySpecJson(specToJson(a));
  EXPECT_EQ(c.yarnStructure, a.yarnStructure);
  for (const char* bad : {R"({"plies": 0})", R"({"plies": 7})", R"({"plies": 2.5})", R"({"plies": "2"})",
                          R"({"twist": -1})", R"({"twist": "many"})", R"({"twist_direction": "X"})",
                          R"({"twist_direction": 1})", R"({"fibres": 0})", R"({"hairiness": -0.1})",
                          R"({"hair_length": -1})", R"({"yarn_preset": "silk"})"}) {
    const nlohmann::json j = nlohmann::json::parse(bad);
    EXPECT_EQ(fieldOf([&] { (void)fromJson(bad); }), j.begin().key()) << bad;
  }
}

// --- The command line ---------------------------------------------------------------------------

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

TEST(YarnKeysCli, BadValuesExitTwoNamingTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--plies 0", "plies"},           {"--plies 7", "plies"},
      {"--plies two", "plies"},         {"--twist -5", "twist"},
      {"--twist nan", "twist"},         {"--twist 4000", "twist"},
      {"--twist-direction X", "twist_direction"},
      {"--twist-direction SZ", "twist_direction"},
      {"--fibres 0", "fibres"},         {"--fibres 1.5", "fibres"},
      {"--hairiness -1", "hairiness"},  {"--hair-length -1", "hair_length"},
      {"--hair-length 3in", "hair_length"},
      {"--yarn-preset silk", "yarn_preset"},
      {"--yarn-count 2/30Nm --plies 3", "plies"},
  };
  for (const auto& [args, key] : cases) {
    const auto r = knitsim("analyze " + args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("knitsim: error: " + key + ":", 0), 0u) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  // The preset's message lists every name.
  const auto r = knitsim("analyze --yarn-preset silk");
  for (const YarnPreset& p : yarnPresets())
    EXPECT_NE(r.err.find(std::string(p.name)), std::string::npos) << r.err;
  // Good values pass.
  const auto ok = knitsim("analyze --plies 3 --twist 500 --twist-direction S --fibres 50 "
                          "--hairiness 2 --hair-length 1.5mm --yarn-preset worsted-wool");
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
}

TEST(YarnKeysCli, ExportWithPlyDetailWritesOnePiecePerPly) {
  const std::string dir = ::testing::TempDir() + "/knitsim_plies_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string obj = dir + "/plies.obj";
  const auto r = knitsim("export '" + obj + "' -m 2 -n 3 --plies 3 --detail ply --samples-per-loop 16 "
                         "--sides 8");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(obj);
  std::set<std::string> objects;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("o ", 0) == 0 || line.rfind("g ", 0) == 0) objects.insert(line.substr(2));
  EXPECT_EQ(objects.size(), 6u);
  EXPECT_TRUE(objects.contains("course_1_ply_3")) << *objects.begin();
  const auto bad = knitsim("export '" + dir + "/x.glb' --detail fibres");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_EQ(bad.err.rfind("knitsim: error: detail:", 0), 0u) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.glb"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace knitsim
