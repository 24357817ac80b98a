#pragma once
// Mesh export: the swept yarn tubes of a fabric written as glTF 2.0 (.glb, .gltf), PLY, OBJ + MTL
// and STL. One writer per format, each on an std::ostream so tests can compare bytes without
// files; writeMeshFile() and exportFabric() pick the format from the extension and write through
// AtomicFileWriter, so a failed export leaves nothing behind.
//
// Units: the model works in millimetres and PLY, OBJ and STL are written in millimetres. glTF is
// defined in metres, so the glTF writers scale positions by kGltfMetresPerMillimetre.
//
// Colours: materials hold sRGB colours, as Fabric's yarns do. glTF's baseColorFactor and MTL's Kd
// are written in linear space (what glTF requires and what Blender reads and writes as Kd); PLY's
// vertex colours are 8-bit sRGB, as image bytes are.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/surface/mesh.hpp"
#include "knitsim/progress.hpp"
#include "knitsim/surface/sweep.hpp"

namespace knitsim {

//! The mesh file formats knitsim writes.
enum class MeshFormat { Glb, Gltf, Ply, Obj, Stl };

//! The format named by a path's extension (case-insensitive: .glb .gltf .ply .obj .stl).
//! Throws InvalidParameterError("output", ...) listing the allowed extensions otherwise.
[[nodiscard]] MeshFormat meshFormatFromPath(const std::filesystem::path& path);
//! ".glb", ".gltf", ".ply", ".obj" or ".stl".
[[nodiscard]] std::string_view meshFormatExtension(MeshFormat format);

inline constexpr double kGltfMetresPerMillimetre = 0.001;

//! A named surface colour. `color` is sRGB, components in [0, 1].
struct MeshMaterial {
  std::string name;
  Rgb color;
};

//! One mesh of a scene (for a fabric: one course's yarn tube) and the material it is drawn with.
struct SceneMesh {
  std::string name;
  TriangleMesh mesh;
  std::uint32_t material = 0;  //!< index into MeshScene::materials
};

//! What the writers take: meshes in millimetres, each with one material.
struct MeshScene {
  std::vector<MeshMaterial> materials;
  std::vector<SceneMesh> meshes;
  //! glTF only (fibre detail): a TANGENT per vertex (vec4: along u, the yarn, ply or fibre, made
  //! perpendicular to the normal; w = ±1 the handedness of the uvs) and every material with
  //! KHR_materials_sheen (the yarn's colour as sheen) and doubleSided, for the fibre ribbons.
  bool yarnShading = false;

