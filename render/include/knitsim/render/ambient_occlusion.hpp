#pragma once
// Ambient occlusion baked into the vertices of the one loop mesh that every loop shares.
//
// Plain knit is periodic: loop (i, j)'s neighbourhood is loop (0, 0)'s moved by its offset, so the
// occlusion one loop receives from the loops around it is the same for every interior loop and is
// computed once, on the CPU, for the shared mesh. Rays leave each vertex over the hemisphere
// about its normal (cosine-weighted) and are tested against the yarns of the neighbouring loops,
// approximated by spheres of the yarn's diameter closely spaced along their centrelines.

#include <span>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/surface/mesh.hpp"

namespace knitsim::render {

struct OcclusionOptions {
  int rays = 48;               //!< per vertex
  double reachDiameters = 2.0;  //!< rays longer than this many yarn diameters count as open
  //! Neighbours within this many courses and wales, limited to the fabric's size, occlude.
  int courseReach = 2;
  int waleReach = 1;
};

//! One value per vertex of `loopMesh` (loop (0, 0), P0 at the origin): the fraction of
//! cosine-weighted rays that hit a yarn within the reach, in [0, 1]. `diameter` is the yarn
//! diameter of the occluders. Throws InvalidParameterError("rays", ...) for rays < 1.
[[nodiscard]] std::vector<float> bakeLoopOcclusion(const Fabric& fabric,
                                                   const TriangleMesh& loopMesh, double diameter,
                                                   const OcclusionOptions& options = {});
//! The same for one cell of a pattern repeat (sweepCell's mesh of repeat course `row`, column
//! `column`): the occluders are every yarn of the courses and wales around that cell.
[[nodiscard]] std::vector<float> bakeCellOcclusion(const Fabric& fabric, const TriangleMesh& cellMesh,
                                                   double diameter, int row, int column,
                                                   const OcclusionOptions& options = {});
//! The same for points on course `course`'s yarns in fabric coordinates, for meshes that are not
//! instances of one cell (ply detail sweeps each course whole). Each point is baked as a tube
//! vertex would be: `positions` on the yarn's surface, `normals` out from its centreline. The
//! occluders are every yarn of the courses within options.courseReach, over all wales (the wale
//! reach is not used), at the fabric's edges only those there are. Throws
//! InvalidParameterError("course", ...) for a course not in the fabric and ("normals", ...) when
//! the spans differ in length.
[[nodiscard]] std::vector<float> bakeCourseOcclusion(const Fabric& fabric, int course,
                                                     std::span<const Vec3f> positions,
                                                     std::span<const Vec3f> normals,
                                                     double diameter,
                                                     const OcclusionOptions& options = {});

}  // namespace knitsim::render
