// The moved loops of a single-layer knitout body: where each loop's head goes before the loop above
// pulls through it, and the order the transfers leave crossing and stacked loops in.

#include <algorithm>
#include <map>

#include "knitsim/errors.hpp"
#include "knitsim/stitch/knitout_chart.hpp"
#include "knitsim/stitch/knitout_moves.hpp"

namespace knitsim::knitout {

namespace {

size_t idx(long i) { return static_cast<size_t>(i); }

// A loop of one body course whose move takes part in a crossing: its wale, where its head goes,
// and when it arrived on that needle, in half transfers: 2·t + 1 after its last transfer t; a loop
// that never left its needle 2·n, made after the program's first n transfers (a tuck made on a
// stack after a loop was moved onto it lies behind that loop).
struct Mover {
  long cell = 0;
  std::int64_t from = 0, to = 0;
  long arrival = 0;
  bool tuck = false;
};

}  // namespace

std::optional<LoopMoves> loopMoves(const StitchGraph& graph, const std::string& source) {
  const StitchChart body = knitoutStitchChart(graph, source);  // the body's checks and size
  const KnitoutChart chart = chartOf(graph, source);
  const int first = chart.castOnRows;
  const int rows = body.rows();
  const auto& loops = graph.loops();

  // The first loop pulled through each loop.
  std::vector<int> child(loops.size(), -1);
  for (const Loop& loop : loops)
    for (const int p : loop.parents)
      if (child[idx(p)] < 0) child[idx(p)] = loop.id;
  // Each loop's transfers, in program order: (line, index of the transfer).
  std::vector<std::vector<std::pair<long, long>>> moved(loops.size());
  for (size_t t = 0; t < graph.transfers().size(); ++t)
    for (const int id : graph.transfers()[t].loops)
      moved[idx(id)].emplace_back(graph.transfers()[t].line, static_cast<long>(t));

  LoopMoves moves;
  moves.rows = rows;
  moves.columns = body.columns();
  moves.cells.assign(idx(rows) * idx(moves.columns), CellMove{});
  // The loop drawn at each body cell: the knit (or split) loop the chart shows there, else the
  // tuck of a T cell.
  std::vector<int> cellLoop(moves.cells.size(), -1);
  for (const bool tucks : {false, true})
    for (const Loop& loop : loops) {
      const int row = loop.course - first;
      if (row < 0 || row >= rows || (loop.kind == LoopKind::Tuck) != tucks) continue;
      const long cell = long{row} * moves.columns + static_cast<long>(loop.needle.index - chart.firstNeedle);
      if (cellLoop[idx(cell)] < 0) cellLoop[idx(cell)] = loop.id;
    }

  // The loops whose child (the first loop pulled through them) is made in each row: they take
  // their moves together, after the row before (a loop held under tucks or misses moves with them).
  std::vector<std::vector<Mover>> movers(idx(rows));
  bool any = false;
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < moves.columns; ++col) {
      const long cell = long{row} * moves.columns + col;
      const int id = cellLoop[idx(cell)];
      if (id < 0) continue;
      const Loop& loop = loops[idx(id)];
      CellMove& m = moves.cells[idx(cell)];
      m.parentless = loop.parents.empty() && loop.kind != LoopKind::Tuck;
      const int c = child[idx(id)];
      // Drawn where the loop above, in a later course of the body, pulls it through.
      if (c < 0) continue;
      const Loop& above = loops[idx(c)];
      const int childRow = above.course - first;
      if (childRow <= row || childRow >= rows) continue;
      // Held up to the child's course: the chart shows the needle tucking or missing in between,
      // and the loop moves after them. Else, when the child's needle tucks or misses in between,
      // the loop went there first and was held on it (its own needle, knitted meanwhile, could
      // not have held it); any other loop knitted through later is drawn as staying.
      const auto holds = [&](long column) {
        bool all = true;
        for (int r = row + 1; r < childRow; ++r) {
          const StitchType t = body.at(r, column);
          all = all && (t == StitchType::Tuck || t == StitchType::Miss);
        }
        return all;
      };
      const long destination = static_cast<long>(above.needle.index - chart.firstNeedle);
      const bool heldHere = holds(col);
      const bool heldThere = !heldHere && destination != col && destination >= 0 &&
                             destination < moves.columns && holds(destination);
      if (!heldHere && !heldThere) continue;
      Mover v{cell, loop.needle.index, above.needle.index, 0, loop.kind == LoopKind::Tuck};
      const auto& transfers = graph.transfers();
      v.arrival = 2 * static_cast<long>(std::partition_point(transfers.begin(), transfers.end(),
                                                             [&](const auto& x) { return x.line < loop.line; }) -
                                        transfers.begin());
      for (const auto& [line, t] : moved[idx(id)])
        if (line < above.line) v.arrival = 2 * t + 1;
      m.shift = static_cast<int>(above.needle.index - loop.needle.index);
      // Held there, it leans in its own course, and the geometry makes it as tall as the loops
      // its new needle holds (coursePaths, core/src/geometry/stitch_geometry.cpp).
      m.held = heldHere ? childRow - row - 1 : 0;
      m.stacked = above.parents.size() >= 2;
      any = any || m.shift != 0;
      movers[idx(childRow - 1)].push_back(v);
    }

