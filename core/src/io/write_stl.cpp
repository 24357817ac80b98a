// Binary STL: the format 3D printers' slicers read. Triangles only, in millimetres (what slicers
// assume); no colour, since the attribute word has no agreed meaning.

#include <Eigen/Geometry>
#include <limits>
#include <ostream>
#include <string>

#include "knitsim/export.hpp"
#include "mesh_writing.hpp"

namespace knitsim {

namespace {

// The facet normal from the corners, counter-clockwise seen from outside; computed in double so
// the file does not depend on the order of float rounding. A degenerate facet gets (0, 0, 0),
// which slicers read as "compute it yourself".
Vec3f facetNormal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Eigen::Vector3d n = (b - a).cast<double>().cross((c - a).cast<double>());
  const double length = n.norm();
  if (!(length > 0.0)) return Vec3f::Zero();
  return (n / length).cast<float>();
}

}  // namespace

void writeStl(std::ostream& out, const MeshScene& scene) {
  scene.validate();
  const std::size_t triangles = scene.triangleCount();
  if (triangles > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("STL: " + std::to_string(triangles) +
                            " triangles do not fit the 32-bit triangle count");

  // The header must not start with "solid", or readers take the file for ASCII STL.
  std::string header = "knitsim binary STL; units: millimetres";
  header.resize(80, '\0');
  io_detail::BinaryWriter bin(out);
  bin.bytes(header);
  bin.u32(static_cast<std::uint32_t>(triangles));
  for (const SceneMesh& part : scene.meshes) {
    const auto& p = part.mesh.positions;
    const auto& idx = part.mesh.indices;
    for (std::size_t t = 0; t < idx.size(); t += 3) {
      const Vec3f& a = p[idx[t]];
      const Vec3f& b = p[idx[t + 1]];
      const Vec3f& c = p[idx[t + 2]];
      const Vec3f n = facetNormal(a, b, c);
      for (const Vec3f* v : {&n, &a, &b, &c})
        for (int k = 0; k < 3; ++k) bin.f32((*v)[k]);
      bin.u16(0);
    }
  }
  bin.finish();
}

}  // namespace knitsim
