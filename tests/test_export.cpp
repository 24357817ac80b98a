// Mesh export: golden bytes of the binary writers on a hand-made tetrahedron, every format read
// back by assimp, glTF files checked by the Khronos glTF-Validator, atomic writes, and the
// `knitsim export` command.

#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cctype>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/surface/sweep.hpp"
#include "process.hpp"
#include "temp_dir.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// --- Helpers ------------------------------------------------------------------------------------

// "00 00 80 3f" -> those bytes: how the golden tests spell what they expect. White space is
// ignored; digits are read in pairs.
std::string hexBytes(const std::string& text) {
  std::string digits;
  for (const char c : text)
    if (std::isspace(static_cast<unsigned char>(c)) == 0) digits.push_back(c);
  EXPECT_EQ(digits.size() % 2, 0u) << "odd number of hex digits";
  std::string bytes;
  for (size_t i = 0; i + 1 < digits.size(); i += 2)
    bytes.push_back(static_cast<char>(std::stoi(digits.substr(i, 2), nullptr, 16)));
  return bytes;
}

std::string toHexDump(const std::string& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    const auto b = static_cast<unsigned char>(bytes[i]);
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
    out += (i % 16 == 15) ? '\n' : ' ';
  }
  return out;
}

// Where two byte strings first differ, for failure messages.
std::string firstDifference(const std::string& a, const std::string& b) {
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  return "sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
         ", first difference at byte " + std::to_string(i) + "\ngot:\n" + toHexDump(a) +
         "\nexpected:\n" + toHexDump(b);
}

std::uint32_t readU32(const std::string& bytes, size_t at) {
  std::uint32_t v = 0;
  for (size_t k = 4; k-- > 0;) v = v << 8 | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

// A test's own base64 decoder, so the .gltf data URI is not checked by the code that wrote it.
std::string decodeBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const size_t v = alphabet.find(c);
    if (v == std::string::npos) ADD_FAILURE() << "not base64: '" << c << "'";
    acc = acc << 6 | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFFu));
    }
  }
  return out;
}

// The unit tetrahedron: corners at the origin and on the three axes, counter-clockwise from
// outside. Every coordinate is 0 or ±1, so the golden bytes can be written out by hand.
MeshScene tetrahedronScene() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.normals = {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.5F, 1}};
  m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  MeshScene scene;
  scene.materials = {{"pink", Rgb{1.0F, 0.2F, 0.5F}}};
  scene.meshes = {{"tetra", std::move(m), 0}};
  return scene;
}

// A seeded random scene: 1 to 4 meshes over 1 to 3 materials, every vertex and material used by a triangle
// (OBJ readers only keep vertices that faces use) and all positions distinct.
MeshScene randomScene(std::mt19937& rng) {
  std::uniform_real_distribution<float> coord(-5.0F, 5.0F);
  std::uniform_real_distribution<float> u01(0.0F, 1.0F);
  std::normal_distribution<float> gauss(0.0F, 1.0F);
  MeshScene scene;
  const int meshes = std::uniform_int_distribution<int>(1, 4)(rng);
  // Every material used (readers drop unused ones): at most one per mesh.
  const int materials = std::uniform_int_distribution<int>(1, std::min(3, meshes))(rng);
  for (int k = 0; k < materials; ++k)
    scene.materials.push_back({"m" + std::to_string(k), Rgb{u01(rng), u01(rng), u01(rng)}});
  for (int k = 0; k < meshes; ++k) {
    TriangleMesh m;
    const auto n = static_cast<std::uint32_t>(std::uniform_int_distribution<int>(3, 40)(rng));
    for (std::uint32_t v = 0; v < n; ++v) {
      m.positions.emplace_back(coord(rng), coord(rng), coord(rng));
      Vec3f normal(gauss(rng), gauss(rng), gauss(rng));
      if (normal.norm() < 1e-3F) normal = Vec3f::UnitZ();
      m.normals.push_back(normal.normalized());
      m.uvs.emplace_back(u01(rng), u01(rng));
    }
    for (std::uint32_t v = 0; v < n; ++v) {
      m.indices.insert(m.indices.end(), {v, (v + 1) % n, (v + 2) % n});
    }
    const int extra = std::uniform_int_distribution<int>(0, 10)(rng);
    std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
    for (int t = 0; t < extra; ++t) {
      const std::uint32_t a = pick(rng);
      const std::uint32_t b = (a + 1 + pick(rng) % (n - 1)) % n;
      std::uint32_t c = pick(rng);
      while (c == a || c == b) c = (c + 1) % n;
      m.indices.insert(m.indices.end(), {a, b, c});
    }
    const auto material = static_cast<std::uint32_t>(k % materials);
    scene.meshes.push_back({"mesh_" + std::to_string(k), std::move(m), material});
  }
  return scene;
}

std::string describe(const MeshScene& scene) {
  std::string s = std::to_string(scene.meshes.size()) + " meshes, " +
                  std::to_string(scene.materials.size()) + " materials:";
  for (const SceneMesh& part : scene.meshes)
    s += " " + part.name + "(" + std::to_string(part.mesh.vertexCount()) + "v " +
         std::to_string(part.mesh.triangleCount()) + "t m" + std::to_string(part.material) + ")";
  return s;
}

std::string written(void (*write)(std::ostream&, const MeshScene&), const MeshScene& scene) {
  std::ostringstream out;
  write(out, scene);
  return out.str();
}

// The MTL file an OBJ refers to (its mtllib line).
std::string objMtlName(const fs::path& obj) {
  const std::string text = test::readFile(obj);
  const std::size_t at = text.find("\nmtllib ");
  if (at == std::string::npos) {
    ADD_FAILURE() << obj << " has no mtllib";
    return {};
  }
  const std::size_t start = at + 8;
  return text.substr(start, text.find('\n', start) - start);
}

// Each test file's scratch folders carry its own prefix.
class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("knitsim_export") {}
};

// A small striped fabric: three courses, two colours (the third course repeats the first).
Fabric stripedFabric(int courses = 3, int wales = 4) {
  FabricSpec spec;
  spec.courses = courses;
  spec.wales = wales;
  spec.courseColors = {Rgb{0.8F, 0.1F, 0.1F}, Rgb{0.1F, 0.2F, 0.7F}};
  return Fabric(spec);
}

SweepOptions smallSweep() {
  SweepOptions options;
  options.samplesPerLoop = 8;
  options.sides = 6;
  return options;
}

// --- Formats from file names --------------------------------------------------------------------

TEST(MeshFormat, FromExtensionCaseInsensitive) {
  EXPECT_EQ(meshFormatFromPath("a/b/fabric.glb"), MeshFormat::Glb);
  EXPECT_EQ(meshFormatFromPath("fabric.GLTF"), MeshFormat::Gltf);
  EXPECT_EQ(meshFormatFromPath("fabric.Ply"), MeshFormat::Ply);
  EXPECT_EQ(meshFormatFromPath("x.y.obj"), MeshFormat::Obj);
  EXPECT_EQ(meshFormatFromPath("fabric.stl"), MeshFormat::Stl);
  for (const MeshFormat f :
       {MeshFormat::Glb, MeshFormat::Gltf, MeshFormat::Ply, MeshFormat::Obj, MeshFormat::Stl})
    EXPECT_EQ(meshFormatFromPath("f" + std::string(meshFormatExtension(f))), f);
}

