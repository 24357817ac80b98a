#pragma once
// The body of a knitout program whose fabric has two layers (a tube, interlock, full rib): the
// stitch graph's loops grouped into courses of one yarn each, for the two-layer geometry
// (knitsim/geometry/two_layer.hpp). docs/knitout.md ("Two-layer fabrics") describes the rules.

#include <string>

#include "knitsim/geometry/two_layer.hpp"
#include "knitsim/stitch/knitout.hpp"

namespace knitsim::knitout {

//! The courses between the cast-on (leading courses of first loops on their needles) and the
//! chain bind-off, one carriage pass each, except that a pass on one bed followed by the pass back
//! on the other bed, turning at the needle where the first ended (or the one beside it), is one
//! round of a tube (a closed course). Each loop's `held` is the courses between it and the loop
//! pulled through it (1 in interlock, where a needle knits every other course). A body with a
//! course of several passes (a double-bed jacquard: one carrier a pass) is laid out by needle:
//! every course has a cell for each needle and bed the body knits on (TwoLayerBody::jacquard).
//! Throws ChartError "SOURCE:LINE: ..." for a body it cannot lay out: no courses, a course of a
//! jacquard that does not knit every needle of the body once, or courses with different numbers
//! of loops (shaping).
[[nodiscard]] TwoLayerBody twoLayerBody(const StitchGraph& graph, const std::string& source);

}  // namespace knitsim::knitout
