// glTF 2.0 (Khronos), as .glb (binary container) and .gltf (JSON with the buffer as a base64 data
// URI). One buffer; per mesh four tightly packed buffer views (positions, normals, uvs, indices),
// each a multiple of 4 bytes long, so every view and accessor starts 4-byte aligned.

#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "knitsim/export.hpp"
#include "mesh_writing.hpp"

namespace knitsim {

namespace {

using nlohmann::json;

// glTF's numeric codes.
constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kGlbJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kGlbBinChunk = 0x004E4942;   // "BIN\0"

struct GltfAsset {
  json document;
  std::string buffer;  // the bytes of buffers[0]
};

// Appends one buffer view over the bytes added to the buffer since `begin`; returns its index.
std::size_t addBufferView(GltfAsset& asset, std::size_t begin, int target) {
  json& views = asset.document["bufferViews"];
  views.push_back({{"buffer", 0},
                   {"byteOffset", begin},
                   {"byteLength", asset.buffer.size() - begin},
                   {"target", target}});
  return views.size() - 1;
}

std::size_t addAccessor(GltfAsset& asset, json accessor) {
  json& accessors = asset.document["accessors"];
  accessors.push_back(std::move(accessor));
  return accessors.size() - 1;
}

// Encodes a mesh's arrays the way glTF wants them: metres, unit normals, v from the top. Each
// array's length is a multiple of 4 bytes, so the next one starts aligned.
void addMesh(GltfAsset& asset, const SceneMesh& part) {
  const TriangleMesh& m = part.mesh;
  std::string& bin = asset.buffer;

  Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::infinity());
  Vec3f hi = -lo;
  const std::size_t positionsAt = bin.size();
  for (const Vec3f& position : m.positions) {
    const Vec3f p = (position.cast<double>() * kGltfMetresPerMillimetre).cast<float>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    for (int k = 0; k < 3; ++k) io_detail::appendF32(bin, p[k]);
  }
  const std::size_t positionView = addBufferView(asset, positionsAt, kArrayBuffer);
  const std::size_t normalsAt = bin.size();
  for (const Vec3f& normal : m.normals) {
    const Vec3f n = io_detail::unitNormal(normal);
    for (int k = 0; k < 3; ++k) io_detail::appendF32(bin, n[k]);
  }
  const std::size_t normalView = addBufferView(asset, normalsAt, kArrayBuffer);
  const std::size_t uvsAt = bin.size();
  for (const Vec2f& uv : m.uvs) {
    io_detail::appendF32(bin, uv.x());
    io_detail::appendF32(bin, 1.0F - uv.y());
  }
  const std::size_t uvView = addBufferView(asset, uvsAt, kArrayBuffer);
  const std::size_t indicesAt = bin.size();
  for (const std::uint32_t i : m.indices) io_detail::appendU32(bin, i);
  const std::size_t indexView = addBufferView(asset, indicesAt, kElementArrayBuffer);

  const std::size_t count = m.vertexCount();
  const auto vec3 = [](const Vec3f& v) { return json::array({v.x(), v.y(), v.z()}); };
  const std::size_t position =
      addAccessor(asset, {{"bufferView", positionView},
                          {"componentType", kFloat},
                          {"count", count},
                          {"type", "VEC3"},
                          {"min", vec3(lo)},
                          {"max", vec3(hi)}});
  const std::size_t normal =
      addAccessor(asset, {{"bufferView", normalView},
                          {"componentType", kFloat},
                          {"count", count},
                          {"type", "VEC3"}});
  const std::size_t texcoord =
      addAccessor(asset, {{"bufferView", uvView},
                          {"componentType", kFloat},
                          {"count", count},
                          {"type", "VEC2"}});
  const std::size_t index = addAccessor(
      asset, {{"bufferView", indexView},
              {"componentType", kUnsignedInt},
              {"count", m.indices.size()},
              {"type", "SCALAR"}});