TEST(MeshFormat, UnknownExtensionNamesOutputAndListsTheAllowed) {
  for (const char* path : {"fabric.fbx", "fabric", "fabric.glb.tmp", "dir.obj/file"}) {
    try {
      static_cast<void>(meshFormatFromPath(path));
      ADD_FAILURE() << path << " was accepted";
    } catch (const InvalidParameterError& e) {
      EXPECT_EQ(e.field(), "output") << path;
      EXPECT_NE(std::string(e.what()).find(".glb, .gltf, .ply, .obj, .stl"), std::string::npos)
          << e.what();
    }
  }
}

// --- Scene checks -------------------------------------------------------------------------------

TEST(MeshScene, ValidateRejectsInconsistentMeshes) {
  const auto expectRejected = [](const std::string& what, auto&& spoil) {
    MeshScene scene = tetrahedronScene();
    spoil(scene);
    EXPECT_THROW(scene.validate(), InvalidInputError) << what;
    std::ostringstream out;
    EXPECT_THROW(writeGlb(out, scene), InvalidInputError) << what;
    EXPECT_THROW(writePly(out, scene), InvalidInputError) << what;
  };
  EXPECT_NO_THROW(tetrahedronScene().validate());
  expectRejected("missing normal", [](MeshScene& s) { s.meshes[0].mesh.normals.pop_back(); });
  expectRejected("extra uv", [](MeshScene& s) { s.meshes[0].mesh.uvs.emplace_back(0, 0); });
  expectRejected("partial triangle", [](MeshScene& s) { s.meshes[0].mesh.indices.push_back(0); });
  expectRejected("index out of range", [](MeshScene& s) { s.meshes[0].mesh.indices[4] = 4; });
  expectRejected("material out of range", [](MeshScene& s) { s.meshes[0].material = 1; });
  expectRejected("zero normal", [](MeshScene& s) { s.meshes[0].mesh.normals[2].setZero(); });
  expectRejected("nan position",
                 [](MeshScene& s) { s.meshes[0].mesh.positions[1].x() = std::nanf(""); });
  expectRejected("space in a name", [](MeshScene& s) { s.meshes[0].name = "a b"; });
  expectRejected("empty material name", [](MeshScene& s) { s.materials[0].name.clear(); });
  expectRejected("colour above 1", [](MeshScene& s) { s.materials[0].color.g = 1.5F; });
  // A seam: vertex 1's second uv, taken by the second triangle's corner at vertex 1.
  const auto withSeam = [](MeshScene& s) {
    TriangleMesh& m = s.meshes[0].mesh;
    m.seamVertices = {1};
    m.seamUvs = {{1, 1}};
    m.uvIndices = m.indices;
    m.uvIndices[3 + 1] = 4;  // indices[4] is vertex 1
  };
  {
    MeshScene seam = tetrahedronScene();
    withSeam(seam);
    EXPECT_NO_THROW(seam.validate());
  }
  expectRejected("seam uv missing", [&](MeshScene& s) {
    withSeam(s);
    s.meshes[0].mesh.seamUvs.clear();
  });
  expectRejected("uv indices short", [&](MeshScene& s) {
    withSeam(s);
    s.meshes[0].mesh.uvIndices.pop_back();
  });
  expectRejected("seam uv of another vertex", [&](MeshScene& s) {
    withSeam(s);
    s.meshes[0].mesh.uvIndices[0] = 4;  // indices[0] is vertex 0, the seam copy is vertex 1's
  });
  expectRejected("seam vertex out of range", [&](MeshScene& s) {
    withSeam(s);
    s.meshes[0].mesh.seamVertices[0] = 4;
  });
  expectRejected("seam without uv indices", [&](MeshScene& s) {
    withSeam(s);
    s.meshes[0].mesh.uvIndices.clear();
  });
}

// A seam in each format: PLY ignores it, OBJ writes the second uv as a vt of its own and points
// the corner at it, glTF copies the vertex.
TEST(MeshScene, SeamInEveryFormat) {
  MeshScene scene = tetrahedronScene();
  TriangleMesh& m = scene.meshes[0].mesh;
  m.seamVertices = {1};
  m.seamUvs = {{0.25F, 1}};
  m.uvIndices = m.indices;
  m.uvIndices[4] = 4;  // second triangle (0, 1, 3): its corner at vertex 1 takes the seam uv
  MeshScene plain = tetrahedronScene();
  EXPECT_EQ(written(writePly, scene), written(writePly, plain));
  std::ostringstream obj;
  writeObj(obj, scene, "t.mtl");
  const std::string text = obj.str();
  EXPECT_NE(text.find("\nvt 0.25 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nf 1/1/1 2/5/2 4/4/4\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nf 1/1/1 3/3/3 2/2/2\n"), std::string::npos) << text;
  const std::string glb = written(writeGlb, scene);
  const json doc = json::parse(glb.substr(20, readU32(glb, 12)));
  EXPECT_EQ(doc["accessors"][0]["count"], 5);
  EXPECT_EQ(doc["accessors"][3]["count"], 12);
}

// --- Golden bytes -------------------------------------------------------------------------------

// Little-endian floats: 0 = 00 00 00 00, 1 = 00 00 80 3f, -1 = 00 00 80 bf, 0.5 = 00 00 00 3f.
TEST(GoldenBytes, PlyTetrahedron) {
  const std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment generated by knitsim; units: millimetres\n"
      "element vertex 4\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "element face 4\n"
      "property list uchar uint vertex_indices\n"
      "end_header\n";
  // x y z nx ny nz, then the colour (1, 0.2, 0.5) as bytes: 255, 51, round(127.5) = 128.
  const std::string vertices = hexBytes(
      "00 00 00 00  00 00 00 00  00 00 00 00   00 00 00 00  00 00 00 00  00 00 80 bf  ff 33 80"
      "00 00 80 3f  00 00 00 00  00 00 00 00   00 00 80 3f  00 00 00 00  00 00 00 00  ff 33 80"
      "00 00 00 00  00 00 80 3f  00 00 00 00   00 00 00 00  00 00 80 3f  00 00 00 00  ff 33 80"
      "00 00 00 00  00 00 00 00  00 00 80 3f   00 00 00 00  00 00 00 00  00 00 80 3f  ff 33 80");
  const std::string faces = hexBytes(
      "03  00 00 00 00  02 00 00 00  01 00 00 00"
      "03  00 00 00 00  01 00 00 00  03 00 00 00"
      "03  00 00 00 00  03 00 00 00  02 00 00 00"
      "03  01 00 00 00  02 00 00 00  03 00 00 00");
  const std::string expected = header + vertices + faces;
  const std::string got = written(writePly, tetrahedronScene());
  EXPECT_EQ(got, expected) << firstDifference(got, expected);
}

