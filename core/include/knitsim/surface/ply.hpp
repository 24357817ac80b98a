#pragma once
// Plied yarns: the plies' centrelines as helices about the yarn's centreline, on the
// rotation-minimising frames the sweep computes, and each ply swept as its own tube.
// docs/rendering.md ("Yarn structure") derives the layout and shows it.
//
// A yarn of p plies of diameter dp: the ply centres sit on a circle of radius
//   r = dp / (2 sin(π/p))   (p >= 2; each ply touches its two neighbours: 2 plies r = dp/2,
//                            3 plies r = dp/√3, 4 plies r = dp/√2, 6 plies r = dp)
// and the yarn's envelope diameter is d = dp + 2r = dp (1 + 1/sin(π/p)). knitsim keeps d, the
// diameter of docs/model.md (from the count), as the envelope, so dp = d sin(π/p) / (1 + sin(π/p)).
// Ply k's phase about the frame's normal at arc length s (mm) is
//   θ_k(s) = θ0 + 2πk/p + σ 2π T s,   T in turns per mm, σ = +1 for Z, -1 for S,
// and its centre C(s) + r (cos θ N + sin θ B): with (N, B, T) right-handed, σ = +1 is a
// right-handed helix, a Z yarn's.

#include <span>
#include <string_view>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/surface/sweep.hpp"

namespace knitsim {

//! How much of the yarn's structure a surface shows: one tube of diameter d, one tube per ply, or
//! the plies with fibre curves on their surface and hairs standing off (knitsim/surface/fibre.hpp).
enum class YarnDetail { Tube, Ply, Fibre };

//! "tube", "ply", "fibre" <-> detail. Parsing throws InvalidParameterError("detail", ...).
[[nodiscard]] YarnDetail parseYarnDetail(std::string_view text);
[[nodiscard]] std::string_view toString(YarnDetail detail);

struct PlyLayout {
  int plies = 1;
  double plyDiameter = 0.0;   //!< dp, mm
  double helixRadius = 0.0;   //!< r, mm: from the yarn's centreline to each ply's
};

//! The layout of `plies` plies (1 to kMaxYarnPlies) in a yarn of envelope diameter d (above).
//! One ply: dp = d, r = 0. Throws InvalidParameterError("plies", ...) or ("yarn_diameter", ...).
[[nodiscard]] PlyLayout plyLayout(int plies, double yarnDiameter);

struct PlyTwist {
  double turnsPerMm = 0.0;  //!< T: the ply twist (turns per metre / 1000)
  TwistDirection direction = TwistDirection::Z;
  double startPhase = 0.0;  //!< θ0, radians
};

//! θ_k(s) above, radians.
[[nodiscard]] double plyPhase(const PlyTwist& twist, int plies, int ply, double arcLength);

//! Cumulative chord length of the frames' points, mm: 0 at the first.
[[nodiscard]] std::vector<double> frameArcLengths(std::span<const Frame> frames);

//! Each ply's centreline at the yarn's frames: plies × frames.size() points, ply-major, and their
//! unit tangents (central differences, one-sided at the ends). `arcLength` as frameArcLengths.
struct PlyCentrelines {
  std::vector<std::vector<Vec3>> points;
  std::vector<std::vector<Vec3>> tangents;
};
[[nodiscard]] PlyCentrelines plyCentrelines(std::span<const Frame> frames,
                                            std::span<const double> arcLength,
                                            const PlyLayout& layout, const PlyTwist& twist);

//! Frames along the straight yarn from (0, 0, 0) to (length, 0, 0): tangent +x, normal +y,
//! binormal +z (towards a viewer in front), `samples` + 1 of them.
[[nodiscard]] std::vector<Frame> straightYarnFrames(double lengthMm, int samples);

//! Each ply's own rotation-minimising frames along its centreline (plyCentrelines), starting from
//! the direction away from the yarn's axis: the frames sweepPlies sweeps each ply tube along.
[[nodiscard]] std::vector<std::vector<Frame>> plyFrames(std::span<const Frame> frames,
                                                        const PlyLayout& layout,
                                                        const PlyTwist& twist);

//! A course's yarn laid out for its plies: frames in fabric coordinates (`perLoop` a loop, one
//! period's frames computed once and moved by the curve's drift for every later period), the ply
//! layout for the yarn's diameter and the twist with the course's start phase.
struct CourseYarnFrames {
  std::vector<Frame> frames;
  PlyLayout layout;
  PlyTwist twist;
  double loopLength = 0.0;  //!< mm of centreline a loop (a coarse polyline's)
};
[[nodiscard]] CourseYarnFrames courseYarnFrames(const Fabric& fabric, int course, int slot,
                                                int perLoop, const ResolvedYarn& yarn);

//! One loop's centreline length of a course's yarn, mm (a 32-point-a-loop polyline).
[[nodiscard]] double courseLoopLength(const Fabric& fabric, int course, int slot);

//! Rings along the yarn so that each ply turn gets at least this many.
inline constexpr int kPlyRingsPerTurn = 16;

//! The plies of the yarn laid on `frames`, one closed tube each (sweepAlongFrames, the
//! options' sides scaled to the ply's perimeter, at least 6): `plies` meshes.
[[nodiscard]] std::vector<TriangleMesh> sweepPlies(std::span<const Frame> frames,
                                                   const PlyLayout& layout, const PlyTwist& twist,
                                                   const SweepOptions& options);

//! A course's yarn (slot) as plies in fabric coordinates, with `yarn`'s structure: one mesh per
//! ply (CourseMesh::slot is the yarn's slot; the ply is the mesh's place in the result). Rings:
//! options.samplesPerLoop a loop, more where the twist needs kPlyRingsPerTurn a turn. Courses
//! start at different phases (θ0 from the course number), as yarns laid side by side do.
[[nodiscard]] std::vector<CourseMesh> sweepCoursePlies(const Fabric& fabric, int course, int slot,
                                                       const SweepOptions& options,
                                                       const ResolvedYarn& yarn);

//! Every course's yarns as plies, courseYarnPieces order, each piece's plies in ply order.
[[nodiscard]] std::vector<CourseMesh> sweepFabricPlies(const Fabric& fabric,
                                                       const SweepOptions& options);

}  // namespace knitsim
