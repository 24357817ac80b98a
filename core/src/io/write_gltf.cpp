// glTF 2.0 (Khronos), as .glb (binary container) and .gltf (JSON with the buffer as a base64 data
// URI). One buffer; per mesh four tightly packed buffer views (positions, normals, uvs, indices),
// each a multiple of 4 bytes long, so every view and accessor starts 4-byte aligned.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "knitsim/io/export.hpp"
#include "knitsim/io/io.hpp"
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

// The accessors of one mesh's arrays.
struct MeshAccessors {
  std::size_t position;
  std::size_t normal;
  std::size_t texcoord;
  std::size_t indices;
};

// Appends one buffer view of `length` bytes at `offset` and moves offset past it; returns its
// index. target < 0: no target (instance attributes are not vertex arrays).
std::size_t addBufferView(json& doc, std::size_t& offset, std::size_t length, int target) {
  json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
  if (target >= 0) view["target"] = target;
  json& views = doc["bufferViews"];
  views.push_back(std::move(view));
  offset += length;
  return views.size() - 1;
}

std::size_t addAccessor(json& doc, json accessor) {
  json& accessors = doc["accessors"];
  accessors.push_back(std::move(accessor));
  return accessors.size() - 1;
}

json vec3(const Vec3f& v) { return json::array({v.x(), v.y(), v.z()}); }

// Views and accessors for a mesh whose arrays (appendGltfMesh) start at `offset`. Each array's
// length is a multiple of 4 bytes, so the next one starts aligned.
MeshAccessors addMeshData(json& doc, const io_detail::GltfMeshLayout& m, std::size_t& offset) {
  const std::size_t v = m.vertexCount;
  const std::size_t positionView = addBufferView(doc, offset, 12 * v, kArrayBuffer);
  const std::size_t normalView = addBufferView(doc, offset, 12 * v, kArrayBuffer);
  const std::size_t uvView = addBufferView(doc, offset, 8 * v, kArrayBuffer);
  const std::size_t indexView = addBufferView(doc, offset, 4 * m.indexCount, kElementArrayBuffer);
  MeshAccessors a{};
  a.position = addAccessor(doc, {{"bufferView", positionView},
                                 {"componentType", kFloat},
                                 {"count", v},
                                 {"type", "VEC3"},
                                 {"min", vec3(m.min)},
                                 {"max", vec3(m.max)}});
  a.normal = addAccessor(
      doc, {{"bufferView", normalView}, {"componentType", kFloat}, {"count", v}, {"type", "VEC3"}});
  a.texcoord = addAccessor(
      doc, {{"bufferView", uvView}, {"componentType", kFloat}, {"count", v}, {"type", "VEC2"}});
  a.indices = addAccessor(doc, {{"bufferView", indexView},
                                {"componentType", kUnsignedInt},
                                {"count", m.indexCount},
                                {"type", "SCALAR"}});
  return a;
}

json primitive(const MeshAccessors& a, std::uint32_t material) {
  return {{"attributes",
           {{"POSITION", a.position}, {"NORMAL", a.normal}, {"TEXCOORD_0", a.texcoord}}},
          {"indices", a.indices},
          {"material", material},
          {"mode", kTriangles}};
}

// Appends a node to the scene; returns its index.
std::size_t addNode(json& doc, json node) {
  json& nodes = doc["nodes"];
  nodes.push_back(std::move(node));
  doc["scenes"][0]["nodes"].push_back(nodes.size() - 1);
  return nodes.size() - 1;
}

// asset, scene and materials: what every knitsim glTF starts with.
json documentStart(const std::vector<MeshMaterial>& materialList) {
  json doc;
  doc["asset"] = {{"version", "2.0"},
                  {"generator", "knitsim"},
                  {"extras", {{"units", "metres (the model's millimetres times 0.001)"}}}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"name", "fabric"}, {"nodes", json::array()}}});
  json materials = json::array();
  for (const MeshMaterial& material : materialList) {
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
  return doc;
}

