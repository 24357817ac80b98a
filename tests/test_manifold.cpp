// Exported fabrics are closed 2-manifolds by index, as MeshLab, CGAL and TetGen read them: every
// built-in pattern and a two-colour jacquard, exported to PLY, OBJ and GLB, read back (PLY by the
// test's reader and assimp, GLB by assimp, OBJ by its own v and f lines) and counted without
// welding. glTF has one index per vertex, so a GLB repeats exactly the seam vertices for their
// second uv, and is closed once those are welded by position. Random sizes, side counts and
// samples per loop, seeded.

#include <gtest/gtest.h>
#include <unistd.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/stitch/colorwork.hpp"
#include "knitsim/surface/sweep.hpp"
#include "manifold_check.hpp"
#include "process.hpp"
#include "test_support.hpp"
#include "temp_dir.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;

class ScratchDir : public test::TempDir {
 public:
  ScratchDir() : test::TempDir("knitsim_manifold") {}
};

// One indexed mesh as a file holds it: positions, triangle corners, and per corner a uv.
struct FileMesh {
  std::string name;
  std::vector<Vec3f> positions;
  std::vector<std::uint32_t> indices;
  std::vector<Vec2f> cornerUvs;  // one per index; empty when the format has none
};

std::vector<FileMesh> readWithAssimp(const fs::path& path) {
  Assimp::Importer importer;
  // No post-processing: aiProcess_JoinIdenticalVertices would weld what the file keeps apart.
  const aiScene* s = importer.ReadFile(path.string(), 0);
  std::vector<FileMesh> out;
  if (s == nullptr) {
    ADD_FAILURE() << "assimp could not read " << path << ": " << importer.GetErrorString();
    return out;
  }
  for (unsigned m = 0; m < s->mNumMeshes; ++m) {
    const aiMesh* a = s->mMeshes[m];
    FileMesh f;
    f.name = a->mName.C_Str();
    for (unsigned v = 0; v < a->mNumVertices; ++v)
      f.positions.emplace_back(a->mVertices[v].x, a->mVertices[v].y, a->mVertices[v].z);
    for (unsigned t = 0; t < a->mNumFaces; ++t) {
      EXPECT_EQ(a->mFaces[t].mNumIndices, 3U) << path;
      for (unsigned k = 0; k < a->mFaces[t].mNumIndices; ++k) {
        const unsigned v = a->mFaces[t].mIndices[k];
        f.indices.push_back(v);
        if (a->HasTextureCoords(0))
          f.cornerUvs.emplace_back(a->mTextureCoords[0][v].x, a->mTextureCoords[0][v].y);
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

// The PLY as knitsim writes it (binary little-endian, 27-byte vertices: x y z nx ny nz float,
// red green blue uchar; faces `uchar 3, uint × 3`), read by the test itself: positions and faces.
FileMesh readPly(const fs::path& path) {
  const std::string bytes = test::readFile(path);
  FileMesh f;
  const std::size_t end = bytes.find("end_header\n");
  if (end == std::string::npos) {
    ADD_FAILURE() << path << " has no end_header";
    return f;
  }
  std::istringstream header(bytes.substr(0, end));
  std::size_t vertices = 0, faces = 0;
  for (std::string line; std::getline(header, line);) {
    std::istringstream l(line);
    std::string a, b;
    std::size_t n = 0;
    if (l >> a >> b >> n && a == "element") (b == "vertex" ? vertices : faces) = n;
  }
  std::size_t at = end + 11;
  if (bytes.size() != at + 27 * vertices + 13 * faces) {
    ADD_FAILURE() << path << ": " << bytes.size() << " bytes for " << vertices << " vertices and "
                  << faces << " faces";
    return f;
  }
  for (std::size_t v = 0; v < vertices; ++v, at += 27) {
    Vec3f p;
    std::memcpy(p.data(), bytes.data() + at, 12);
    f.positions.push_back(p);
  }
  for (std::size_t t = 0; t < faces; ++t, at += 13) {
    EXPECT_EQ(bytes[at], 3) << path << " face " << t;
    for (std::size_t k = 0; k < 3; ++k) {
      std::uint32_t v = 0;
      std::memcpy(&v, bytes.data() + at + 1 + 4 * k, 4);
      f.indices.push_back(v);
    }
  }
  return f;
}

// assimp's PLY reader (5.2 and later) skips what it takes for a line end after `end_header`, even
// in a binary file: one whose first vertex starts with such a byte is read shifted. Such files
// are checked by readPly alone.
bool assimpMisreadsPly(const fs::path& path) {
  const std::string bytes = test::readFile(path);
  const std::size_t end = bytes.find("end_header\n") + 11;
  if (end >= bytes.size()) return false;
  const char first = bytes[end];
  return first == '\n' || first == '\r' || first == '\0' || first == '\f';
}

// The PLY by the test's reader, and by assimp where assimp reads it: both must agree.
FileMesh readPlyChecked(const fs::path& path) {
  FileMesh own = readPly(path);
  if (!assimpMisreadsPly(path)) {
    const std::vector<FileMesh> a = readWithAssimp(path);
    EXPECT_EQ(a.size(), 1U) << path << ": PLY has one vertex list";
    if (a.size() == 1) {
      EXPECT_EQ(a[0].positions, own.positions) << path;
      EXPECT_EQ(a[0].indices, own.indices) << path;
    }
  }
  return own;
}

// assimp's OBJ reader makes a vertex of every face corner, so the shared indices are read from
// the file: its v, vt and f lines, one mesh per `o`, indices made local to the object's v range.
struct ObjFile {
  std::vector<FileMesh> meshes;
  std::size_t vertices = 0;  // v lines
  std::size_t uvs = 0;       // vt lines
};

ObjFile readObj(const fs::path& path) {
  std::ifstream in(path);
  ObjFile obj;
  std::vector<Vec3f> positions;
  std::vector<Vec2f> uvs;
  std::string line;
  std::vector<std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>>> corners;  // v, vt
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "o") {
      obj.meshes.push_back({});
      corners.emplace_back();
      s >> obj.meshes.back().name;
    } else if (tag == "v") {
      Vec3f p;
      s >> p.x() >> p.y() >> p.z();
      positions.push_back(p);
    } else if (tag == "vt") {
      Vec2f t;
      s >> t.x() >> t.y();
      uvs.push_back(t);
    } else if (tag == "f") {
      std::string corner;
      int count = 0;
      while (s >> corner) {
        unsigned long v = 0, vt = 0, vn = 0;
        char slash1 = 0, slash2 = 0;
        std::istringstream c(corner);
        c >> v >> slash1 >> vt >> slash2 >> vn;
        EXPECT_TRUE(c && slash1 == '/' && slash2 == '/') << "corner '" << corner << "' of " << path;
        EXPECT_EQ(v, vn) << "a corner's normal is its vertex's: " << corner;
        corners.back().first.push_back(static_cast<std::uint32_t>(v - 1));
        corners.back().second.push_back(static_cast<std::uint32_t>(vt - 1));
        ++count;
      }
      EXPECT_EQ(count, 3) << line;
    }
  }
  obj.vertices = positions.size();
  obj.uvs = uvs.size();
  // Each object's positions: the v lines its corners use, renumbered from 0.
  for (std::size_t m = 0; m < obj.meshes.size(); ++m) {
    FileMesh& f = obj.meshes[m];
    const auto& [v, vt] = corners[m];
    if (v.empty()) continue;
    const std::uint32_t lo = *std::min_element(v.begin(), v.end());
    const std::uint32_t hi = *std::max_element(v.begin(), v.end());
    f.positions.assign(positions.begin() + lo, positions.begin() + hi + 1);
    for (std::size_t k = 0; k < v.size(); ++k) {
      f.indices.push_back(v[k] - lo);
      EXPECT_LT(vt[k], uvs.size());
      f.cornerUvs.push_back(vt[k] < uvs.size() ? uvs[vt[k]] : Vec2f(0, 0));
    }
  }
  return obj;
}

// The largest jump of v between two corners of one triangle. Around a tube v steps by 1/sides
// (a cap's centre sits at v = 0.5), so without its seam a file would show a triangle spanning
// (sides - 1)/sides of the texture.
float widestUvSpan(const FileMesh& f) {
  float widest = 0.0F;
  for (std::size_t t = 0; t + 2 < f.cornerUvs.size(); t += 3)
    for (std::size_t a = 0; a < 3; ++a)
      widest = std::max(widest, std::abs(f.cornerUvs[t + a].y() - f.cornerUvs[t + (a + 1) % 3].y()));
  return widest;
}

struct PatternCase {
  std::string name;
  FabricSpec spec;
};

// Every built-in pattern of docs/patterns.md but the two that only mirror or widen another, and a
// two-colour jacquard (two yarns a course, each one closed tube).
std::vector<PatternCase> patternCases() {
  std::vector<PatternCase> cases;
  for (const char* name : {"jersey", "rib-1x1", "garter", "seed", "single-pique", "cross-miss"}) {
    FabricSpec spec;
    spec.pattern = builtinPattern(name);
    spec.patternName = name;
    cases.push_back({name, spec});
  }
  FabricSpec jacquard;
  jacquard.colorwork = parseColorChartText("0110\n1001\n", "two-colour.txt");
  jacquard.courseColors = {Rgb{0.8F, 0.1F, 0.1F}, Rgb{0.9F, 0.9F, 0.9F}};
  cases.push_back({"colourwork", jacquard});
  return cases;
}

struct Trial {
  int courses;
  int wales;
  SweepOptions options;
  [[nodiscard]] std::string describe(const std::string& pattern) const {
    std::ostringstream s;
    s << pattern << " " << courses << " x " << wales << ", sides " << options.sides << ", S "
      << options.samplesPerLoop << ", " << toString(options.style) << " "
      << toString(options.section.shape) << " (seed " << test::testSeed(700) << ")";
    return s.str();
  }
};

Trial randomTrial(std::mt19937& rng) {
  std::uniform_int_distribution<int> courses(2, 5);
  std::uniform_int_distribution<int> wales(2, 5);
  std::uniform_int_distribution<int> sides(3, 24);
  std::uniform_int_distribution<int> samples(4, 24);
  std::uniform_int_distribution<int> shape(0, 3);
  Trial t{courses(rng), wales(rng), {}};
  t.options.sides = sides(rng);
  t.options.samplesPerLoop = samples(rng);
  constexpr CrossSectionShape kShapes[] = {CrossSectionShape::Circle, CrossSectionShape::Ellipse,
                                           CrossSectionShape::Racetrack,
                                           CrossSectionShape::Lenticular};
  t.options.section = {kShapes[shape(rng)], 1.6};
  return t;
}

// A tube of n wales: n·S + 1 rings of `sides` vertices, each ring's vertex 0 once more in glTF.
std::size_t ringsOf(const Fabric& fabric, const SweepOptions& o) {
  return std::size_t(fabric.wales()) * std::size_t(o.samplesPerLoop) + 1;
}

void checkExports(const Fabric& fabric, const Trial& trial, const std::string& where) {
  const SweepOptions& o = trial.options;
  const std::size_t pieces = courseYarnPieces(fabric).size();
  const std::size_t rings = ringsOf(fabric, o);
  const std::size_t perPiece = rings * std::size_t(o.sides) + 2;  // rings and two cap centres
  const double d = fabric.loop().yarnDiameter;
  const double minArea = 1e-9 * d * d;  // mm²; a GLB holds metres
  ScratchDir dir;

  // PLY: one vertex list for every piece.
  exportFabric(fabric, o, dir.path() / "f.ply");
  {
    const FileMesh ply = readPlyChecked(dir.path() / "f.ply");
    const test::ManifoldReport r = test::checkManifold(ply.positions, ply.indices, minArea);
    EXPECT_TRUE(r.closedManifold()) << "PLY " << where << ": " << r.describe();
    EXPECT_EQ(r.components, pieces) << "PLY " << where;
    EXPECT_EQ(ply.positions.size(), pieces * perPiece) << "PLY " << where;
  }

  // OBJ: shared v per object, the seam in vt only.
  exportFabric(fabric, o, dir.path() / "f.obj");
  {
    const ObjFile obj = readObj(dir.path() / "f.obj");
    ASSERT_EQ(obj.meshes.size(), pieces) << where;
    EXPECT_EQ(obj.vertices, pieces * perPiece) << "OBJ " << where;
    EXPECT_EQ(obj.uvs, pieces * (perPiece + rings)) << "OBJ: one more uv a ring " << where;
    for (const FileMesh& m : obj.meshes) {
      const test::ManifoldReport r = test::checkManifold(m.positions, m.indices, minArea);
      EXPECT_TRUE(r.closedManifold()) << "OBJ " << m.name << " " << where << ": " << r.describe();
      EXPECT_EQ(r.components, 1U) << "OBJ " << m.name << " " << where;
      EXPECT_LE(widestUvSpan(m), 0.5F + 1e-6F) << "OBJ " << m.name << " " << where;
    }
    // assimp reads it too, every triangle.
    std::size_t triangles = 0;
    for (const FileMesh& m : readWithAssimp(dir.path() / "f.obj")) triangles += m.indices.size() / 3;
    std::size_t expected = 0;
    for (const FileMesh& m : obj.meshes) expected += m.indices.size() / 3;
    EXPECT_EQ(triangles, expected) << "OBJ " << where;
  }

  // GLB: one mesh per piece; each ring's vertex 0 twice (its uvs v = 0 and v = 1), nothing else.
  exportFabric(fabric, o, dir.path() / "f.glb");
  {
    const std::vector<FileMesh> glb = readWithAssimp(dir.path() / "f.glb");
    ASSERT_EQ(glb.size(), pieces) << where;
    for (const FileMesh& m : glb) {
      EXPECT_EQ(m.positions.size(), perPiece + rings) << "GLB " << m.name << " " << where;
      EXPECT_EQ(test::distinctPositions(m.positions), perPiece) << "GLB " << m.name << " " << where;
      const std::vector<std::uint32_t> welded = test::weldByPosition(m.positions, m.indices);
      const test::ManifoldReport r = test::checkManifold(m.positions, welded, 1e-6 * minArea);
      EXPECT_EQ(r.unused, rings) << "GLB " << m.name << " " << where;
      EXPECT_TRUE(r.notTwice == 0 && r.repeatedDirected == 0 && r.degenerate == 0 &&
                  r.components == 1 && r.notSpheres == 0)
          << "GLB " << m.name << " welded by position, " << where << ": " << r.describe();
      // By index, only the seam is open: its line of edges down the tube and across both caps to
      // their centres, on either side.
      const test::ManifoldReport raw = test::checkManifold(m.positions, m.indices, 1e-6 * minArea);
      EXPECT_EQ(raw.notTwice, 2 * (rings - 1) + 4) << "GLB " << m.name << " " << where;
      EXPECT_LE(widestUvSpan(m), 0.5F + 1e-6F) << "GLB " << m.name << " " << where;
    }
  }
}

TEST(ManifoldExport, EveryPatternClosedByIndexInPlyObjAndGlb) {
  std::mt19937 rng(test::testSeed(700));
  const int trials = test::kOptimizedBuild ? 3 : 1;
  for (const PatternCase& c : patternCases()) {
    for (int trial = 0; trial < trials; ++trial) {
      const Trial t = randomTrial(rng);
      FabricSpec spec = c.spec;
      spec.courses = t.courses;
      spec.wales = t.wales;
      spec.loop = test::randomLoop(rng);
      const Fabric fabric(spec);
      std::ostringstream where;
      where << t.describe(c.name) << ", " << fabric.loop();
      SCOPED_TRACE(where.str());
      checkExports(fabric, t, where.str());
    }
  }
}

// The library's course mesh itself: closed by index, its seam a second uv of each ring's vertex 0,
// and seamSplit (the glTF layout) closed once welded.
TEST(ManifoldExport, CourseMeshClosedByIndexWithItsSeamApart) {
  std::mt19937 rng(test::testSeed(701));
  for (const PatternCase& c : patternCases()) {
    const Trial t = randomTrial(rng);
    FabricSpec spec = c.spec;
    spec.courses = t.courses;
    spec.wales = t.wales;
    const Fabric fabric(spec);
    const std::string where = t.describe(c.name);
    const double d = fabric.loop().yarnDiameter;
    CourseSweeper sweeper(fabric, t.options);
    for (const auto& [course, slot] : courseYarnPieces(fabric)) {
      const TriangleMesh& mesh = sweeper.sweep(course, slot);
      const test::ManifoldReport r = test::checkManifold(mesh, 1e-9 * d * d);
      EXPECT_TRUE(r.closedManifold()) << where << " course " << course << ": " << r.describe();
      EXPECT_EQ(r.components, 1U) << where;
      EXPECT_GT(signedVolume(mesh), 0.0) << where;
      ASSERT_EQ(mesh.uvIndices.size(), mesh.indices.size()) << where;
      ASSERT_EQ(mesh.seamVertices.size(), ringsOf(fabric, t.options)) << where;
      for (std::size_t k = 0; k < mesh.indices.size(); ++k) {
        const std::uint32_t uv = mesh.uvIndices[k];
        if (uv == mesh.indices[k]) continue;
        ASSERT_GE(uv, mesh.vertexCount()) << where;
        ASSERT_EQ(mesh.seamVertices[uv - mesh.vertexCount()], mesh.indices[k]) << where;
      }
      const TriangleMesh split = seamSplit(mesh);
      EXPECT_EQ(split.vertexCount(), mesh.vertexCount() + mesh.seamVertices.size());
      EXPECT_FALSE(split.hasSeam());
      EXPECT_EQ(weldedIndices(split), mesh.indices) << where << ": welding undoes the split";
    }
  }
}

// Sphere chains (--style spheres): every sphere a closed piece of its own, by index.
TEST(ManifoldExport, SphereChainsClosedByIndex) {
  std::mt19937 rng(test::testSeed(702));
  for (const char* name : {"jersey", "cross-miss"}) {
    Trial t = randomTrial(rng);
    t.options.style = YarnStyle::Spheres;
    t.options.samplesPerLoop = std::min(t.options.samplesPerLoop, 8);
    FabricSpec spec;
    spec.pattern = builtinPattern(name);
    spec.patternName = name;
    spec.courses = t.courses;
    spec.wales = t.wales;
    const Fabric fabric(spec);
    const std::string where = t.describe(name);
    const double d = fabric.loop().yarnDiameter;
    const std::size_t spheres = courseYarnPieces(fabric).size() * (ringsOf(fabric, t.options));
    ScratchDir dir;
    exportFabric(fabric, t.options, dir.path() / "s.ply");
    const FileMesh ply = readPlyChecked(dir.path() / "s.ply");
    const test::ManifoldReport r = test::checkManifold(ply.positions, ply.indices, 1e-12 * d * d);
    EXPECT_TRUE(r.closedManifold()) << "PLY " << where << ": " << r.describe();
    EXPECT_EQ(r.components, spheres) << "PLY " << where;
    exportFabric(fabric, t.options, dir.path() / "s.obj");
    for (const FileMesh& m : readObj(dir.path() / "s.obj").meshes) {
      const test::ManifoldReport o = test::checkManifold(m.positions, m.indices, 1e-12 * d * d);
      EXPECT_TRUE(o.closedManifold()) << "OBJ " << m.name << " " << where << ": " << o.describe();
    }
  }
}

}  // namespace
}  // namespace knitsim
