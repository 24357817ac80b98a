#pragma once
// The moved loops of a single-layer knitout program's body, from its stitch graph.

#include <optional>
#include <string>

#include "knitsim/stitch/knitout.hpp"
#include "knitsim/stitch/loop_moves.hpp"

namespace knitsim::knitout {

//! Per cell of the body (the rows and columns knitoutStitchChart gives): the needle pitches the
//! loop made there is moved by before its child (the loop pulled through it) is knitted in the
//! next course, its crossing order among the loops whose moves overlap it, and whether it has no
//! parent. Loops knitted through in a later course than the next, or by the bind-off, count as
//! staying. Nothing when no loop of the body is moved to another needle index. Throws like
//! knitoutStitchChart.
[[nodiscard]] std::optional<LoopMoves> loopMoves(const StitchGraph& graph, const std::string& source);

}  // namespace knitsim::knitout