  json& meshes = asset.document["meshes"];
  meshes.push_back(
      {{"name", part.name},
       {"primitives", json::array({{{"attributes", {{"POSITION", position},
                                                    {"NORMAL", normal},
                                                    {"TEXCOORD_0", texcoord}}},
                                    {"indices", index},
                                    {"material", part.material},
                                    {"mode", kTriangles}}})}});
  json& nodes = asset.document["nodes"];
  nodes.push_back({{"name", part.name}, {"mesh", meshes.size() - 1}});
  asset.document["scenes"][0]["nodes"].push_back(nodes.size() - 1);
}

GltfAsset buildAsset(const MeshScene& scene) {
  scene.validate();
  GltfAsset asset;
  json& doc = asset.document;
  doc["asset"] = {{"version", "2.0"},
                  {"generator", "knitsim"},
                  {"extras", {{"units", "metres (the model's millimetres times 0.001)"}}}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"name", "fabric"}, {"nodes", json::array()}}});
  json materials = json::array();
  for (const MeshMaterial& material : scene.materials) {
    const Rgb& c = material.color;
    materials.push_back(
        {{"name", material.name},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {io_detail::srgbToLinear(c.r), io_detail::srgbToLinear(c.g),
                                io_detail::srgbToLinear(c.b), 1.0F}},
           // Yarn is a dielectric and matte.
           {"metallicFactor", 0.0},
           {"roughnessFactor", 0.9}}}});
  }
  if (!materials.empty()) doc["materials"] = std::move(materials);
  asset.buffer.reserve(scene.vertexCount() * 32 + scene.triangleCount() * 12);
  for (const SceneMesh& part : scene.meshes)
    if (part.mesh.triangleCount() > 0) addMesh(asset, part);
  // A glTF buffer must not be empty: a scene without triangles has none.
  if (!asset.buffer.empty()) doc["buffers"] = json::array({{{"byteLength", asset.buffer.size()}}});
  return asset;
}

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[k]));
  };
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t triple = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
    for (int shift = 18; shift >= 0; shift -= 6) out.push_back(kAlphabet[(triple >> shift) & 63u]);
  }
  // The last one or two bytes, padded with '='.
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    const std::uint32_t triple = byte(i) << 16 | (rest == 2 ? byte(i + 1) << 8 : 0u);
    out.push_back(kAlphabet[(triple >> 18) & 63u]);
    out.push_back(kAlphabet[(triple >> 12) & 63u]);
    out.push_back(rest == 2 ? kAlphabet[(triple >> 6) & 63u] : '=');
    out.push_back('=');
  }
  return out;
}

std::size_t paddedTo4(std::size_t n) { return (n + 3) / 4 * 4; }

}  // namespace

void writeGlb(std::ostream& out, const MeshScene& scene) {
  GltfAsset asset = buildAsset(scene);
  // Names that are not UTF-8 get U+FFFD rather than failing the export.
  std::string text = asset.document.dump(-1, ' ', false, json::error_handler_t::replace);
  text.resize(paddedTo4(text.size()), ' ');
  std::string& bin = asset.buffer;
  bin.resize(paddedTo4(bin.size()), '\0');
  const std::size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("GLB: " + std::to_string(total) +
                            " bytes pass glTF's 4 GiB limit; write .ply or .obj instead");

  io_detail::BinaryWriter glb(out);
  glb.u32(kGlbMagic);
  glb.u32(2);
  glb.u32(static_cast<std::uint32_t>(total));
  glb.u32(static_cast<std::uint32_t>(text.size()));
  glb.u32(kGlbJsonChunk);
  glb.bytes(text);
  if (!bin.empty()) {
    glb.u32(static_cast<std::uint32_t>(bin.size()));
    glb.u32(kGlbBinChunk);
    glb.bytes(bin);
  }
  glb.finish();
}

void writeGltf(std::ostream& out, const MeshScene& scene) {
  GltfAsset asset = buildAsset(scene);
  // The base64 text goes in after dumping: it needs no escaping, and the JSON library would
  // otherwise copy and scan every character of it.
  const std::string prefix = "data:application/octet-stream;base64,";
  if (!asset.buffer.empty()) asset.document["buffers"][0]["uri"] = prefix;
  std::string text = asset.document.dump(1, ' ', false, json::error_handler_t::replace);
  if (!asset.buffer.empty()) {
    const std::string quoted = '"' + prefix + '"';
    // Keys are sorted: "buffers" comes before every object that has a name.
    const std::size_t at = text.find(quoted);
    if (at == std::string::npos) throw IoError("glTF: the buffer URI went missing");
    text.insert(at + quoted.size() - 1, base64(asset.buffer));
  }
  out << text << '\n';
  if (!out) throw IoError("writing the mesh failed");
}

}  // namespace knitsim