// A glTF buffer must not be empty: a scene without triangles has none.
void setBufferLength(json& doc, std::size_t bytes) {
  if (bytes > 0) doc["buffers"] = json::array({{{"byteLength", bytes}}});
}

std::size_t paddedTo4(std::size_t n) { return (n + 3) / 4 * 4; }

}  // namespace

namespace io_detail {

GltfMeshLayout gltfMeshLayout(const TriangleMesh& mesh, std::string name, std::uint32_t material) {
  // The seam's copies repeat positions already counted: the bounds are those of the vertices.
  GltfMeshLayout layout{std::move(name), material, gltfVertexCount(mesh), mesh.indices.size(),
                        Vec3f::Constant(std::numeric_limits<float>::infinity()),
                        Vec3f::Constant(-std::numeric_limits<float>::infinity())};
  // The bounds of exactly the floats appendGltfMesh writes: the validator compares them. glTF
  // requires them and JSON has no infinity or NaN (they would be written as null).
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f p = (mesh.positions[v].cast<double>() * kGltfMetresPerMillimetre).cast<float>();
    if (!p.allFinite())
      throw InvalidInputError("mesh '" + layout.name + "': vertex " + std::to_string(v) +
                              " is not a finite position");
    layout.min = layout.min.cwiseMin(p);
    layout.max = layout.max.cwiseMax(p);
  }
  if (mesh.positions.empty()) layout.min = layout.max = Vec3f::Zero();
  return layout;
}

void appendGltfMesh(std::string& out, const TriangleMesh& m, std::span<const Vec3f> normals) {
  char* p = grow(out, gltfMeshBytes(gltfVertexCount(m), m.indices.size()));
  const auto metres = [](const Vec3f& position) {
    return Vec3f((position.cast<double>() * kGltfMetresPerMillimetre).cast<float>());
  };
  const auto uv = [&](const Vec2f& t) {
    p = put(p, t.x());
    p = put(p, 1.0F - t.y());
  };
  // glTF has one index per vertex: a seam uv needs its own copy of the vertex (seamSplit).
  for (const Vec3f& position : m.positions) p = put(p, metres(position));
  for (const std::uint32_t v : m.seamVertices) p = put(p, metres(m.positions[v]));
  for (std::size_t v = 0; v < m.vertexCount(); ++v) p = put(p, normals[v]);
  for (const std::uint32_t v : m.seamVertices) p = put(p, normals[v]);
  for (const Vec2f& t : m.uvs) uv(t);
  for (const Vec2f& t : m.seamUvs) uv(t);
  const std::vector<std::uint32_t>& indices = m.hasSeam() ? m.uvIndices : m.indices;
  if (!indices.empty()) std::memcpy(p, indices.data(), 4 * indices.size());
}

json gltfDocument(const std::vector<MeshMaterial>& materials,
                  const std::vector<GltfMeshLayout>& meshes) {
  json doc = documentStart(materials);
  std::size_t offset = 0;
  for (const GltfMeshLayout& m : meshes) {
    const MeshAccessors a = addMeshData(doc, m, offset);
    json& list = doc["meshes"];
    list.push_back({{"name", m.name}, {"primitives", json::array({primitive(a, m.material)})}});
    addNode(doc, {{"name", m.name}, {"mesh", list.size() - 1}});
  }
  setBufferLength(doc, offset);
  return doc;
}

std::string glbPrologue(const json& document, std::size_t binBytes) {
  // Names that are not UTF-8 get U+FFFD rather than failing the export.
  std::string text = document.dump(-1, ' ', false, json::error_handler_t::replace);
  text.resize(paddedTo4(text.size()), ' ');
  const std::size_t total = 12 + 8 + text.size() + (binBytes == 0 ? 0 : 8 + binBytes);
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("GLB: " + std::to_string(total) +
                            " bytes pass glTF's 4 GiB limit; write .ply or .obj instead, or "
                            "--instancing");
  std::string out;
  out.reserve(28 + text.size());
  appendU32(out, kGlbMagic);
  appendU32(out, 2);
  appendU32(out, static_cast<std::uint32_t>(total));
  appendU32(out, static_cast<std::uint32_t>(text.size()));
  appendU32(out, kGlbJsonChunk);
  out += text;
  if (binBytes > 0) {
    appendU32(out, static_cast<std::uint32_t>(binBytes));
    appendU32(out, kGlbBinChunk);
  }
  return out;
}