TEST(GoldenBytes, StlTetrahedron) {
  std::string header = "knitsim binary STL; units: millimetres";
  header.resize(80, '\0');
  // Per facet: normal, three corners, a zero attribute word. The slanted facet's normal is
  // (1, 1, 1)/sqrt(3); 1/sqrt(3) = 0.57735027 rounds to the float 3f13cd3a.
  const std::string body = hexBytes(
      "04 00 00 00"
      "00 00 00 00  00 00 00 00  00 00 80 bf "  // (0, 0, -1): corners 0, 2, 1
      "00 00 00 00  00 00 00 00  00 00 00 00   00 00 00 00  00 00 80 3f  00 00 00 00 "
      "00 00 80 3f  00 00 00 00  00 00 00 00   00 00"
      "00 00 00 00  00 00 80 bf  00 00 00 00 "  // (0, -1, 0): corners 0, 1, 3
      "00 00 00 00  00 00 00 00  00 00 00 00   00 00 80 3f  00 00 00 00  00 00 00 00 "
      "00 00 00 00  00 00 00 00  00 00 80 3f   00 00"
      "00 00 80 bf  00 00 00 00  00 00 00 00 "  // (-1, 0, 0): corners 0, 3, 2
      "00 00 00 00  00 00 00 00  00 00 00 00   00 00 00 00  00 00 00 00  00 00 80 3f "
      "00 00 00 00  00 00 80 3f  00 00 00 00   00 00"
      "3a cd 13 3f  3a cd 13 3f  3a cd 13 3f "  // (1, 1, 1)/sqrt(3): corners 1, 2, 3
      "00 00 80 3f  00 00 00 00  00 00 00 00   00 00 00 00  00 00 80 3f  00 00 00 00 "
      "00 00 00 00  00 00 00 00  00 00 80 3f   00 00");
  const std::string expected = header + body;
  const std::string got = written(writeStl, tetrahedronScene());
  EXPECT_EQ(got, expected) << firstDifference(got, expected);
  EXPECT_EQ(got.size(), 84u + 50u * 4u);
}

// The GLB container and BIN chunk byte for byte; the JSON chunk compared as a document, since
// key order and number spelling are the JSON library's business.
TEST(GoldenBytes, GlbTetrahedron) {
  const std::string got = written(writeGlb, tetrahedronScene());
  ASSERT_GE(got.size(), 28u);
  EXPECT_EQ(got.substr(0, 8), hexBytes("67 6c 54 46  02 00 00 00"));  // "glTF", version 2
  EXPECT_EQ(readU32(got, 8), got.size());
  const std::uint32_t jsonLength = readU32(got, 12);
  EXPECT_EQ(got.substr(16, 4), "JSON");
  EXPECT_EQ(jsonLength % 4, 0u);
  ASSERT_LE(20 + jsonLength + 8, got.size());
  const std::string text = got.substr(20, jsonLength);
  const size_t end = text.find_last_not_of(' ');
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(text[end], '}');
  EXPECT_LT(text.size() - end - 1, 4u) << "padding is at most three spaces";

  // Positions in metres: 1 mm = 0.001 m = 6f 12 83 3a. Then normals; then uvs with v flipped to
  // glTF's top-left origin ((0,0) (1,0) (0,1) (0.5,1) become (0,1) (1,1) (0,0) (0.5,0)); then
  // the indices as uint32. 48 + 48 + 32 + 48 = 176 bytes, a multiple of 4: no padding.
  const std::string bin = hexBytes(
      "00 00 00 00 00 00 00 00 00 00 00 00  6f 12 83 3a 00 00 00 00 00 00 00 00 "
      "00 00 00 00 6f 12 83 3a 00 00 00 00  00 00 00 00 00 00 00 00 6f 12 83 3a "
      "00 00 00 00 00 00 00 00 00 00 80 bf  00 00 80 3f 00 00 00 00 00 00 00 00 "
      "00 00 00 00 00 00 80 3f 00 00 00 00  00 00 00 00 00 00 00 00 00 00 80 3f "
      "00 00 00 00 00 00 80 3f  00 00 80 3f 00 00 80 3f  00 00 00 00 00 00 00 00 "
      "00 00 00 3f 00 00 00 00 "
      "00 00 00 00 02 00 00 00 01 00 00 00  00 00 00 00 01 00 00 00 03 00 00 00 "
      "00 00 00 00 03 00 00 00 02 00 00 00  01 00 00 00 02 00 00 00 03 00 00 00");
  const size_t binAt = 20 + jsonLength;
  EXPECT_EQ(readU32(got, binAt), bin.size());
  EXPECT_EQ(got.substr(binAt + 4, 4), hexBytes("42 49 4e 00"));  // "BIN\0"
  const std::string gotBin = got.substr(binAt + 8);
  EXPECT_EQ(gotBin, bin) << firstDifference(gotBin, bin);

  json doc = json::parse(text);
  // baseColorFactor: sRGB (1, 0.2, 0.5) through the sRGB transfer function, ((c + 0.055) /
  // 1.055)^2.4: (1, 0.0331048, 0.2140411).
  const json factor = doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"];
  ASSERT_EQ(factor.size(), 4u);
  EXPECT_NEAR(factor[0].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(factor[1].get<double>(), 0.0331048, 1e-6);
  EXPECT_NEAR(factor[2].get<double>(), 0.2140411, 1e-6);
  EXPECT_EQ(factor[3].get<double>(), 1.0);
  doc["materials"][0]["pbrMetallicRoughness"].erase("baseColorFactor");
  const double mm = static_cast<double>(0.001F);
  const json expected = {
      {"asset",
       {{"version", "2.0"},
        {"generator", "knitsim"},
        {"extras", {{"units", "metres (the model's millimetres times 0.001)"}}}}},
      {"scene", 0},
      {"scenes", {{{"name", "fabric"}, {"nodes", {0}}}}},
      {"nodes", {{{"name", "tetra"}, {"mesh", 0}}}},
      {"materials",
       {{{"name", "pink"},
         {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.9}}}}}},
      {"meshes",
       {{{"name", "tetra"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
            {"indices", 3},
            {"material", 0},
            {"mode", 4}}}}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
         {"min", {0.0, 0.0, 0.0}}, {"max", {mm, mm, mm}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5125}, {"count", 12}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}, {"target", 34962}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}, {"target", 34962}},
        {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}, {"target", 34962}},
        {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 48}, {"target", 34963}}}},
      {"buffers", {{{"byteLength", 176}}}},
  };
  EXPECT_EQ(doc, expected) << "got\n" << doc.dump(1) << "\nexpected\n" << expected.dump(1);
}

