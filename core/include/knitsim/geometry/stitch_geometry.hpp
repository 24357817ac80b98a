#pragma once
// From a stitch pattern to yarn centrelines. Every stitch cell contributes 16 data points to the
// yarn that passes it, from the cell's P0 (the sinker point at its lower left, (jW, iC, 0)) up to
// just before the next cell's P0; each yarn of each course of the pattern repeat is then ONE
// periodic cubic curve through its cells' points (C² across cells of different types), with the
// drift (columns·W, 0, 0) of one repeat. A plain jersey repeat is one cell, and that cell is the
// paper's Table I loop, so its curve is exactly the one loopCenterline gives.
//
// The cell shapes (docs/patterns.md):
// - Knit: Table I, z = T·sin(π·fy). A loop the needle holds for k courses of tucks or misses is
//   k·C taller, so that the next loop pulled through it meets its head where it would meet an
//   ordinary head.
// - Purl: the knit loop mirrored in z: its legs lie behind (-z) the head of the loop below.
// - Tuck: a loop of the knit's outline (taller by its own held courses) that is not pulled
//   through: its z falls monotonically from 0 at the sinker to -T at the head, so it lies behind
//   the loop held with it; mirrored (+z) when the loop that pulls it through is a purl.
// - Miss: a float. Over a run of misses the yarn goes behind the fabric, z = -(z0 + (T + d - z0)
//   sin(π s)^0.3) along the run (s from 0 to 1): down quickly, then flat behind the legs of any
//   held loop, a purl's included; and a little above the sinker line. z0 is 0 for a course
//   of one yarn (the float leaves the yarn's own sinker point) and d in colourwork, so that a
//   floating yarn passes a cell corner a yarn diameter behind the yarn knitting there.
// - A loop a program moves to another needle (knitsim/stitch/loop_moves.hpp), a tuck with the
//   loop held under it included, keeps its legs on its own sinkers up to where they pass through
//   its parent's head, then leans: its upper legs and head go over to the destination needle
//   (moveLoopPoints). Where moved loops cross (a cable) they lean mostly linearly in height, their
//   leading legs forward and trailing legs back by 0.44·d, the group in front 2.1·d over the
//   other while they overlap (near the heads the rear group's trailing legs come back, and of a
//   pair the loop behind in the lean comes forward), all back to the knit's z at their heads. A
//   wider cable's loops (3×3, 4×4) lean alike, leg for leg, their offsets in from below the lean
//   to its end and the rear group forward as a whole near its top, and their cells' parameters
//   are centripetal; in a stack (a decrease) the loops behind the first sink to rank·d behind the fabric plane from
//   halfway through the lean up to their heads, so the loop above passes in front of every head
//   (a tuck in the stack has the place behind the loop held with it).

#include <array>
#include <vector>

#include "knitsim/geometry/interpolation.hpp"
#include "knitsim/geometry/loop_model.hpp"
#include "knitsim/stitch/loop_moves.hpp"
#include "knitsim/stitch/stitch_pattern.hpp"

namespace knitsim {

//! Data points per stitch cell along the yarn (Table I's 17 less the next cell's P0).
inline constexpr int kCellDataPoints = 16;

//! One yarn's path through one course of the repeat, in course coordinates: the course's sinker
//! line is y = 0 and P0 of column 0 sits at (0, 0, 0).
struct CoursePath {
  int slot = 0;                    //!< the yarn's slot in its course (PatternCourse::colors)
  int color = 0;                   //!< the colour index it carries
  std::vector<StitchType> cells;   //!< per column: what this yarn does there
  std::vector<Vec3> dataPoints;    //!< kCellDataPoints per column, in the order the yarn passes
  //! One per data point: column c's points lie in [c / columns, (c + 1) / columns), chord length
  //! within the column (its square root in a wider cable's moved cell), its P0 at exactly
  //! c / columns.
  std::vector<double> parameters;
  PeriodicCurve curve;             //!< through the data points; C(u + 1) = C(u) + (columns·W, 0, 0)

  [[nodiscard]] int columns() const noexcept { return static_cast<int>(cells.size()); }
};

//! The 16 data points of one cell, relative to its P0, for the yarn doing `type` there.
//! `held`: courses the loop is held (knit, purl, tuck); `tuckSide`: +1 when a knit pulls the tuck
//! through (it lies behind), -1 for a purl; `displacements` move a knit cell's Table I points (a
//! purl's with z mirrored); float cells are made by coursePaths, not here.
[[nodiscard]] std::array<Vec3, kCellDataPoints> loopCellPoints(
    StitchType type, const LoopParameters& loop, int held, int tuckSide,
    const LoopDisplacements& displacements);

//! Moves a loop cell's 16 points, relative to its P0, as `move` says: the lean from the height
//! where its legs leave its parent's head (in a loop held move.held courses tall) up to its head,
//! shifted by move.shift pitches, and the z of its crossing order. `side` is +1 for a knit, -1 for
//! a purl, and for a tuck the side of the loop that pulls it through (+1 a knit). A move of shift
//! 0 and one rank changes nothing.
void moveLoopPoints(std::array<Vec3, kCellDataPoints>& points, const CellMove& move,
                    const LoopParameters& loop, StitchType type, int side);

//! Every course of the repeat: its yarns' paths, slot order. Knit and purl cells are moved by
//! `displacements` (Table I ids; the relaxed jersey's), and by `moves` (per cell of the repeat,
//! its rows and columns the pattern's) where a program moved their loops.
[[nodiscard]] std::vector<std::vector<CoursePath>> coursePaths(
    const StitchPattern& pattern, const LoopParameters& loop,
    const LoopDisplacements& displacements = zeroDisplacements(),
    const LoopMoves* moves = nullptr);

}  // namespace knitsim
