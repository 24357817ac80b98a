#pragma once
// Yarn centrelines of fabrics with two layers: loops on the front needle bed and loops on the back
// bed of the same needle indices (a circular tube, interlock, full rib). The single-layer path
// (stitch_geometry.hpp) lays a course cell by cell on one sinker plane; here each loop keeps the
// bed it was made on:
// - a front-bed loop is Table I's knit cell moved to +zs (seen from +z it is a knit);
// - a back-bed loop is the knit cell mirrored in z, moved to -zs (a knit seen from -z);
// - a loop made right to left is its cell mirrored in x (Table I is symmetric, so only the order
//   along the yarn changes);
// - between neighbours on one bed the yarn stays on its layer; where it goes over to the other
//   bed (interlock, rib, the edges of a tube) it crosses z = 0 at the sinker point the two loops
//   share: at the edges of a tube that point is the column's outer edge, and the yarn turns there
//   from one layer to the other.
// Each course is then ONE periodic cubic curve through its cells' points, as in coursePaths: with
// drift (0, C, 0) for a round of a tube (one turn of the yarn's helix, C² on into the next
// round), and with the course's own span otherwise. docs/knitout.md ("Two-layer fabrics") says what is approximate.
//
// A double-bed jacquard (a course knitted in several carriage passes, one carrier each) is laid
// out by needle instead: every course has one cell per needle and bed the body knits on (front
// then back of each index, a half column each when the body knits both), and each of the course's
// yarns is one curve through all the cells, left to right: its own loops on their layers, and
// between the layers (z = 0, raised off the sinker line) past the cells of the other yarns.

#include <string>
#include <vector>

#include <optional>

#include "knitsim/geometry/stitch_geometry.hpp"
#include "knitsim/stitch/chart.hpp"
#include "knitsim/stitch/colorwork.hpp"

namespace knitsim {

//! One loop of a two-layer fabric, in the order its course's yarn makes it.
struct LayerLoop {
  int loop = 0;            //!< the stitch graph's loop id (-1 only while a jacquard is laid out)
  //! The yarn that makes it: its carrier's place in the order the program brings carriers in.
  int yarn = 0;
  bool back = false;       //!< made on the back bed
  int column = 0;          //!< needle index minus the body's lowest needle index
  int direction = 1;       //!< +1 made left to right (increasing needles), -1 right to left
  StitchType type = StitchType::Knit;  //!< Knit (a knit or split) or Tuck
  int held = 0;            //!< courses its needle holds it before the loop pulled through it
  //! Where the loop sits across its column: 0 the whole column; 1 or 2 the first or second half
  //! (in its direction) when the course makes loops on both beds of one needle index (full rib):
  //! its sinker points lie in that half, its legs and head keep the width W about its centre.
  int half = 0;
};

//! One course: one carrier's yarn, one or two carriage passes.
struct LayerCourse {
  std::vector<LayerLoop> loops;
  bool closed = false;  //!< a round of a tube: the front pass and the back pass back, one yarn
  long line = 0;        //!< line of its first loop
  //! A jacquard's course: the carriers of its passes (yarn indices), in the order knitted.
  std::vector<int> passYarns;
};

//! The body of a two-layer program (its cast-on and bind-off courses left out), what the
//! geometry needs and nothing of the loop dimensions: those come with LoopParameters.
struct TwoLayerBody {
  std::string source;
  int columns = 0;                  //!< needle indices the body spans
  std::vector<LayerCourse> courses;
  long graphLoops = 0;              //!< loops of the whole program
  int castOnCourses = 0, bindOffCourses = 0;  //!< the program's courses left out
  long twoLayerLine = 0;            //!< where the second layer starts
  //! A double-bed jacquard: some course is knitted in several passes (one yarn each), and every
  //! course's cells are the body's needles and beds in needle order, whichever yarn knits them.
  bool jacquard = false;

  //! Loops per course (the same for every course; twoLayerBody checks it).
  [[nodiscard]] int cellsPerCourse() const {
    return courses.empty() ? 0 : static_cast<int>(courses.front().loops.size());
  }
  [[nodiscard]] long loopCount() const;
};

//! The body as a chart of courses × cells in yarn order: K a front-bed loop, P a back-bed loop
//! (a knit seen from behind), T a tuck. It is what Fabric::stitch reports; the geometry does not
//! read it.
[[nodiscard]] StitchChart twoLayerChart(const TwoLayerBody& body);

//! For a jacquard of several yarns, which yarn each cell shows: the colour chart of
//! Fabric::stitch. Empty otherwise.
[[nodiscard]] std::optional<ColorChart> twoLayerColorChart(const TwoLayerBody& body);

//! How far each layer's sinker plane lies from z = 0 (zs above), for yarns of diameter d: for a
//! tube 0.6·d (the centrelines of the layers' facing sides 1.2·d apart, so that the two layers
//! clear each other), for interlocked layers d/2, for a jacquard 1.1·d (room between the layers for
//! the yarns that miss).
[[nodiscard]] double layerOffset(const TwoLayerBody& body, double yarnDiameter);

//! Every course's yarn (one slot each), in course coordinates: P0 of column 0 at x = 0, the
//! course's sinker line at y = 0. Cell k of course i is its k-th loop; the curve's period is the
//! whole course; a jacquard's course has one path per yarn, slots in the order the yarns first
//! appear along the cells (StitchPattern's order). Throws InvalidParameterError("knitout") when
//! two data points coincide.
//! `yarnDiameter` is the largest of the fabric's yarns (it sets zs).
[[nodiscard]] std::vector<std::vector<CoursePath>> twoLayerCoursePaths(const TwoLayerBody& body,
                                                                       const LoopParameters& loop,
                                                                       double yarnDiameter);

}  // namespace knitsim
