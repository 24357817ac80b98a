#pragma once
// Charts of what a knitout program knits, and programs that knit a chart.
//
// A program's chart has one row per course (row 0 = course 0) and one column per needle index
// from the lowest the program knits on to the highest: K a loop knitted on the front bed (a knit
// stitch seen from the front), P one knitted on the back bed (a purl), T a tuck, M a needle that
// holds its loop through the course, '.' no stitch. Only single-layer fabrics have a chart: a
// tube or a double-bed fabric (double jersey, interlock, full rib) holds loops of one needle
// index on both beds in one course.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "knitsim/stitch/chart.hpp"
#include "knitsim/stitch/colorwork.hpp"
#include "knitsim/stitch/knitout.hpp"

namespace knitsim::knitout {

struct KnitoutChart {
  std::int64_t firstNeedle = 0;  //!< needle index of column 0
  int columns = 0;
  int rows = 0;
  std::vector<char> cells;  //!< rows × columns, row 0 = course 0: '.', 'K', 'P', 'T', 'M'
  //! Per cell, the yarn of the loop made there: its face carrier's place in the order the program
  //! brings carriers in (StitchGraph::yarnOrder), or -1 where no loop was made ('.' and 'M').
  std::vector<int> yarns;
  int castOnRows = 0;       //!< leading courses made only of the first loops on their needles
  int bindOffRows = 0;      //!< trailing courses of a chain bind-off (one moved loop each)
  [[nodiscard]] char at(int row, int column) const {
    return cells[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns) +
                 static_cast<std::size_t>(column)];
  }
};

//! The chart of a single-layer program. Throws ChartError "SOURCE:LINE: ..." naming the loops of
//! a needle index on both beds in one course, or "SOURCE: ..." for a program without loops or a
//! fabric wider than kMaxChartSize needles.
[[nodiscard]] KnitoutChart chartOf(const StitchGraph& graph, const std::string& source);

//! Chart text: the last course first, one line per course, '\n' after each. With `bodyOnly` the
//! cast-on and bind-off courses are left out.
[[nodiscard]] std::string chartText(const KnitoutChart& chart, bool bodyOnly);

//! The body of a single-layer program (the courses between its cast-on and its bind-off) as a
//! StitchChart, for the fabric builder. Throws ChartError when the program is not one layer or
//! when a body cell has no stitch ('.': shaping, holes) a StitchChart can hold.
[[nodiscard]] StitchChart knitoutStitchChart(const StitchGraph& graph, const std::string& source);

//! The yarns of the body of a single-layer program as a colour chart whose digits index the
//! carriers in the order the program brings them in (so `--colors` colours them in that order),
//! or nothing when the body is knitted by one carrier. A cell where no loop is made (M) takes the
//! colour of a yarn that knits in its course, so that it adds no yarn to the course. Throws like
//! knitoutStitchChart.
[[nodiscard]] std::optional<ColorChart> knitoutColorChart(const StitchGraph& graph,
                                                          const std::string& source);

//! A colourwork's backing on the back bed: none (a single-bed float jacquard), birdseye (the
//! colours take the back needles in turn, shifting each course) or ladder (one colour's pass knits
//! every back needle, the colours in turn course by course).
enum class Jacquard { None, Birdseye, Ladder };

//! How knitsim writes a program.
struct WriterOptions {
  int courses = 20;               //!< m: courses of the chart's body
  int wales = 20;                 //!< n: needles, f1 to fn
  std::string carrier = "3";      //!< the yarn's carrier (when `carriers` is empty)
  //! Colourwork: the colour index of each stitch, repeating like the chart (digits or a PNG's
  //! colours); nullptr or empty for one yarn. Colour k knits with carriers[k].
  const ColorChart* colorwork = nullptr;
  std::vector<std::string> carriers;  //!< per colour; empty: {carrier}
  bool bindOff = true;            //!< chain bind-off; false: drop the loops off (drop-off)
  bool hook = true;               //!< inhook/releasehook/outhook; false: in/out (no inserting hook)
  double gauge = 15;              //!< ;;Gauge:
  //! With a colour chart: a double-bed jacquard with this backing (the chart all K).
  Jacquard jacquard = Jacquard::None;
};

//! `colors` consecutive carriers from `first` ("3", 2 colours: {"3", "4"}) of the ten the
//! writer's ;;Carriers: header names. Throws InvalidParameterError("carrier") past carrier 10.
[[nodiscard]] std::vector<std::string> writerCarriers(const std::string& first, int colors);

//! A V-bed program for `chart` tiled over courses × wales: an alternating-tuck cast-on on the
//! front bed, the body (K on the front bed, P on the back bed with transfers at racking 0 before
//! each course, T tucks, M misses), and a chain bind-off at racking ±1 or a drop-off. Reading it
//! back gives the tiled chart as its body. Tucks and misses in course 0 are held by the cast-on.
//! With a colour chart, each course has one pass per colour that knits in it (first appearance
//! from wale 0), in which that colour's carrier knits its needles and floats past the others;
//! carriers come in (inhook) at their first pass and go out before the last one binds off.
//! With `jacquard`, a double-bed jacquard instead: at racking 0.25 an alternating-tuck cast-on on
//! both beds, then each course one pass per colour (colour order) that knits its colour's front
//! needles and its share of the back needles, and every back loop onto the front before the end.
//! Throws InvalidParameterError for sizes out of range, a course with no stitch, a colour without
//! a carrier, or a jacquard without a colour chart or with a stitch other than K.
void writeKnitout(std::ostream& out, const StitchChart& chart, const WriterOptions& options);

}  // namespace knitsim::knitout
