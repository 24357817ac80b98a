#pragma once
// Removing the model's interpenetration (`--relax`). Where course i and course i+1 overlap, the
// paper's centrelines have the same z at y = (H + C)/2 and are only about 0.2·W apart in the plane
// (docs/model.md), so any realistic yarn passes through its neighbour. relaxLoop moves the loop's
// data points as little as it can (least sum of squared displacements) until the smallest distance
// between yarn centrelines is at least the yarn diameter, keeping what the model promises:
// - periodicity and C2 continuity: the moved points are interpolated as the paper's are;
// - the joints: P0 and P8 stay put;
// - the intermeshing: at every crossing of two yarns in the xy projection, the same yarn stays in
//   front (yarnCrossings before and after must agree), so the knit's legs stay in front of the
//   head they pass through;
// - mirror symmetry about x = W/2 (P_k and its partner move together, x mirrored, P4 on the
//   symmetry line) for yarns up to W/4: a symmetric loop cannot take a thicker one (relaxLoop
//   says why), so above it the points move freely and the loop leans.

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "knitsim/geometry/loop_model.hpp"

namespace knitsim {

//! Pairs of data points mirrored about x = W/2: (1,7), (2,6), (3,5), (9,16), (10,15), (11,14),
//! (12,13). P0, P4 and P8 are their own mirror images.
inline constexpr std::array<std::array<int, 2>, 7> kMirrorPairs = {
    {{1, 7}, {2, 6}, {3, 5}, {9, 16}, {10, 15}, {11, 14}, {12, 13}}};

//! Where two stretches of yarn cross in the xy projection (the fabric seen from the front), and
//! which is in front. The first yarn is always loop (0, 0); the other is loop (course, wale) of a
//! course at or above it (course 0: a later stretch of the same course's yarn).
struct Crossing {
  int course = 0;     //!< course of the other loop, >= 0
  int wale = 0;       //!< wale of the other loop
  double u = 0.0;     //!< parameter on loop (0, 0), in [0, 1)
  double v = 0.0;     //!< parameter on the other loop, in [0, 1)
  double zGap = 0.0;  //!< z on loop (0, 0) minus z on the other loop, mm
  [[nodiscard]] bool firstInFront() const noexcept { return zGap > 0.0; }
};

//! Every crossing of loop (0, 0)'s centreline with the centrelines of the loops within reach of it
//! (courses 0 and above; a course below is the same crossing seen from the other yarn), sorted by
//! (course, wale, u). Found on a polyline of `samplesPerLoop` chords a loop and refined by
//! Newton's method on the projected curves. The centreline is that of a loop with P0 at (0, 0, 0).
//! Throws InvalidParameterError("samples_per_loop") for fewer than 16 samples.
[[nodiscard]] std::vector<Crossing> yarnCrossings(const LoopCenterline& centerline,
                                                  double courseSpacing, int samplesPerLoop = 256);

//! True when both lists hold the same crossings in the same order with the same yarn in front:
//! equal (course, wale) sequences and equal firstInFront() at each. Positions may differ.
[[nodiscard]] bool sameCrossingOrder(const std::vector<Crossing>& before,
                                     const std::vector<Crossing>& after);

//! The documented valid range of relaxLoop (docs/validation.md, tests/test_relax.cpp): d/W up to
//! 0.35, H/W 0.8 to 2.2, C/H 0.45 to 0.85, T/W 0.2 to 0.6; with the loop length held (a stitch
//! length given) until the loop jams. Outside it relaxLoop may still succeed (it checks its result
//! either way); when it cannot, it throws.
inline constexpr double kRelaxMaxDiameterRatio = 0.35;                     //!< d / W
//! Up to this d / W the relaxed loop keeps its mirror symmetry (d <= W/4, see relaxLoop).
inline constexpr double kRelaxSymmetricDiameterRatio = 0.25;
inline constexpr std::array<double, 2> kRelaxHeightRatio = {0.8, 2.2};     //!< H / W
inline constexpr std::array<double, 2> kRelaxSpacingRatio = {0.45, 0.85};  //!< C / H
inline constexpr std::array<double, 2> kRelaxThicknessRatio = {0.2, 0.6};  //!< T / W

//! What relaxLoop did. Lengths in mm.
struct RelaxationReport {
  double targetClearance = 0.0;  //!< d · (1 + margin): what the points were moved to reach
  double clearanceBefore = 0.0;  //!< smallest centreline distance of the given points (exact)
  double clearanceAfter = 0.0;   //!< the same after relaxation (exact, centerlineClearance)
  LoopDisplacements displacements = zeroDisplacements();  //!< id order; P0 and P8 zero
  double maxDisplacement = 0.0;                           //!< largest |displacement|
  double rmsDisplacement = 0.0;  //!< sqrt of the mean of |displacement|² over the 17 points
  std::vector<int> movedPoints;  //!< ids moved by more than 1e-9 mm, ascending
  int crossingCount = 0;         //!< crossings of loop (0, 0), unchanged by the relaxation
  int iterations = 0;            //!< linearised steps taken; 0 when nothing had to move
  double loopLengthBefore = 0.0;  //!< centreline length of one loop (loopLength), given points
  double loopLengthAfter = 0.0;   //!< the same after; within loopLengthTolerance of it when held
};

struct RelaxOptions {
  double margin = 1e-3;  //!< relative: the clearance reached is at least d · (1 + margin)
  int maxIterations = 60;
  //! Hold the given loop's length (the yarn fed per needle) as an equality constraint in every
  //! step. Fabric sets it when a stitch length was given; on by default for direct callers.
  bool keepLoopLength = true;
  double loopLengthTolerance = 1e-4;  //!< relative; from 1e-9 to 0.01
};

//! Moves the data points of `loop`, starting from `start` (usually zero), as little as possible
//! until the smallest distance between yarn centrelines of an unbounded fabric of these loops
//! (centerlineClearance, knitsim/geometry/clearance.hpp) is at least `yarnDiameter · (1 + margin)`,
//! keeping P0 and P8, periodicity, C2 continuity and the crossing order, and the mirror symmetry
//! where it can (see the file comment). Method: sequential least-norm steps on the linearised
//! clearance constraints of every close pair of yarn stretches (and, with keepLoopLength, the loop
//! length as an equality), each taken only as far as it lowers an exact-penalty merit function
//! (½ sum of squared displacements plus weighted shortfalls of the exact clearance and of the
//! length), elastic (a linearisation that cannot be met is met as far as it can) and damped towards
//! the current iterate when they fail. A yarn below W/4 is cleared symmetrically from a small push
//! of the heads back and the legs forward (at the collision the yarns are side by side at equal z,
//! where moving z has no first-order effect). A thicker one (or when that fails) drops the symmetry:
//! from a start that parts the halves of the loop and course 0's upper legs from course 1's lower
//! legs in depth, feasibility-seeking steps (each asking a little more clearance than the last)
//! find a clearing position, and least-movement steps then take back what they can. The result is
//! the best iterate found (the least movement among those that clear, hold the length and keep the
//! crossings), never merely the last one. When the given points already clear d, nothing moves.
//! Throws NumericalError ("relax: ...") when no such displacement is found: the loop cannot take
//! the yarn (it jams; with the length held this comes early: the default loop at L 2.8 mm clears
//! at l/d 15.2 and fails at 14.6);
//! the message gives the best clearance reached, the target and the loop. The same at once for
//! d >= C, which no displacement can clear (a point and its copy one course up are C apart), and
//! for d >= W/2, far beyond the range. The loop's own errors for invalid loops.
[[nodiscard]] RelaxationReport relaxLoop(const LoopParameters& loop, double yarnDiameter,
                                         const LoopDisplacements& start = zeroDisplacements(),
                                         const RelaxOptions& options = {});

//! {"target_clearance_mm", "clearance_before_mm", "clearance_after_mm", "max_displacement_mm",
//! "rms_displacement_mm", "moved_points": [ids], "displacements_mm": [[x, y, z] × 17],
//! "crossings", "iterations"}.
[[nodiscard]] nlohmann::json relaxationToJson(const RelaxationReport& report);

}  // namespace knitsim