// The .gltf is the .glb's document with the BIN chunk as a base64 data URI.
TEST(Gltf, DataUriHoldsTheGlbBuffer) {
  std::mt19937 rng(test::testSeed(3));
  for (int trial = 0; trial < 20; ++trial) {
    const MeshScene scene = randomScene(rng);
    const std::string glb = written(writeGlb, scene);
    const json gltf = json::parse(written(writeGltf, scene));
    const std::uint32_t jsonLength = readU32(glb, 12);
    json fromGlb = json::parse(glb.substr(20, jsonLength));
    const std::string bin = glb.substr(20 + jsonLength + 8);
    const std::string uri = gltf["buffers"][0]["uri"];
    const std::string prefix = "data:application/octet-stream;base64,";
    ASSERT_EQ(uri.rfind(prefix, 0), 0u) << uri.substr(0, 60);
    const std::string decoded = decodeBase64(uri.substr(prefix.size()));
    EXPECT_EQ(decoded, bin) << "seed " << test::testSeed(3) << " trial " << trial << ": "
                            << describe(scene);
    fromGlb["buffers"][0]["uri"] = uri;
    EXPECT_EQ(gltf, fromGlb) << describe(scene);
  }
}

// A name that is not UTF-8 does not fail the export: the JSON holds U+FFFD in its place.
TEST(Gltf, NonUtf8NameIsReplaced) {
  MeshScene scene = tetrahedronScene();
  scene.meshes[0].name = "tetra\xff";
  const json doc = json::parse(written(writeGltf, scene));
  EXPECT_EQ(doc["meshes"][0]["name"], "tetra\xef\xbf\xbd");
  EXPECT_NO_THROW(static_cast<void>(written(writeGlb, scene)));
}

// --- Read back by assimp ------------------------------------------------------------------------

struct ReadBack {
  size_t meshes = 0;
  size_t vertices = 0;
  size_t faces = 0;
  size_t materials = 0;
  std::set<std::string> materialNames;  //!< without the unnamed default some importers add
  std::set<std::pair<std::string, std::string>> meshMaterials;  //!< (mesh name, material name)
};

ReadBack readWithAssimp(const fs::path& path, unsigned flags) {
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(path.string(), flags);
  ReadBack r;
  if (s == nullptr) {
    ADD_FAILURE() << "assimp could not read " << path << ": " << importer.GetErrorString();
    return r;
  }
  r.meshes = s->mNumMeshes;
  for (unsigned k = 0; k < s->mNumMeshes; ++k) {
    r.vertices += s->mMeshes[k]->mNumVertices;
    r.faces += s->mMeshes[k]->mNumFaces;
    const unsigned material = s->mMeshes[k]->mMaterialIndex;
    EXPECT_LT(material, s->mNumMaterials);
    if (material < s->mNumMaterials)
      r.meshMaterials.emplace(s->mMeshes[k]->mName.C_Str(),
                              s->mMaterials[material]->GetName().C_Str());
  }
  // assimp 5.2's glTF 2 reader appends an unnamed default material; its OBJ reader a
  // "DefaultMaterial".
  r.materials = s->mNumMaterials;
  for (unsigned k = 0; k < s->mNumMaterials; ++k) {
    const std::string name = s->mMaterials[k]->GetName().C_Str();
    if (!name.empty() && name != "DefaultMaterial") r.materialNames.insert(name);
  }
  return r;
}

TEST(AssimpReadBack, EveryFormatGivesTheCounts) {
  std::mt19937 rng(test::testSeed(5));
  for (int trial = 0; trial < 10; ++trial) {
    const MeshScene scene = randomScene(rng);
    const std::string context =
        "seed " + std::to_string(test::testSeed(5)) + " trial " + std::to_string(trial) + ": " +
        describe(scene);
    const size_t v = scene.vertexCount();
    const size_t f = scene.triangleCount();
    const size_t m = scene.meshes.size();
    TempDir dir;
    std::set<std::string> names;
    for (const MeshMaterial& mat : scene.materials) names.insert(mat.name);
    std::set<std::pair<std::string, std::string>> meshMaterials;
    for (const SceneMesh& part : scene.meshes)
      meshMaterials.emplace(part.name, scene.materials[part.material].name);

    for (const char* ext : {".glb", ".gltf"}) {
      writeMeshFile(dir.path() / ("s" + std::string(ext)), scene);
      const ReadBack r = readWithAssimp(dir.path() / ("s" + std::string(ext)), 0);
      EXPECT_EQ(r.meshes, m) << ext << " " << context;
      EXPECT_EQ(r.vertices, v) << ext << " " << context;
      EXPECT_EQ(r.faces, f) << ext << " " << context;
      EXPECT_EQ(r.materialNames, names) << ext << " " << context;
      EXPECT_EQ(r.meshMaterials, meshMaterials) << ext << " " << context;
    }
    {
      writeMeshFile(dir.path() / "s.ply", scene);
      const ReadBack r = readWithAssimp(dir.path() / "s.ply", 0);
      EXPECT_EQ(r.meshes, 1u) << context;  // PLY has one vertex list
      EXPECT_EQ(r.vertices, v) << context;
      EXPECT_EQ(r.faces, f) << context;
    }
    {
      writeMeshFile(dir.path() / "s.stl", scene);
      const ReadBack r = readWithAssimp(dir.path() / "s.stl", 0);
      EXPECT_EQ(r.vertices, 3 * f) << context;  // STL has corners, not shared vertices
      EXPECT_EQ(r.faces, f) << context;
      EXPECT_EQ(fs::file_size(dir.path() / "s.stl"), 84 + 50 * f) << context;
    }
    {
      writeMeshFile(dir.path() / "s.obj", scene);
      EXPECT_TRUE(fs::exists(dir.path() / objMtlName(dir.path() / "s.obj"))) << context;
      // OBJ readers rebuild vertices per face corner; joining identical ones gives ours back.
      const ReadBack r = readWithAssimp(dir.path() / "s.obj", aiProcess_JoinIdenticalVertices);
      EXPECT_EQ(r.meshes, m) << context;
      EXPECT_EQ(r.vertices, v) << context;
      EXPECT_EQ(r.faces, f) << context;
      EXPECT_EQ(r.materialNames, names) << context;
      EXPECT_EQ(r.meshMaterials, meshMaterials) << context;
    }
  }
}