GltfText gltfText(json document) {
  // The base64 text goes in after dumping: it needs no escaping, and the JSON library would
  // otherwise copy and scan every character of it.
  const std::string prefix = "data:application/octet-stream;base64,";
  const bool hasBuffer = document.contains("buffers");
  if (hasBuffer) document["buffers"][0]["uri"] = prefix;
  std::string text = document.dump(1, ' ', false, json::error_handler_t::replace);
  text += '\n';
  if (!hasBuffer) return {std::move(text), {}};
  const std::string quoted = '"' + prefix + '"';
  // Keys are sorted: "buffers" comes before every object that has a name.
  const std::size_t at = text.find(quoted);
  if (at == std::string::npos) throw IoError("glTF: the buffer URI went missing");
  const std::size_t split = at + quoted.size() - 1;
  return {text.substr(0, split), text.substr(split)};
}

namespace {
constexpr char kBase64Alphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// Appends the four characters of a group of three bytes.
inline char* putBase64(char* p, std::uint32_t triple) {
  p[0] = kBase64Alphabet[(triple >> 18) & 63U];
  p[1] = kBase64Alphabet[(triple >> 12) & 63U];
  p[2] = kBase64Alphabet[(triple >> 6) & 63U];
  p[3] = kBase64Alphabet[triple & 63U];
  return p + 4;
}
}  // namespace

void Base64Encoder::append(std::string& out, std::string_view bytes) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t n = bytes.size();
  // First complete the group the last piece left open.
  while (pendingBytes_ > 0 && n > 0) {
    pending_ = pending_ << 8 | *b++;
    --n;
    if (++pendingBytes_ == 3) {
      putBase64(grow(out, 4), pending_);
      pending_ = 0;
      pendingBytes_ = 0;
    }
  }
  const std::size_t groups = n / 3;
  char* p = grow(out, 4 * groups);
  for (std::size_t g = 0; g < groups; ++g, b += 3)
    p = putBase64(p, std::uint32_t{b[0]} << 16 | std::uint32_t{b[1]} << 8 | b[2]);
  for (std::size_t k = 0; k < n % 3; ++k) {
    pending_ = pending_ << 8 | b[k];
    ++pendingBytes_;
  }
}

void Base64Encoder::finish(std::string& out) {
  if (pendingBytes_ == 0) return;
  // Zero bits fill the group; '=' stands for each missing byte.
  const std::uint32_t triple = pending_ << (8 * (3 - pendingBytes_));
  char* p = grow(out, 4);
  putBase64(p, triple);
  p[3] = '=';
  if (pendingBytes_ == 1) p[2] = '=';
  pending_ = 0;
  pendingBytes_ = 0;
}

}  // namespace io_detail