  for (int row = 0; row < rows; ++row) {
    const std::vector<Mover>& group = movers[idx(row)];
    // Runs of neighbours moved alike (by needle: a tuck and the loop held under it are one).
    std::vector<int> shiftAt(idx(moves.columns), 0);
    for (const Mover& v : group) shiftAt[idx(v.cell % moves.columns)] = static_cast<int>(v.to - v.from);
    for (int col = 0; col < moves.columns;) {
      const int shift = shiftAt[idx(col)];
      int end = col + 1;
      while (end < moves.columns && shift != 0 && shiftAt[idx(end)] == shift) ++end;
      for (const Mover& v : group) {
        const long k = v.cell % moves.columns;
        if (k < col || k >= end) continue;
        CellMove& m = moves.cells[idx(v.cell)];
        m.abreast = end - col;
        m.alongside = static_cast<int>(k) - col;
      }
      col = end;
    }
    // Crossing groups: a moved loop and every loop whose wale lies between its own and its
    // destination, chained while their spans overlap.
    std::vector<std::pair<std::int64_t, std::int64_t>> spans;
    for (const Mover& v : group)
      if (v.from != v.to) spans.emplace_back(std::min(v.from, v.to), std::max(v.from, v.to));
    std::sort(spans.begin(), spans.end());
    std::vector<std::pair<std::int64_t, std::int64_t>> groups;
    for (const auto& s : spans) {
      if (!groups.empty() && s.first <= groups.back().second)
        groups.back().second = std::max(groups.back().second, s.second);
      else
        groups.push_back(s);
    }
    for (const auto& [lo, hi] : groups) {
      // Loops that move alike (one shift) lie together; the shifts are ordered by when their first
      // loop arrived on its needle: the earliest in front. In a stack a tuck takes the place
      // behind the loop held with it and leaves the next one empty: it hangs a loop's thickness
      // behind that loop (up to 2·d), and the loops that came later lie behind both.
      std::map<int, long> arrivalOfShift;
      std::map<int, bool> stackedTuckOfShift;
      for (const Mover& v : group) {
        if (v.from < lo || v.from > hi) continue;
        const int shift = static_cast<int>(v.to - v.from);
        const auto [it, fresh] = arrivalOfShift.emplace(shift, v.arrival);
        if (!fresh) it->second = std::min(it->second, v.arrival);
        stackedTuckOfShift[shift] = stackedTuckOfShift[shift] || (v.tuck && moves.cells[idx(v.cell)].stacked);
      }
      std::vector<std::pair<long, int>> order;  // (arrival, shift)
      for (const auto& [shift, arrival] : arrivalOfShift) order.emplace_back(arrival, shift);
      std::sort(order.begin(), order.end());
      std::map<int, int> placeOfShift;
      int places = 0;
      for (const auto& [arrival, shift] : order) {
        placeOfShift[shift] = places;
        places += stackedTuckOfShift[shift] ? 3 : 1;
      }
      for (const Mover& v : group) {
        if (v.from < lo || v.from > hi) continue;
        const int shift = static_cast<int>(v.to - v.from);
        CellMove& m = moves.cells[idx(v.cell)];
        m.ranks = places;
        m.rank = placeOfShift[shift] + (v.tuck && m.stacked && stackedTuckOfShift[shift] ? 1 : 0);
      }
    }
  }
  if (!any) return std::nullopt;
  return moves;
}

}  // namespace knitsim::knitout
