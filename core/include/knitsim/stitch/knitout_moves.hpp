#pragma once
// The moved loops of a single-layer knitout program's body, from its stitch graph.

#include <optional>
#include <string>

#include "knitsim/stitch/knitout.hpp"
#include "knitsim/stitch/loop_moves.hpp"

namespace knitsim::knitout {

//! Per cell of the body (the rows and columns knitoutStitchChart gives): the needle pitches the
//! loop made there (a knit, purl or tuck) is moved by before its child (the loop pulled through
//! it) is knitted, its crossing order among the loops whose moves overlap it, and whether it has
//! no parent. A loop held under tucks or misses until its child is made counts those courses
//! (CellMove::held) and moves with the tucks; one knitted through by the bind-off, or moved and
//! knitted through on another needle while the chart shows its own needle knitting, counts as
//! staying. Nothing when no loop of the body is moved to another needle index. Throws like
//! knitoutStitchChart.
[[nodiscard]] std::optional<LoopMoves> loopMoves(const StitchGraph& graph, const std::string& source);

}  // namespace knitsim::knitout