  //! Throws InvalidInputError when a mesh's normals or uvs are not one per position, its index
  //! count is not a multiple of three, an index or a material index is out of range, a position
  //! is not finite or a normal is not finite and non-zero, its seam is inconsistent (seamUvs not
  //! one per seam vertex, uvIndices neither empty nor one per index, a corner's uv index neither
  //! its vertex nor one of that vertex's seam uvs), or a name is empty or holds white space (OBJ
  //! and MTL names cannot).
  void validate() const;
  [[nodiscard]] std::size_t vertexCount() const noexcept;
  [[nodiscard]] std::size_t triangleCount() const noexcept;
};

//! The writers validate the scene first (MeshScene::validate) and renormalise normals in single
//! precision. Meshes without triangles are left out. They throw IoError when the stream fails.

//! PLY, binary little-endian: vertex x y z nx ny nz (float) red green blue (uchar, sRGB of the
//! mesh's material), face `list uchar uint vertex_indices`. All meshes in one vertex list. No uvs,
//! so a mesh's seam (TriangleMesh::uvIndices) is left out: its vertices are written once.
void writePly(std::ostream& out, const MeshScene& scene);

//! Binary STL: an 80-byte header, the triangle count (uint32) and per triangle the facet normal,
//! its three corners (float) and a zero attribute word. Materials are not written.
//! Throws InvalidInputError when the scene has 2^32 triangles or more.
void writeStl(std::ostream& out, const MeshScene& scene);

//! Wavefront OBJ: v and vn per vertex, vt per vertex and then per seam uv, `o` and `usemtl` per
//! mesh, faces v/vt/vn (vt from uvIndices where the mesh has a seam: positions stay shared across
//! it). The file refers to its materials as `mtllib mtlFileName` (a file name in the same folder).
void writeObj(std::ostream& out, const MeshScene& scene, const std::string& mtlFileName);
//! The MTL library for writeObj: one matte material per MeshMaterial, Kd in linear space.
void writeMtl(std::ostream& out, const MeshScene& scene);

//! glTF 2.0 binary (.glb): a JSON chunk padded with spaces and a BIN chunk padded with zeros. One
//! node and mesh per SceneMesh, in seamSplit's layout (glTF has one index per vertex: each seam
//! uv is a copy of its vertex, nothing else is repeated); POSITION (with min/max, in metres),
//! NORMAL, TEXCOORD_0 (v flipped to glTF's top-left origin) and uint32 indices; one material per MeshMaterial with its
//! baseColorFactor in linear space; asset.generator "knitsim". Throws InvalidInputError when the
//! result would pass glTF's 4 GiB limit.
void writeGlb(std::ostream& out, const MeshScene& scene);
//! glTF 2.0 JSON (.gltf), one self-contained file: the buffer is a base64 data URI.
void writeGltf(std::ostream& out, const MeshScene& scene);

//! Writes `scene` to `path` in the format of its extension (meshFormatFromPath), atomically
//! (AtomicFileWriter). OBJ also writes its MTL beside it, named after its content:
//! `<stem>.<16 hex digits of a hash of the MTL text>.mtl`, so that the MTL an OBJ names always
//! holds that OBJ's materials, whichever of several concurrent writers finished last. Both are
//! complete before either is moved into place, the MTL first; the stem's older MTLs are then
//! removed. Throws InvalidParameterError("output", ...) for an unknown extension and IoError when
//! the folder does not exist or writing fails; a failure leaves no file behind.
void writeMeshFile(const std::filesystem::path& path, const MeshScene& scene);

//! The scene of a swept fabric: one mesh per yarn piece named "course_<i>" (or
//! "course_<i>_yarn_<k>" in colourwork), each closed by index (sweepCourse), and one material per
//! distinct yarn colour, named "yarn_<rrggbb>", in order of first use.
[[nodiscard]] MeshScene fabricScene(const Fabric& fabric, std::vector<CourseMesh> courses);

//! The fabric as instances (glTF's EXT_mesh_gpu_instancing), for .glb: one loop mesh per distinct
//! yarn diameter (sweepLoop, in metres), and per distinct diameter and colour one mesh (sharing
//! that loop's accessors, with the colour's material "yarn_<rrggbb>") and one node whose
//! TRANSLATION accessor holds the loops' offsets (origin + loopOffset), 12 bytes a loop. The
//! extension is in extensionsUsed, not extensionsRequired: viewers without it open the file and
//! draw one loop per node at the origin. The loops are open tubes (sweepLoop): the fabric edges
//! have no end caps, unlike the flattened export.
void writeInstancedGlb(std::ostream& out, const Fabric& fabric, const SweepOptions& options);

//! How exportFabric writes.
struct ExportOptions {
  //! .glb only: writeInstancedGlb instead of one flattened mesh per course.
  bool instancing = false;
  //! Called as the file is written; the fraction is of the bytes of the file.
  ProgressCallback progress;
  //! Threads that sweep and encode courses (0: the hardware's); the calling thread writes.
  unsigned workers = 0;
};

//! The fabric swept and written to `out` in `format`, course by course: the header counts come
//! from the first course's mesh (every course has the same vertex and triangle counts), and the
//! courses are swept and encoded by worker threads, in batches, a few batches ahead of the
//! calling thread, which writes them in order. Memory stays at a few batches, whatever m. The
//! bytes are those of the scene writers on fabricScene(fabric, sweepFabric(fabric, options)).
//! PLY writes its face list from the first course's indices moved by each course's first vertex.
//! GLB and .gltf sweep twice: once for the position bounds the JSON needs first, once to write
//! (.gltf encodes the buffer to base64 as it goes). OBJ is streamed, with its materials in `mtl`
//! (may be null: then not written). Every course is checked to be finite in 32-bit floats before
//! the first byte is written (PLY, STL and OBJ sweep once more for it): a far origin or a huge
//! yarn throws InvalidInputError naming the course and the origin, and `out` gets nothing.
//! Throws what sweepCourse throws, InvalidInputError past a format's limits (2³² PLY vertices, 2³²
//! STL triangles, 4 GiB GLB), InvalidParameterError("instancing", ...) when instancing is asked
//! for another format than .glb, and IoError when the stream fails.
void writeFabric(std::ostream& out, const Fabric& fabric, const SweepOptions& options,
                 MeshFormat format, const ExportOptions& exportOptions = {},
                 std::ostream* mtl = nullptr, const std::string& mtlFileName = "");

//! writeFabric to `path` in the format of its extension, atomically (OBJ with its MTL, named as
//! writeMeshFile names it). The
//! extension and the folder are checked before the sweep, so a bad path fails at once. Throws what
//! writeFabric and AtomicFileWriter throw; a failure leaves no file behind.
void exportFabric(const Fabric& fabric, const SweepOptions& options,
                  const std::filesystem::path& path, const ExportOptions& exportOptions = {});

}  // namespace knitsim
