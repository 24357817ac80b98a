// Picking a mesh format from a file name, checking a scene, and writing a scene to a file
// atomically. The formats themselves live in write_<format>.cpp beside this file.

#include <algorithm>
#include <array>
#include <cctype>

#include "knitsim/errors.hpp"
#include "knitsim/export.hpp"
#include "knitsim/io.hpp"

namespace knitsim {

namespace {

constexpr std::uint32_t kNoMaterial = ~std::uint32_t{0};

constexpr std::array<std::pair<std::string_view, MeshFormat>, 5> kExtensions = {{
    {".glb", MeshFormat::Glb},
    {".gltf", MeshFormat::Gltf},
    {".ply", MeshFormat::Ply},
    {".obj", MeshFormat::Obj},
    {".stl", MeshFormat::Stl},
}};

std::string allowedExtensions() {
  std::string list;
  for (const auto& [ext, format] : kExtensions) {
    if (!list.empty()) list += ", ";
    list += ext;
  }
  return list;
}

bool isPlainName(const std::string& name) {
  return !name.empty() && std::none_of(name.begin(), name.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isspace(u) != 0 || std::iscntrl(u) != 0;
  });
}

void checkMesh(const SceneMesh& part, std::size_t materialCount) {
  const auto fail = [&](const std::string& what) {
    throw InvalidInputError("mesh '" + part.name + "': " + what);
  };
  if (!isPlainName(part.name)) fail("a mesh name must be non-empty and hold no white space");
  const TriangleMesh& m = part.mesh;
  const std::size_t n = m.positions.size();
  if (m.normals.size() != n)
    fail(std::to_string(m.normals.size()) + " normals for " + std::to_string(n) + " positions");
  if (m.uvs.size() != n)
    fail(std::to_string(m.uvs.size()) + " uvs for " + std::to_string(n) + " positions");
  if (m.indices.size() % 3 != 0)
    fail(std::to_string(m.indices.size()) + " indices is not a whole number of triangles");
  if (part.material >= materialCount)
    fail("material " + std::to_string(part.material) + " of " + std::to_string(materialCount));
  for (std::size_t k = 0; k < m.indices.size(); ++k)
    if (m.indices[k] >= n)
      fail("index " + std::to_string(m.indices[k]) + " at " + std::to_string(k) + " is not below " +
           std::to_string(n));
  for (std::size_t v = 0; v < n; ++v) {
    if (!m.positions[v].allFinite()) fail("position " + std::to_string(v) + " is not finite");
    if (!m.normals[v].allFinite() || m.normals[v].squaredNorm() == 0.0F)
      fail("normal " + std::to_string(v) + " is zero or not finite");
    if (!m.uvs[v].allFinite()) fail("uv " + std::to_string(v) + " is not finite");
  }
}

}  // namespace

MeshFormat meshFormatFromPath(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  for (const auto& [known, format] : kExtensions)
    if (ext == known) return format;
  throw InvalidParameterError("output", "'" + path.string() + "' has " +
                                            (ext.empty() ? std::string("no extension")
                                                         : "the unknown extension '" + ext + "'") +
                                            "; the mesh formats are " + allowedExtensions());
}

std::string_view meshFormatExtension(MeshFormat format) {
  for (const auto& [ext, known] : kExtensions)
    if (known == format) return ext;
  return {};
}

void MeshScene::validate() const {
  for (const MeshMaterial& material : materials) {
    if (!isPlainName(material.name))
      throw InvalidInputError("material '" + material.name +
                              "': a material name must be non-empty and hold no white space");
    for (const float c : {material.color.r, material.color.g, material.color.b})
      if (!(c >= 0.0F && c <= 1.0F))
        throw InvalidInputError("material '" + material.name + "': colour outside [0, 1]");
  }
  for (const SceneMesh& part : meshes) checkMesh(part, materials.size());
}

std::size_t MeshScene::vertexCount() const noexcept {
  std::size_t count = 0;
  for (const SceneMesh& part : meshes) count += part.mesh.vertexCount();
  return count;
}

std::size_t MeshScene::triangleCount() const noexcept {
  std::size_t count = 0;
  for (const SceneMesh& part : meshes) count += part.mesh.triangleCount();
  return count;
}

void writeMeshFile(const std::filesystem::path& path, const MeshScene& scene) {
  const MeshFormat format = meshFormatFromPath(path);
  AtomicFileWriter file(path);
  switch (format) {
    case MeshFormat::Glb: writeGlb(file.stream(), scene); break;
    case MeshFormat::Gltf: writeGltf(file.stream(), scene); break;
    case MeshFormat::Ply: writePly(file.stream(), scene); break;
    case MeshFormat::Stl: writeStl(file.stream(), scene); break;
    case MeshFormat::Obj: {
      std::filesystem::path mtlPath = path;
      mtlPath.replace_extension(".mtl");
      AtomicFileWriter mtl(mtlPath);
      writeObj(file.stream(), scene, mtlPath.filename().string());
      writeMtl(mtl.stream(), scene);
      // Both complete before either moves into place: a failed OBJ leaves no lone MTL.
      file.stream().flush();
      if (!file.stream()) throw IoError("writing '" + path.string() + "' failed (disk full?)");
      mtl.commit();
      file.commit();
      return;
    }
  }
  file.commit();
}

MeshScene fabricScene(const Fabric& fabric, std::vector<CourseMesh> courses) {
  MeshScene scene;
  // One material per distinct colour: yarns that differ only in diameter look the same.
  std::vector<std::uint32_t> materialOfYarn(fabric.yarns().size(), kNoMaterial);
  for (std::size_t y = 0; y < fabric.yarns().size(); ++y) {
    const Rgb& color = fabric.yarns()[y].color;
    for (std::size_t k = 0; k < scene.materials.size(); ++k)
      if (scene.materials[k].color == color) materialOfYarn[y] = static_cast<std::uint32_t>(k);
    if (materialOfYarn[y] != kNoMaterial) continue;
    materialOfYarn[y] = static_cast<std::uint32_t>(scene.materials.size());
    std::string hex = toHex(color);
    scene.materials.push_back({"yarn_" + hex.substr(hex.front() == '#' ? 1 : 0), color});
  }
  // Materials in order of first use by a course, the unused ones dropped.
  std::vector<std::uint32_t> renumbered(scene.materials.size(), kNoMaterial);
  std::vector<MeshMaterial> used;
  scene.meshes.reserve(courses.size());
  for (CourseMesh& course : courses) {
    if (course.yarn >= fabric.yarns().size())
      throw InvalidInputError("course " + std::to_string(course.course) + ": yarn " +
                              std::to_string(course.yarn) + " of " +
                              std::to_string(fabric.yarns().size()));
    const std::uint32_t material = materialOfYarn[course.yarn];
    if (renumbered[material] == kNoMaterial) {
      renumbered[material] = static_cast<std::uint32_t>(used.size());
      used.push_back(scene.materials[material]);
    }
    scene.meshes.push_back({"course_" + std::to_string(course.course), std::move(course.mesh),
                            renumbered[material]});
  }
  scene.materials = std::move(used);
  return scene;
}

void exportFabric(const Fabric& fabric, const SweepOptions& options,
                  const std::filesystem::path& path) {
  // Fail on a bad extension or a missing folder before the sweep, not after it.
  static_cast<void>(meshFormatFromPath(path));
  options.validate();
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw IoError("cannot write '" + path.string() + "': folder '" + folder.string() +
                  "' does not exist");
  writeMeshFile(path, fabricScene(fabric, sweepFabric(fabric, options)));
}

}  // namespace knitsim