namespace {

struct GltfAsset {
  json document;
  std::string buffer;  // the bytes of buffers[0]
};

// Unit tangents along increasing u for the vertices glTF gets (seamSplit's layout: the seam's
// copies after the vertices), from each triangle's uv gradient (Lengyel's method), made
// perpendicular to the normal; w = +1 where (n × t) points along increasing v of the file's uvs
// (v from the top), -1 otherwise. Where the uvs give no direction (the caps, where u is constant),
// any direction at right angles to the normal.
std::vector<Eigen::Vector4f> gltfTangents(const TriangleMesh& m, std::span<const Vec3f> normals) {
  const std::size_t n = m.vertexCount();
  const std::size_t count = n + m.seamVertices.size();
  const auto source = [&](std::size_t i) { return i < n ? i : std::size_t{m.seamVertices[i - n]}; };
  const auto uv = [&](std::size_t i) {
    const Vec2f& t = i < n ? m.uvs[i] : m.seamUvs[i - n];
    return Eigen::Vector2d(t.x(), 1.0 - t.y());
  };
  const std::vector<std::uint32_t>& indices = m.hasSeam() ? m.uvIndices : m.indices;
  std::vector<Eigen::Vector3d> du(count, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> dv(count, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k + 2 < indices.size(); k += 3) {
    const std::uint32_t i[3] = {indices[k], indices[k + 1], indices[k + 2]};
    const Eigen::Vector3d p0 = m.positions[source(i[0])].cast<double>();
    const Eigen::Vector3d e1 = m.positions[source(i[1])].cast<double>() - p0;
    const Eigen::Vector3d e2 = m.positions[source(i[2])].cast<double>() - p0;
    const Eigen::Vector2d t1 = uv(i[1]) - uv(i[0]);
    const Eigen::Vector2d t2 = uv(i[2]) - uv(i[0]);
    const double det = t1.x() * t2.y() - t2.x() * t1.y();
    if (!(std::abs(det) > 0.0)) continue;
    const Eigen::Vector3d s = (e1 * t2.y() - e2 * t1.y()) / det;
    const Eigen::Vector3d t = (e2 * t1.x() - e1 * t2.x()) / det;
    if (!s.allFinite() || !t.allFinite()) continue;
    for (const std::uint32_t v : i) {
      du[v] += s;
      dv[v] += t;
    }
  }
  std::vector<Eigen::Vector4f> out(count);
  for (std::size_t v = 0; v < count; ++v) {
    const Eigen::Vector3d normal = normals[source(v)].cast<double>().normalized();
    Eigen::Vector3d t = du[v] - normal.dot(du[v]) * normal;
    if (!(t.norm() > 1e-9 * std::max(1.0, du[v].norm()))) {
      const Eigen::Vector3d a = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                           : Eigen::Vector3d::UnitY();
      t = normal.cross(a);
    }
    t.normalize();
    const float w = normal.cross(t).dot(dv[v]) < 0.0 ? -1.0F : 1.0F;
    out[v] = Eigen::Vector4f(static_cast<float>(t.x()), static_cast<float>(t.y()),
                             static_cast<float>(t.z()), w);
  }
  return out;
}

// TANGENT arrays after the meshes' data, one view and accessor each, and the sheen on every
// material: what MeshScene::yarnShading adds to a document gltfDocument made.
void addYarnShading(json& doc, std::string& buffer, const MeshScene& scene) {
  std::size_t offset = buffer.size();
  std::size_t mesh = 0;
  for (const SceneMesh& part : scene.meshes) {
    if (part.mesh.triangleCount() == 0) continue;
    const std::vector<Eigen::Vector4f> tangents =
        gltfTangents(part.mesh, io_detail::unitNormals(part.mesh));
    char* p = io_detail::grow(buffer, 16 * tangents.size());
    for (const Eigen::Vector4f& t : tangents) {
      std::memcpy(p, t.data(), 16);
      p += 16;
    }
    const std::size_t view = addBufferView(doc, offset, 16 * tangents.size(), kArrayBuffer);
    const std::size_t accessor = addAccessor(
        doc, {{"bufferView", view}, {"componentType", kFloat}, {"count", tangents.size()}, {"type", "VEC4"}});
    doc["meshes"][mesh]["primitives"][0]["attributes"]["TANGENT"] = accessor;
    ++mesh;
  }
  setBufferLength(doc, offset);
  if (!doc.contains("materials")) return;
  for (std::size_t k = 0; k < scene.materials.size(); ++k) {
    const Rgb& c = scene.materials[k].color;
    json& material = doc["materials"][k];
    // Cloth: a soft sheen of the yarn's own colour at grazing angles; the ribbons are one sheet.
    material["extensions"]["KHR_materials_sheen"] = {
        {"sheenColorFactor", {io_detail::srgbToLinear(c.r), io_detail::srgbToLinear(c.g),
                              io_detail::srgbToLinear(c.b)}},
        {"sheenRoughnessFactor", 0.5}};
    material["doubleSided"] = true;
  }
  doc["extensionsUsed"] = json::array({"KHR_materials_sheen"});
}

GltfAsset buildAsset(const MeshScene& scene) {
  scene.validate();
  std::vector<io_detail::GltfMeshLayout> layouts;
  GltfAsset asset;
  asset.buffer.reserve(scene.vertexCount() * (scene.yarnShading ? 48 : 32) +
                       scene.triangleCount() * 12);  // seams aside
  for (const SceneMesh& part : scene.meshes) {
    if (part.mesh.triangleCount() == 0) continue;
    layouts.push_back(io_detail::gltfMeshLayout(part.mesh, part.name, part.material));
    io_detail::appendGltfMesh(asset.buffer, part.mesh, io_detail::unitNormals(part.mesh));
  }
  asset.document = io_detail::gltfDocument(scene.materials, layouts);
  if (scene.yarnShading) addYarnShading(asset.document, asset.buffer, scene);
  return asset;
}

void writeGlbAsset(std::ostream& out, const GltfAsset& asset) {
  io_detail::ChunkedOutput glb(out);
  glb.write(io_detail::glbPrologue(asset.document, asset.buffer.size()));
  glb.write(asset.buffer);
  glb.finish();
}

// The yarn of a stitch as the instanced file groups it: loops of one diameter share a mesh, and
// loops of one diameter and colour share a node.
struct InstanceGroup {
  double diameter;
  Rgb color;
  std::size_t loopMesh;  // index into the distinct diameters
  std::vector<Vec3f> translations;  // metres
};

}  // namespace

void writeGlb(std::ostream& out, const MeshScene& scene) { writeGlbAsset(out, buildAsset(scene)); }

void writeGltf(std::ostream& out, const MeshScene& scene) {
  const GltfAsset asset = buildAsset(scene);
  const io_detail::GltfText text = io_detail::gltfText(asset.document);
  io_detail::ChunkedOutput file(out);
  file.write(text.head);
  // The base64 text a few MiB at a time (a multiple of 3 bytes: no padding until the end).
  io_detail::Base64Encoder base64;
  constexpr std::size_t kPiece = std::size_t{3} << 20;
  for (std::size_t at = 0; at < asset.buffer.size(); at += kPiece) {
    base64.append(file.buffer(),
                  std::string_view(asset.buffer).substr(at, std::min(kPiece, asset.buffer.size() - at)));
    file.maybeFlush();
  }
  base64.finish(file.buffer());
  file.write(text.tail);
  file.finish();
}

void writeInstancedGlb(std::ostream& out, const Fabric& fabric, const SweepOptions& options) {
  options.validate();
  // One mesh per distinct cell shape (repeat course, yarn slot, repeat column, diameter), groups
  // per shape and colour, both in order of first use; materials one per distinct colour. Jersey
  // has one shape; a rib a handful.
  struct Shape {
    int row, slot, column;
    double diameter;
    bool operator==(const Shape&) const = default;
  };
  std::vector<Shape> shapes;
  std::vector<InstanceGroup> groups;
  std::vector<MeshMaterial> materials;
  std::vector<std::uint32_t> materialOfGroup;
  const int columns = fabric.repeatWales();
  for (int i = 0; i < fabric.courses(); ++i) {
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) {
      const Yarn& yarn = fabric.courseYarn(i, slot);
      for (int j = 0; j < fabric.wales(); ++j) {
        const Shape shape{i % fabric.repeatCourses(), slot, j % columns, yarn.diameter};
        const auto d = std::find(shapes.begin(), shapes.end(), shape);
        const auto loopMesh = static_cast<std::size_t>(d - shapes.begin());
        if (d == shapes.end()) shapes.push_back(shape);
        auto group = std::find_if(groups.begin(), groups.end(), [&](const InstanceGroup& g) {
          return g.loopMesh == loopMesh && g.color == yarn.color;
        });
        if (group == groups.end()) {
          const auto m = std::find_if(materials.begin(), materials.end(),
                                      [&](const MeshMaterial& k) { return k.color == yarn.color; });
          materialOfGroup.push_back(static_cast<std::uint32_t>(m - materials.begin()));
          if (m == materials.end()) {
            std::string hex = toHex(yarn.color);
            materials.push_back({"yarn_" + hex.substr(hex.front() == '#' ? 1 : 0), yarn.color});
          }
          groups.push_back({yarn.diameter, yarn.color, loopMesh, {}});
          group = groups.end() - 1;
        }
        const Vec3 t = (fabric.courseOrigin(i) + fabric.loopOffset(0, j - shape.column)) *
                       kGltfMetresPerMillimetre;
        if (!t.cast<float>().allFinite()) {
          const Vec3& origin = fabric.spec().origin;
          char where[160];
          std::snprintf(where, sizeof where, "(%g, %g, %g) mm; keep origin (%g, %g, %g)",
                        t.x() / kGltfMetresPerMillimetre, t.y() / kGltfMetresPerMillimetre,
                        t.z() / kGltfMetresPerMillimetre, origin.x(), origin.y(), origin.z());
          throw InvalidInputError("loop (" + std::to_string(i) + ", " + std::to_string(j) +
                                  ") sits at " + where +
                                  " and the fabric's size within 3.4e38 mm (a 32-bit float)");
        }
        group->translations.push_back(t.cast<float>());
      }
    }
  }