// A real swept fabric: one mesh per course, one material per distinct yarn colour.
TEST(AssimpReadBack, StripedFabricInEveryFormat) {
  const Fabric fabric = stripedFabric();
  const SweepOptions options = smallSweep();
  const std::vector<CourseMesh> courses = sweepFabric(fabric, options);
  size_t v = 0;
  size_t f = 0;
  size_t gltfVertices = 0;  // glTF repeats each seam vertex for its second uv
  for (const CourseMesh& c : courses) {
    v += c.mesh.vertexCount();
    f += c.mesh.triangleCount();
    gltfVertices += c.mesh.vertexCount() + c.mesh.seamVertices.size();
  }
  EXPECT_GT(gltfVertices, v);
  ASSERT_EQ(courses.size(), 3u);
  ASSERT_GT(f, 0u);
  TempDir dir;
  for (const char* ext : {".glb", ".gltf", ".ply", ".obj", ".stl"}) {
    const fs::path path = dir.path() / ("fabric" + std::string(ext));
    exportFabric(fabric, options, path);
    const ReadBack r = readWithAssimp(path, 0);
    EXPECT_EQ(r.faces, f) << ext;
    const std::string e(ext);
    if (e == ".glb" || e == ".gltf") {
      EXPECT_EQ(r.meshes, 3u) << ext;
      EXPECT_EQ(r.vertices, gltfVertices) << ext;
      EXPECT_EQ(r.materialNames, (std::set<std::string>{"yarn_cc1a1a", "yarn_1a33b3"})) << ext;
    } else if (e == ".ply") {
      EXPECT_EQ(r.vertices, v);
    } else if (e == ".obj") {
      EXPECT_EQ(r.meshes, 3u);
      EXPECT_EQ(r.materialNames, (std::set<std::string>{"yarn_cc1a1a", "yarn_1a33b3"}));
    }
    if (e == ".glb" || e == ".gltf" || e == ".obj") {
      const std::set<std::pair<std::string, std::string>> expected = {
          {"course_0", "yarn_cc1a1a"}, {"course_1", "yarn_1a33b3"}, {"course_2", "yarn_cc1a1a"}};
      EXPECT_EQ(r.meshMaterials, expected) << ext;
    }
  }
  // Nothing but the five files and the OBJ's MTL: no temporary files left behind.
  const std::string mtl = objMtlName(dir.path() / "fabric.obj");
  EXPECT_EQ(mtl.rfind("fabric.", 0), 0u) << mtl;
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"fabric.glb", "fabric.gltf", "fabric.ply",
                                                  "fabric.obj", mtl, "fabric.stl"}));
}

TEST(FabricScene, OneMaterialPerColourInOrderOfUse) {
  FabricSpec spec;
  spec.courses = 5;
  spec.wales = 2;
  // Colours cycle over courses: A B A C, then A again; yarns of equal colour share a material.
  const Rgb a{0.9F, 0.9F, 0.9F};
  const Rgb b{0.0F, 0.0F, 0.0F};
  const Rgb c{1.0F, 0.0F, 0.0F};
  spec.courseColors = {a, b, a, c};
  spec.courseYarnDiameters = {0.2, 0.2, 0.15, 0.2};
  const Fabric fabric(spec);
  const MeshScene scene = fabricScene(fabric, sweepFabric(fabric, smallSweep()));
  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_EQ(scene.materials[0].color, a);
  EXPECT_EQ(scene.materials[1].color, b);
  EXPECT_EQ(scene.materials[2].color, c);
  EXPECT_EQ(scene.materials[2].name, "yarn_ff0000");
  ASSERT_EQ(scene.meshes.size(), 5u);
  const std::uint32_t expected[] = {0, 1, 0, 2, 0};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(scene.meshes[i].name, "course_" + std::to_string(i));
    EXPECT_EQ(scene.meshes[i].material, expected[i]) << "course " << i;
  }
}

// --- glTF-Validator -----------------------------------------------------------------------------

// The wrapper's exit status when the validator cannot run at all (validate.mjs): a missing node
// is the shell's 127.
constexpr int kValidatorCannotRun = 3;
constexpr int kShellCommandNotFound = 127;

std::string validatorScript() {
  return std::string(KNITSIM_SOURCE_DIR) + "/tools/gltf-validator/validate.mjs";
}

// Runs the wrapper on a file; a validator that cannot run fails the calling test with what to do,
// so that "not checked" is never read as a verdict on the file.
test::ProcessResult runValidator(const fs::path& file) {
  const auto r = test::runCommand("node '" + validatorScript() + "' '" + file.string() + "'");
  EXPECT_NE(r.exitCode, kValidatorCannotRun)
      << "the glTF-Validator cannot run, so " << file << " was not checked: " << r.err;
  EXPECT_NE(r.exitCode, kShellCommandNotFound)
      << "node is not installed (run scripts/install-deps.sh): " << r.err;
  return r;
}

// Runs the Khronos glTF-Validator (tools/gltf-validator) on a file: zero errors or the test fails,
// and so it does when node or the validator package is missing (scripts/install-deps.sh installs
// both).
void expectValidGltf(const fs::path& file) {
  const auto r = runValidator(file);
  ASSERT_EQ(r.exitCode, 0) << "glTF-Validator on " << file << " exited " << r.exitCode
                           << "\nstderr: " << r.err << "\nreport: " << r.out.substr(0, 4000);
  const json report = json::parse(r.out);
  EXPECT_EQ(report["issues"]["numErrors"], 0) << report.dump(1);
  // A report with no errors but the wrong asset would also pass: check what it saw.
  EXPECT_GT(report["info"]["totalVertexCount"].get<int>(), 0) << report.dump(1);
}

TEST(GltfValidator, TetrahedronHasNoErrors) {
  TempDir dir;
  for (const char* name : {"tetra.glb", "tetra.gltf"}) {
    writeMeshFile(dir.path() / name, tetrahedronScene());
    expectValidGltf(dir.path() / name);
  }
}

TEST(GltfValidator, SweptFabricsHaveNoErrors) {
  TempDir dir;
  const Fabric fabric = stripedFabric(3, 3);
  SweepOptions tube = smallSweep();
  SweepOptions spheres = smallSweep();
  spheres.style = YarnStyle::Spheres;
  SweepOptions lens = smallSweep();
  lens.section.shape = CrossSectionShape::Lenticular;
  lens.section.aspect = 2.0;
  int k = 0;
  for (const SweepOptions& options : {tube, spheres, lens}) {
    for (const char* ext : {".glb", ".gltf"}) {
      const fs::path path = dir.path() / ("fabric" + std::to_string(k) + ext);
      exportFabric(fabric, options, path);
      SCOPED_TRACE(std::string(toString(options.style)) + " " +
                   std::string(toString(options.section.shape)) + " " + ext);
      expectValidGltf(path);
    }
    ++k;
  }
}

// A failing validator must fail the test: a hand-broken file is reported with errors.
TEST(GltfValidator, ReportsABrokenFile) {
  TempDir dir;
  MeshScene scene = tetrahedronScene();
  std::ostringstream out;
  writeGltf(out, scene);
  json doc = json::parse(out.str());
  doc["accessors"][0]["max"] = {1.0, 1.0, 1.0};  // no longer the positions' maximum
  const fs::path path = dir.path() / "broken.gltf";
  std::ofstream(path) << doc.dump();
  const auto r = runValidator(path);
  EXPECT_EQ(r.exitCode, 1) << r.err << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("ACCESSOR_MAX_MISMATCH"), std::string::npos) << r.out.substr(0, 2000);
}

