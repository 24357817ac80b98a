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
// and when it arrived on that needle (the index of its last transfer; -1: it never left it).
struct Mover {
  long cell = 0;
  std::int64_t from = 0, to = 0;
  long arrival = -1;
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
  // The loop drawn at each body cell: the knit (or split) loop the chart shows there.
  std::vector<int> cellLoop(moves.cells.size(), -1);
  for (const Loop& loop : loops) {
    const int row = loop.course - first;
    if (row < 0 || row >= rows || loop.kind == LoopKind::Tuck) continue;
    const long cell = long{row} * moves.columns + static_cast<long>(loop.needle.index - chart.firstNeedle);
    if (cellLoop[idx(cell)] < 0) cellLoop[idx(cell)] = loop.id;
  }

  bool any = false;
  for (int row = 0; row < rows; ++row) {
    std::vector<Mover> movers;
    for (int col = 0; col < moves.columns; ++col) {
      const long cell = long{row} * moves.columns + col;
      const int id = cellLoop[idx(cell)];
      if (id < 0) continue;
      const Loop& loop = loops[idx(id)];
      CellMove& m = moves.cells[idx(cell)];
      m.parentless = loop.parents.empty();
      const int c = child[idx(id)];
      // Drawn where the loop above, in the next course of the body, pulls it through.
      if (c < 0) continue;
      const Loop& above = loops[idx(c)];
      if (above.course != loop.course + 1 || above.course - first >= rows) continue;
      Mover v{cell, loop.needle.index, above.needle.index, -1};
      for (const auto& [line, t] : moved[idx(id)])
        if (line < above.line) v.arrival = t;
      m.shift = static_cast<int>(above.needle.index - loop.needle.index);
      m.stacked = above.parents.size() >= 2;
      any = any || m.shift != 0;
      movers.push_back(v);
    }
    // Runs of neighbours moved alike.
    for (int col = 0; col < moves.columns;) {
      const int shift = moves.cells[idx(long{row} * moves.columns + col)].shift;
      int end = col + 1;
      while (end < moves.columns && shift != 0 && moves.cells[idx(long{row} * moves.columns + end)].shift == shift) ++end;
      for (int k = col; k < end; ++k) {
        CellMove& m = moves.cells[idx(long{row} * moves.columns + k)];
        m.abreast = end - col;
        m.alongside = k - col;
      }
      col = end;
    }
    // Crossing groups: a moved loop and every loop whose wale lies between its own and its
    // destination, chained while their spans overlap.
    std::vector<std::pair<std::int64_t, std::int64_t>> spans;
    for (const Mover& v : movers)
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
      // loop arrived on its needle: the earliest in front.
      std::map<int, long> arrivalOfShift;
      for (const Mover& v : movers) {
        if (v.from < lo || v.from > hi) continue;
        const int shift = static_cast<int>(v.to - v.from);
        const auto [it, fresh] = arrivalOfShift.emplace(shift, v.arrival);
        if (!fresh) it->second = std::min(it->second, v.arrival);
      }
      std::vector<std::pair<long, int>> order;  // (arrival, shift)
      for (const auto& [shift, arrival] : arrivalOfShift) order.emplace_back(arrival, shift);
      std::sort(order.begin(), order.end());
      for (const Mover& v : movers) {
        if (v.from < lo || v.from > hi) continue;
        const int shift = static_cast<int>(v.to - v.from);
        CellMove& m = moves.cells[idx(v.cell)];
        m.ranks = static_cast<int>(order.size());
        m.rank = static_cast<int>(std::find_if(order.begin(), order.end(),
                                               [&](const auto& o) { return o.second == shift; }) -
                                  order.begin());
      }
    }
  }
  if (!any) return std::nullopt;
  return moves;
}

}  // namespace knitsim::knitout
