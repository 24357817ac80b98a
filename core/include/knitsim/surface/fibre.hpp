#pragma once
// Fibre detail: the fibres on each ply's surface and the hairs standing off the yarn, as polylines
// with a width, and as ribbons (two triangles a segment) for the mesh files. docs/rendering.md
// ("Fibre detail") derives the geometry and shows it.
//
// The ideal helical yarn (Hearle, Grosberg and Backer): within a ply of radius R the fibres are
// helices about the ply's axis at the fibre twist Tf, fibre f at angle
//   φ_f(s) = φ0_f + σ 2π Tf s   (σ = +1 for Z, -1 for S; on the ply's rotation-minimising frames),
// with the helix angle atan(2π ρ Tf) at radius ρ. Fibres migrate (Morton; Hearle, Gupta and
// Merchant's ideal migration): ρ² / R² runs evenly from 0 to 1 and back over a migration period
// Lm, each fibre at its own phase, which keeps the packing even across the section. Only the
// outer layer shows: a fibre is drawn where ρ is within one fibre diameter df of R, lifted by
// df/2 so it lies on the ply tube (drawn radius from R - df/2 up to R + df/2), with a coverage that
// rises from 0 where it dives under to 1 at the top of its visit.
//
// Hairs: protruding fibre ends leave the yarn's envelope at points of a Poisson process, hairiness
// per mm of yarn, at a uniformly random angle; their lengths are exponential with mean
// hair_length (the hair-length counts of Zweigle's testers fall off about exponentially); each
// leaves along the surface fibres' direction, tilted outward by 15° to 60°, and bends and twirls
// a little, never back into the yarn.
// Seeded from the course and slot: the same spec gives the same hairs.

#include <cstdint>
#include <span>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/surface/mesh.hpp"
#include "knitsim/surface/ply.hpp"
#include "knitsim/surface/sweep.hpp"

namespace knitsim {

//! Fibre packing fraction in a ply (fibre area / ply section): the drawn fibre diameter is
//! df = dp sqrt(φ / N), consistent with the ply's diameter whatever the count.
inline constexpr double kFibrePackingFraction = 0.6;
//! More fibres a ply than this are drawn as this many, each as wide as the fibres it stands for
//! cover together (the same surface coverage, coarser strands).
inline constexpr int kMaxDrawnFibresPerPly = 400;
//! The migration period in turns of the fibre twist (knitsim's choice, not a measured figure).
inline constexpr double kMigrationTurns = 3.0;
//! Samples a turn of the fibre helix.
inline constexpr int kFibreSamplesPerTurn = 24;

//! How the fibres of one ply are drawn, everything resolved.
struct FibreStructure {
  int fibresPerPly = 1;        //!< N, the yarn's
  int drawnFibresPerPly = 1;   //!< min(N, kMaxDrawnFibresPerPly)
  double fibreDiameter = 0.0;  //!< df of a drawn fibre, mm
  double twistPerMm = 0.0;     //!< Tf, the fibre twist within a ply (the singles' twist)
  TwistDirection direction = TwistDirection::Z;
  double migrationPeriod = 0.0;  //!< Lm, mm
  double hairiness = 0.0;        //!< hairs per mm of yarn
  double hairLengthMm = 0.0;     //!< their mean length
  double plyDiameter = 0.0;      //!< dp, mm
  double yarnDiameter = 0.0;     //!< d, the envelope, mm
  //! The outside twist the hairs lean along: the ply twist of a plied yarn, else Tf.
  double outsideTwistPerMm = 0.0;
  TwistDirection outsideDirection = TwistDirection::Z;
};

//! The fibre structure of `spec`'s yarn (resolved as `yarn`) at diameter d. The fibre twist is
//! the outside twist of a single; a plied yarn's singles get the preset's singles twist factor on
//! the singles' count, in the other direction to the ply twist (Z singles plied S). Held at a
//! helix angle of kMaxSurfaceHelixDegrees at the ply's surface.
[[nodiscard]] FibreStructure fibreStructure(const FabricSpec& spec, const ResolvedYarn& yarn,
                                            double yarnDiameter);

//! Polylines of one width: curve k is points [first[k], first[k] + count[k]).
struct FibreCurves {
  std::vector<Vec3f> points;
  std::vector<Vec3f> tangents;  //!< unit, along the curve
  std::vector<Vec3f> normals;   //!< unit, at right angles to the tangent: the way a ribbon faces
  std::vector<float> coverage;  //!< 0 to 1: how much of the fibre's width is there (tips, dives)
  std::vector<std::uint32_t> first;
  std::vector<std::uint32_t> count;
  double width = 0.0;  //!< mm, a fibre diameter

  [[nodiscard]] std::size_t curveCount() const noexcept { return first.size(); }
  [[nodiscard]] std::size_t segmentCount() const noexcept;
  //! Appends `other`'s curves (their widths should agree; this one's is kept).
  void append(const FibreCurves& other);
};

//! A yarn piece's fibres: the surface fibres of every ply, and the hairs.
struct YarnFibres {
  FibreCurves fibres;
  FibreCurves hairs;
};

//! The fibres on plies laid on `frames` (the yarn's centreline frames, as sweepPlies takes them)
//! and the hairs along it; `seed` picks the fibres' phases and the hairs.
[[nodiscard]] YarnFibres fibresAlongFrames(std::span<const Frame> frames, const PlyLayout& layout,
                                           const PlyTwist& plyTwist,
                                           const FibreStructure& structure, std::uint64_t seed);

//! Frames a loop the fibres of a course need: kFibreSamplesPerTurn a turn of the fibre twist,
//! kPlyRingsPerTurn a turn of the ply twist, and at least `samplesPerLoop`.
[[nodiscard]] int fibreSamplesPerLoop(const FibreStructure& structure, double plyTwistPerMm,
                                      double loopLength, int samplesPerLoop);

//! One course yarn's fibres in fabric coordinates (on the same plies as sweepCoursePlies).
struct CourseFibres {
  int course = 0;
  int slot = 0;
  std::uint16_t yarn = 0;  //!< index into Fabric::yarns()
  YarnFibres fibres;
};
[[nodiscard]] CourseFibres courseFibres(const Fabric& fabric, int course, int slot,
                                        const SweepOptions& options, const ResolvedYarn& yarn);

//! Every course's yarns' fibres, courseYarnPieces order, on the available cores.
[[nodiscard]] std::vector<CourseFibres> fabricFibres(const Fabric& fabric,
                                                     const SweepOptions& options);

//! The yarn board's piece (render --view yarn): course 0's yarn straight along x from 0 to
//! `lengthMm`, with the plies' phase starting at 0.
[[nodiscard]] YarnFibres straightYarnFibres(const Fabric& fabric, double lengthMm);

//! Ribbons for the mesh files: per curve point two vertices ±width/2 across the curve (along
//! tangent × normal), two triangles a segment, facing `normals`; u runs along the curve from 0 to
//! 1, v across it.
[[nodiscard]] TriangleMesh fibreRibbons(const FibreCurves& curves);

}  // namespace knitsim