// The wrapper without its package (a copy of it where no node_modules can be found): its own exit
// status and a message saying what to do, not 1, the status of a broken file.
TEST(GltfValidator, WrapperSaysWhenTheValidatorCannotRun) {
  TempDir dir;
  fs::copy_file(validatorScript(), dir.path() / "validate.mjs");
  MeshScene scene = tetrahedronScene();
  writeMeshFile(dir.path() / "t.gltf", scene);
  const auto r = test::runCommand("node '" + (dir.path() / "validate.mjs").string() + "' '" +
                                  (dir.path() / "t.gltf").string() + "'");
  ASSERT_NE(r.exitCode, kShellCommandNotFound) << "node is not installed: " << r.err;
  EXPECT_EQ(r.exitCode, kValidatorCannotRun) << r.err << r.out;
  EXPECT_NE(r.err.find("cannot run the glTF-Validator"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run scripts/install-deps.sh"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// --- Atomic files -------------------------------------------------------------------------------

TEST(ExportFiles, MissingFolderThrowsIoErrorAndWritesNothing) {
  TempDir dir;
  const fs::path missing = dir.path() / "no" / "such";
  for (const char* ext : {".glb", ".gltf", ".ply", ".obj", ".stl"}) {
    EXPECT_THROW(writeMeshFile(missing / ("t" + std::string(ext)), tetrahedronScene()), IoError)
        << ext;
    EXPECT_THROW(exportFabric(stripedFabric(), smallSweep(), missing / ("f" + std::string(ext))),
                 IoError)
        << ext;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "no"));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ExportFiles, InvalidSceneLeavesNoFile) {
  TempDir dir;
  MeshScene scene = tetrahedronScene();
  scene.meshes[0].mesh.indices[0] = 99;
  for (const char* ext : {".glb", ".gltf", ".ply", ".obj", ".stl"})
    EXPECT_THROW(writeMeshFile(dir.path() / ("t" + std::string(ext)), scene), InvalidInputError)
        << ext;
  EXPECT_TRUE(dir.entries().empty());
}

// A fabric whose coordinates pass a 32-bit float (a far origin) is refused by every writer before
// it writes a byte, with a message naming what to change; a file gets nothing, not even a header.
// A far origin or a huge yarn never reaches the writers: the spec's ranges refuse it first,
// naming the field (the writers' own check is tested on a scene below).
TEST(ExportFiles, NonFiniteFabricIsRefusedBeforeAByte) {
  FabricSpec spec;
  spec.courses = 2;
  spec.wales = 2;
  spec.origin = Vec3(1e308, 1e308, 1e308);
  EXPECT_EQ(test::fieldOf([&] { (void)Fabric(spec); }), "origin");
}

TEST(ExportFiles, NonFiniteLaterCourseIsRefusedBeforeAByte) {
  FabricSpec spec;
  spec.courses = 3;
  spec.wales = 2;
  spec.courseYarnDiameters = {0.2, 0.2, 1e39};
  EXPECT_EQ(test::fieldOf([&] { (void)Fabric(spec); }), "yarn_diameters");
}

// The scene writers' message names the mesh, the vertex and where it is.
TEST(ExportFiles, NonFiniteSceneMessageSaysWhere) {
  MeshScene scene = tetrahedronScene();
  scene.meshes[0].mesh.positions[2].x() = std::numeric_limits<float>::infinity();
  for (auto* write : {&writeGlb, &writeGltf, &writePly, &writeStl}) {
    std::ostringstream out;
    try {
      write(out, scene);
      ADD_FAILURE() << "no error";
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find("mesh 'tetra': vertex 2 is at (inf, 1, 0)"),
                std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(out.str().empty());
  }
}

TEST(ExportFiles, ObjRefersToItsMtlAndUsesEveryMaterial) {
  TempDir dir;
  const Fabric fabric = stripedFabric();
  exportFabric(fabric, smallSweep(), dir.path() / "Striped Fabric.obj");
  const std::string obj = test::readFile(dir.path() / "Striped Fabric.obj");
  // The MTL is named after its content (a reader never finds another writer's materials there).
  const std::string mtlName = objMtlName(dir.path() / "Striped Fabric.obj");
  EXPECT_EQ(mtlName.rfind("Striped Fabric.", 0), 0u) << mtlName;
  EXPECT_EQ(mtlName.size(), std::string("Striped Fabric.").size() + 16 + 4) << mtlName;
  const std::string mtl = test::readFile(dir.path() / mtlName);
  EXPECT_NE(obj.find("\nmtllib " + mtlName + "\n"), std::string::npos);
  EXPECT_NE(obj.find("\nusemtl yarn_cc1a1a\n"), std::string::npos);
  EXPECT_NE(obj.find("\nusemtl yarn_1a33b3\n"), std::string::npos);
  EXPECT_NE(obj.find("\no course_2\n"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl yarn_cc1a1a\n"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl yarn_1a33b3\n"), std::string::npos);
}

// --- The knitsim export command -----------------------------------------------------------------

test::ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

TEST(ExportCli, WritesAValidGlb) {
  TempDir dir;
  const fs::path path = dir.path() / "cli.glb";
  const auto r = knitsim("export '" + path.string() + "' -m 2 -n 3 --samples-per-loop 8 --sides 6");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const ReadBack back = readWithAssimp(path, 0);
  EXPECT_EQ(back.meshes, 2u);
  expectValidGltf(path);
}

TEST(ExportCli, FarOriginExitsTwoAndWritesNothing) {
  TempDir dir;
  for (const char* name : {"o.ply", "o.glb", "o.gltf", "o.obj", "o.stl"}) {
    const auto r = knitsim("export '" + (dir.path() / name).string() +
                           "' -m 1 -n 1 --origin 1e308,1e308,1e308");
    EXPECT_EQ(r.exitCode, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("origin"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto r = knitsim("export '" + (dir.path() / "i.glb").string() +
                         "' -m 1 -n 1 --origin 1e308,1e308,1e308 --instancing");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ExportCli, MissingFolderExitsOneAndLeavesNothing) {
  TempDir dir;
  const auto r = knitsim("export '" + (dir.path() / "missing" / "f.glb").string() + "' -m 2 -n 2");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ExportCli, UnknownExtensionExitsTwoNamingTheField) {
  TempDir dir;
  const auto r = knitsim("export '" + (dir.path() / "f.fbx").string() + "' -m 2 -n 2");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("output: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".glb, .gltf, .ply, .obj, .stl"), std::string::npos) << r.err;
  EXPECT_TRUE(dir.entries().empty());
}

// --- Streaming export and instancing ------------------------------------------------------------

// A seeded random fabric: 1 to 6 courses of 1 to 5 wales, up to three stripe colours and two
// diameters, so courses differ in colour and in diameter but not in topology.
Fabric randomStripedFabric(std::mt19937& rng, std::string& described) {
  std::uniform_int_distribution<int> courses(1, 6);
  std::uniform_int_distribution<int> wales(1, 5);
  std::uniform_real_distribution<float> u01(0.0F, 1.0F);
  FabricSpec spec;
  spec.courses = courses(rng);
  spec.wales = wales(rng);
  const int colors = std::uniform_int_distribution<int>(0, 3)(rng);
  for (int k = 0; k < colors; ++k) spec.courseColors.push_back(Rgb{u01(rng), u01(rng), u01(rng)});
  if (std::uniform_int_distribution<int>(0, 1)(rng) == 1)
    spec.courseYarnDiameters = {0.15, 0.2};
  described = std::to_string(spec.courses) + "x" + std::to_string(spec.wales) + ", " +
              std::to_string(colors) + " colours, " +
              std::to_string(spec.courseYarnDiameters.size()) + " diameters";
  return Fabric(spec);
}

// The streamed bytes are the scene writers' bytes, whatever the fabric, style, format and number
// of worker threads.
TEST(StreamingExport, SameBytesAsTheSceneWriters) {
  const std::uint32_t seed = test::testSeed(11);
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 12; ++trial) {
    std::string described;
    const Fabric fabric = randomStripedFabric(rng, described);
    SweepOptions options = smallSweep();
    if (trial % 3 == 2) options.style = YarnStyle::Spheres;
    ExportOptions how;
    how.workers = static_cast<unsigned>(std::uniform_int_distribution<int>(1, 3)(rng));
    const MeshScene scene = fabricScene(fabric, sweepFabric(fabric, options));
    const std::string context = "seed " + std::to_string(seed) + " trial " +
                                std::to_string(trial) + ": " + described + ", " +
                                std::string(toString(options.style)) + ", " +
                                std::to_string(how.workers) + " workers";
    const auto streamed = [&](MeshFormat format) {
      std::ostringstream out;
      writeFabric(out, fabric, options, format, how);
      return out.str();
    };
    EXPECT_EQ(streamed(MeshFormat::Ply), written(writePly, scene)) << "PLY " << context;
    EXPECT_EQ(streamed(MeshFormat::Stl), written(writeStl, scene)) << "STL " << context;
    EXPECT_EQ(streamed(MeshFormat::Glb), written(writeGlb, scene)) << "GLB " << context;
    EXPECT_EQ(streamed(MeshFormat::Gltf), written(writeGltf, scene)) << "glTF " << context;
    std::ostringstream obj;
    std::ostringstream mtl;
    writeFabric(obj, fabric, options, MeshFormat::Obj, how, &mtl, "f.mtl");
    std::ostringstream expectedObj;
    writeObj(expectedObj, scene, "f.mtl");
    EXPECT_EQ(obj.str(), expectedObj.str()) << "OBJ " << context;
    EXPECT_EQ(mtl.str(), written(writeMtl, scene)) << "MTL " << context;
  }
}

// A reused sweeper gives sweepCourse's mesh, course after course, in any order, across yarns of
// different diameters.
TEST(StreamingExport, CourseSweeperMatchesSweepCourse) {
  const std::uint32_t seed = test::testSeed(12);
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 6; ++trial) {
    std::string described;
    const Fabric fabric = randomStripedFabric(rng, described);
    SweepOptions options = smallSweep();
    if (trial % 3 == 2) options.style = YarnStyle::Spheres;
    CourseSweeper sweeper(fabric, options);
    std::uniform_int_distribution<int> pick(0, fabric.courses() - 1);
    for (int k = 0; k < 8; ++k) {
      const int i = pick(rng);
      const TriangleMesh& got = sweeper.sweep(i);
      const TriangleMesh expected = sweepCourse(fabric, i, options);
      const std::string context = "seed " + std::to_string(seed) + " trial " +
                                  std::to_string(trial) + " course " + std::to_string(i) + ": " +
                                  described;
      EXPECT_EQ(got.positions, expected.positions) << context;
      EXPECT_EQ(got.normals, expected.normals) << context;
      EXPECT_EQ(got.uvs, expected.uvs) << context;
      EXPECT_EQ(got.indices, expected.indices) << context;
      EXPECT_EQ(got.seamVertices, expected.seamVertices) << context;
      EXPECT_EQ(got.seamUvs, expected.seamUvs) << context;
      EXPECT_EQ(got.uvIndices, expected.uvIndices) << context;
    }
  }
}

// Progress rises to 1 and never falls, for every format.
TEST(StreamingExport, ProgressRisesToOne) {
  const Fabric fabric = stripedFabric(9, 3);
  for (const MeshFormat format :
       {MeshFormat::Ply, MeshFormat::Stl, MeshFormat::Obj, MeshFormat::Glb, MeshFormat::Gltf}) {
    std::vector<double> seen;
    ExportOptions how;
    how.progress = [&](double f) { seen.push_back(f); };
    std::ostringstream out;
    writeFabric(out, fabric, smallSweep(), format, how);
    ASSERT_FALSE(seen.empty()) << meshFormatExtension(format);
    EXPECT_DOUBLE_EQ(seen.back(), 1.0) << meshFormatExtension(format);
    for (size_t k = 1; k < seen.size(); ++k)
      EXPECT_LE(seen[k - 1], seen[k]) << meshFormatExtension(format) << " at " << k;
    EXPECT_GT(seen.front(), 0.0) << meshFormatExtension(format);
  }
}

// A failure in a worker reaches the caller and the file is not written.
TEST(StreamingExport, FailureLeavesNoFile) {
  TempDir dir;
  const Fabric fabric = stripedFabric(6, 3);
  ExportOptions how;
  how.progress = [](double f) {
    if (f > 0.2) throw IoError("stopped by the test");
  };
  for (const char* name : {"f.ply", "f.stl", "f.obj", "f.glb"})
    EXPECT_THROW(exportFabric(fabric, smallSweep(), dir.path() / name, how), IoError) << name;
  EXPECT_TRUE(dir.entries().empty());
}

json glbJson(const std::string& glb) {
  const std::uint32_t length = readU32(glb, 12);
  return json::parse(glb.substr(20, length));
}

TEST(InstancedGlb, OneMeshPerYarnAndATranslationPerLoop) {
  FabricSpec spec;
  spec.courses = 5;
  spec.wales = 3;
  spec.origin = Vec3(1.0, -2.0, 0.5);
  // Three stripes over two colours and two diameters: groups (red, 0.2), (blue, 0.15),
  // (red, 0.15) in order of first use.
  spec.courseColors = {Rgb{0.8F, 0.1F, 0.1F}, Rgb{0.1F, 0.2F, 0.7F}, Rgb{0.8F, 0.1F, 0.1F}};
  spec.courseYarnDiameters = {0.2, 0.15, 0.15};
  const Fabric fabric(spec);
  std::ostringstream out;
  writeInstancedGlb(out, fabric, smallSweep());
  const json doc = glbJson(out.str());
  ASSERT_EQ(doc["extensionsUsed"], json::array({"EXT_mesh_gpu_instancing"}));
  EXPECT_FALSE(doc.contains("extensionsRequired"));
  ASSERT_EQ(doc["nodes"].size(), 3u);
  ASSERT_EQ(doc["materials"].size(), 2u);
  // Two loop meshes (one per diameter): 4 accessors each, then one TRANSLATION per node.
  ASSERT_EQ(doc["accessors"].size(), 2u * 4u + 3u);
  const std::string bin = out.str().substr(20 + readU32(out.str(), 12) + 8);
  const std::vector<int> expectedCourses[3] = {{0, 3}, {1, 4}, {2}};
  for (size_t g = 0; g < 3; ++g) {
    const json& node = doc["nodes"][g];
    const size_t accessor = node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
                                ["TRANSLATION"].get<size_t>();
    const json& a = doc["accessors"][accessor];
    ASSERT_EQ(a["count"].get<size_t>(), 3 * expectedCourses[g].size()) << "node " << g;
    const json& view = doc["bufferViews"][a["bufferView"].get<size_t>()];
    size_t at = view["byteOffset"].get<size_t>();
    for (const int i : expectedCourses[g]) {
      for (int j = 0; j < 3; ++j) {
        const Vec3 expected = (spec.origin + fabric.loopOffset(i, j)) * 0.001;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t u = readU32(bin, at);
          float f = 0.0F;
          std::memcpy(&f, &u, 4);
          EXPECT_NEAR(f, expected[k], 1e-7) << "node " << g << " loop (" << i << ", " << j << ")";
          at += 4;
        }
      }
    }
  }
  // Nodes 1 and 2 share the 0.15 mm loop mesh: the same POSITION accessor, other materials.
  const auto primitiveOf = [&](size_t node) {
    return doc["meshes"][doc["nodes"][node]["mesh"].get<size_t>()]["primitives"][0];
  };
  EXPECT_EQ(primitiveOf(1)["attributes"]["POSITION"], primitiveOf(2)["attributes"]["POSITION"]);
  EXPECT_NE(primitiveOf(0)["attributes"]["POSITION"], primitiveOf(1)["attributes"]["POSITION"]);
  EXPECT_NE(primitiveOf(1)["material"], primitiveOf(2)["material"]);
  EXPECT_EQ(primitiveOf(0)["material"], primitiveOf(2)["material"]);
}

TEST(InstancedGlb, ValidAndReadByAssimpAsOneLoopPerNode) {
  TempDir dir;
  const Fabric fabric = stripedFabric(4, 5);
  const fs::path path = dir.path() / "instanced.glb";
  ExportOptions how;
  how.instancing = true;
  exportFabric(fabric, smallSweep(), path, how);
  expectValidGltf(path);
  // assimp 5.2 does not know EXT_mesh_gpu_instancing: it reads each node's loop once.
  const TriangleMesh loop = sweepLoop(fabric, fabric.yarns()[0].diameter, smallSweep());
  const ReadBack r = readWithAssimp(path, 0);
  EXPECT_EQ(r.meshes, 2u);
  EXPECT_EQ(r.vertices, 2 * loop.vertexCount());
  EXPECT_EQ(r.faces, 2 * loop.triangleCount());
  EXPECT_EQ(r.materialNames, (std::set<std::string>{"yarn_cc1a1a", "yarn_1a33b3"}));
}

// The target: a 100 × 100 fabric in under 64 bytes a loop, at the default sweep.
TEST(InstancedGlb, UnderSixtyFourBytesALoopAtOneHundredSquare) {
  FabricSpec spec;
  spec.courses = spec.wales = 100;
  const Fabric fabric(spec);
  std::ostringstream out;
  writeInstancedGlb(out, fabric, SweepOptions{});
  const double perLoop = static_cast<double>(out.str().size()) / 10000.0;
  EXPECT_LT(perLoop, 64.0) << out.str().size() << " bytes";
  EXPECT_GT(perLoop, 12.0) << "a translation alone is 12 bytes";
}

// The stitch grid is the one source of the yarns: in colourwork the flattened GLB (one mesh a yarn
// piece) and the instanced GLB (one translation a cell) give every colour the same course paths.
// (They disagreed: the flattened exports read the yarn of cell (i, 0) for the whole course.)
TEST(InstancedGlb, ColourworkAgreesWithTheFlattenedExport) {
  TempDir dir;
  FabricSpec spec;
  spec.courses = 4;
  spec.wales = 6;
  spec.courseColors = {Rgb{0.8F, 0.1F, 0.1F}, Rgb{0.1F, 0.2F, 0.7F}};
  spec.colorwork = parseColorChartText("011\n100\n", "cw.txt");
  const Fabric fabric(spec);
  // Expected from the fabric: the course paths of each colour.
  std::map<std::string, int> paths;
  for (int i = 0; i < fabric.courses(); ++i)
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) {
      const Rgb& c = fabric.courseYarn(i, slot).color;
      ++paths[std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b)];
    }
  ASSERT_EQ(paths.size(), 2u);

  const fs::path flat = dir.path() / "flat.glb";
  exportFabric(fabric, smallSweep(), flat);
  std::map<std::string, int> piecesOf;  // material name -> yarn pieces
  for (const auto& [mesh, material] : readWithAssimp(flat, 0).meshMaterials) ++piecesOf[material];

  std::ostringstream out;
  writeInstancedGlb(out, fabric, smallSweep());
  const json doc = glbJson(out.str());
  std::map<std::string, size_t> cellsOf;  // material name -> instanced cells
  for (const json& node : doc["nodes"]) {
    const json& primitive = doc["meshes"][node["mesh"].get<size_t>()]["primitives"][0];
    const std::string material =
        doc["materials"][primitive["material"].get<size_t>()]["name"].get<std::string>();
    const size_t accessor =
        node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"].get<size_t>();
    cellsOf[material] += doc["accessors"][accessor]["count"].get<size_t>();
  }
  ASSERT_EQ(piecesOf.size(), 2u) << out.str().size();
  ASSERT_EQ(cellsOf.size(), 2u);
  std::multiset<int> expected;
  for (const auto& [colour, n] : paths) expected.insert(n);
  std::multiset<int> flatCounts;
  for (const auto& [material, n] : piecesOf) {
    flatCounts.insert(n);
    ASSERT_TRUE(cellsOf.count(material)) << material << " only in the flattened export";
    EXPECT_EQ(cellsOf[material], static_cast<size_t>(n * fabric.wales())) << material;
  }
  EXPECT_EQ(flatCounts, expected);
}

TEST(InstancedGlb, OtherFormatsRefuseInstancing) {
  TempDir dir;
  ExportOptions how;
  how.instancing = true;
  for (const char* name : {"f.ply", "f.stl", "f.obj", "f.gltf"}) {
    try {
      exportFabric(stripedFabric(), smallSweep(), dir.path() / name, how);
      ADD_FAILURE() << name << " did not throw";
    } catch (const InvalidParameterError& e) {
      EXPECT_EQ(e.field(), "instancing") << name;
    }
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ExportCli, InstancingWritesAValidGlbAndStaysQuietOffATerminal) {
  TempDir dir;
  const fs::path path = dir.path() / "inst.glb";
  const auto r = knitsim("export '" + path.string() + "' -m 20 -n 20 --instancing");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  expectValidGltf(path);
  const auto bad = knitsim("export '" + (dir.path() / "f.ply").string() + "' --instancing");
  EXPECT_EQ(bad.exitCode, 2) << bad.err;
  EXPECT_NE(bad.err.find("instancing: "), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace knitsim
