#pragma once
// Loops a knitting-machine program moves to another needle before they are knitted through
// (decreases, lace eyelets, cables): where each loop's head ends up and in which order the moved
// loops lie where they cross or stack. The stitch stage finds this in the stitch graph
// (knitout::loopMoves, knitsim/stitch/knitout_moves.hpp); the geometry stage draws a moved loop
// with its legs on its own needle's sinkers and its head on the destination needle
// (knitsim/geometry/stitch_geometry.hpp). docs/knitout.md says what is approximate.

#include <cstddef>
#include <vector>

namespace knitsim {

//! What happens to the loop made at one cell (a knit, purl or tuck) before the loop above pulls
//! through it.
struct CellMove {
  //! Needle pitches from the wale the loop was made on to the wale of the needle it is knitted
  //! through on (+ to higher wales); 0 for a loop that stays.
  int shift = 0;
  //! Its place in the crossing order of the loops whose moves overlap it (a cable's two groups, a
  //! decrease's stack): 0 in front (+z on the technical face of a knit), larger further back.
  //! Loops that arrive on their final needle first lie in front (docs/knitout.md). In a stack a
  //! tuck has the place behind the loop held with it.
  int rank = 0;
  //! How many places that crossing order has (1: the loop crosses nothing).
  int ranks = 1;
  //! Loops of one course moved alike side by side (a cable's pair): how many, and this one's place
  //! among them from the left (0 for a loop that stays).
  int abreast = 1;
  int alongside = 0;
  //! Its destination needle holds other loops too (a decrease): the loop above pulls through all.
  bool stacked = false;
  //! The loop has no parent: it was made on a needle emptied by a transfer (an eyelet's loop).
  //! A tuck, which is never pulled through a loop, is not parentless.
  bool parentless = false;
  //! Courses its needle holds it before the loop above pulls it through (the tucks or misses
  //! above it in the chart): its move, if any, comes after them, so for the course right above it
  //! the loop is still on its own needle. A tuck moved with the loop held under it has the same
  //! shift as that loop.
  int held = 0;

  friend bool operator==(const CellMove&, const CellMove&) = default;
};

//! Moves of one body, rows × columns cells in chart order (row 0 = course 0 of the body).
struct LoopMoves {
  int rows = 0;
  int columns = 0;
  std::vector<CellMove> cells;

  [[nodiscard]] const CellMove& at(long row, long column) const {
    const long r = ((row % rows) + rows) % rows, c = ((column % columns) + columns) % columns;
    return cells[static_cast<std::size_t>(r) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(c)];
  }
  //! True when some loop's head is moved (else the geometry is that of the chart alone).
  [[nodiscard]] bool any() const noexcept {
    for (const CellMove& m : cells)
      if (m.shift != 0) return true;
    return false;
  }
};

}  // namespace knitsim