  // One loop mesh per diameter, then one TRANSLATION array per group.
  json doc = documentStart(materials);
  std::string bin;
  std::vector<MeshAccessors> loopAccessors;
  std::size_t offset = 0;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Shape& shape = shapes[k];
    const TriangleMesh loop =
        sweepCell(fabric, shape.row, shape.slot, shape.column, shape.diameter, options);
    for (const Vec3f& n : loop.normals)
      if (!n.allFinite() || n.squaredNorm() == 0.0F)
        throw InvalidInputError("yarn diameter " + formatNumber(shape.diameter) +
                                " mm: the loop's surface is not finite in 32-bit floats");
    io_detail::appendGltfMesh(bin, loop, io_detail::unitNormals(loop));
    loopAccessors.push_back(addMeshData(
        doc, io_detail::gltfMeshLayout(loop, "loop_" + std::to_string(k), 0), offset));
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const InstanceGroup& group = groups[g];
    char* p = io_detail::grow(bin, 12 * group.translations.size());
    for (const Vec3f& t : group.translations) p = io_detail::put(p, t);
    const std::size_t view = addBufferView(doc, offset, 12 * group.translations.size(), -1);
    const std::size_t translation = addAccessor(doc, {{"bufferView", view},
                                                      {"componentType", kFloat},
                                                      {"count", group.translations.size()},
                                                      {"type", "VEC3"}});
    const std::string name = materials[materialOfGroup[g]].name + "_loops_" + std::to_string(g);
    json& meshes = doc["meshes"];
    meshes.push_back({{"name", name},
                      {"primitives", json::array({primitive(loopAccessors[group.loopMesh],
                                                            materialOfGroup[g])})}});
    addNode(doc, {{"name", name},
                  {"mesh", meshes.size() - 1},
                  {"extensions",
                   {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", translation}}}}}}}});
  }
  // Used, not required: a viewer without the extension still opens the file (and shows one loop
  // per node, at the origin).
  if (!groups.empty()) doc["extensionsUsed"] = json::array({"EXT_mesh_gpu_instancing"});
  setBufferLength(doc, offset);
  writeGlbAsset(out, {std::move(doc), std::move(bin)});
}

}  // namespace knitsim
