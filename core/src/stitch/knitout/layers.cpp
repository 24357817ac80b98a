// The body of a two-layer knitout fabric: the loops of the stitch graph grouped into courses of
// one yarn, in the order the yarn makes them.

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/stitch/knitout_layers.hpp"

namespace knitsim::knitout {

namespace {

size_t at(long i) { return static_cast<size_t>(i); }

struct Pass {
  std::vector<int> loops;  // ids in the order made
  int course = 0;
};

bool singleBed(const StitchGraph& g, const Pass& p, Bed& bed) {
  bed = g.loops()[at(p.loops.front())].needle.bed;
  for (const int id : p.loops)
    if (g.loops()[at(id)].needle.bed != bed) return false;
  return true;
}

// The carrier's place in the order the program brings carriers in (the face yarn of a plated
// loop).
int yarnOf(const StitchGraph& g, const Loop& l) {
  if (l.carriers.empty()) return 0;
  const auto& order = g.yarnOrder();
  const auto it = std::find(order.begin(), order.end(), l.carriers.front());
  return it == order.end() ? 0 : static_cast<int>(it - order.begin());
}

// A jacquard's courses, laid out by needle: one cell per needle index and bed the body knits on,
// in needle order, front before back; the course's passes each fill the cells of their loops, and
// every cell must be filled once.
void jacquardCourses(const StitchGraph& graph, const std::string& source,
                     const std::vector<std::vector<const Pass*>>& byCourse, TwoLayerBody& body,
                     std::vector<int>& rowOf, std::int64_t& lowest) {
  const auto& loops = graph.loops();
  std::int64_t highest = std::numeric_limits<std::int64_t>::min();
  std::map<std::pair<std::int64_t, int>, int> cellOf;  // (index, back) -> cell
  for (const auto& passes : byCourse)
    for (const Pass* p : passes)
      for (const int id : p->loops) {
        const Loop& l = loops[at(id)];
        lowest = std::min(lowest, l.needle.index);
        highest = std::max(highest, l.needle.index);
        cellOf[{l.needle.index, l.needle.bed == Bed::Back ? 1 : 0}] = 0;
      }
  if (highest - lowest > kMaxWales)
    throw ChartError(source + ": no fabric: it spans more than " + std::to_string(kMaxWales) + " needles");
  std::vector<LayerLoop> layout;
  for (auto& [key, cell] : cellOf) {
    cell = static_cast<int>(layout.size());
    LayerLoop ll;
    ll.loop = -1;
    ll.yarn = -1;
    ll.type = StitchType::Miss;
    ll.back = key.second == 1;
    ll.column = static_cast<int>(key.first - lowest);
    ll.direction = 1;
    // Both beds of the index: a half column each, the front one on the left (at a positive
    // racking the back needle sits to the right of the front needle of its index).
    if (cellOf.contains({key.first, 1 - key.second})) ll.half = ll.back ? 2 : 1;
    layout.push_back(ll);
  }
  for (const auto& passes : byCourse) {
    if (passes.empty()) continue;  // a course number no pass took
    LayerCourse course;
    course.loops = layout;
    course.line = loops[at(passes.front()->loops.front())].line;
    const int row = static_cast<int>(body.courses.size());
    for (const Pass* p : passes) {
      const int yarn = yarnOf(graph, loops[at(p->loops.front())]);
      if (std::find(course.passYarns.begin(), course.passYarns.end(), yarn) == course.passYarns.end())
        course.passYarns.push_back(yarn);
      for (const int id : p->loops) {
        const Loop& l = loops[at(id)];
        LayerLoop& ll = course.loops[at(cellOf.at({l.needle.index, l.needle.bed == Bed::Back ? 1 : 0}))];
        if (ll.loop >= 0)
          throw ChartError(source + ":" + std::to_string(l.line) + ": course " + std::to_string(l.course) +
                           " knits " + (ll.back ? "b" : "f") + std::to_string(l.needle.index) +
                           " twice (the first at line " + std::to_string(loops[at(ll.loop)].line) +
                           "): the two-layer geometry draws one loop a needle in each course of a jacquard");
        ll.loop = id;
        ll.yarn = yarnOf(graph, l);
        ll.type = l.kind == LoopKind::Tuck ? StitchType::Tuck : StitchType::Knit;
        rowOf[at(id)] = row;
      }
    }
    // A needle the course does not knit holds its loop through it: the colours of one course did
    // not take turns (a pass knitted through a loop of its own course goes to the next course,
    // as when three colours take alternate back needles each pass), and the layout would not be
    // the fabric's.
    for (const LayerLoop& ll : course.loops)
      if (ll.loop < 0) {
        const std::string needle = (ll.back ? "b" : "f") + std::to_string(lowest + ll.column);
        throw ChartError(source + ":" + std::to_string(course.line) + ": course " +
                         std::to_string(loops[at(passes.front()->loops.front())].course) +
                         " does not knit " + needle +
                         ": a jacquard is drawn when each course knits every needle of the body once, "
                         "its colours taking turns (a needle knitted twice in one round of the "
                         "colours' passes splits the courses)");
      }
    body.courses.push_back(std::move(course));
  }
  body.columns = static_cast<int>(highest - lowest + 1);
}

}  // namespace

TwoLayerBody twoLayerBody(const StitchGraph& graph, const std::string& source) {
  const auto& loops = graph.loops();
  if (loops.empty()) throw ChartError(source + ": no fabric: the program makes no loops");

  // Cast-on and chain bind-off courses, as the chart of a single-layer program finds them.
  const int courses = graph.courses();
  std::vector<char> allCastOn(at(courses), 1), allBindOff(at(courses), 1);
  std::map<int, int> passSize;
  for (const Loop& l : loops) ++passSize[l.pass];
  for (const Loop& l : loops) {
    if (!l.castOn) allCastOn[at(l.course)] = 0;
    const bool bindOff = l.kind == LoopKind::Knit && passSize[l.pass] == 1 && l.parents.size() >= 2 &&
                         std::any_of(l.parents.begin(), l.parents.end(),
                                     [&](int p) { return loops[at(p)].shifted; });
    if (!bindOff) allBindOff[at(l.course)] = 0;
  }
  TwoLayerBody body;
  body.source = source;
  body.graphLoops = static_cast<long>(loops.size());
  body.twoLayerLine = graph.twoLayerLine();
  while (body.castOnCourses < courses && allCastOn[at(body.castOnCourses)]) ++body.castOnCourses;
  while (body.bindOffCourses < courses - body.castOnCourses &&
         allBindOff[at(courses - 1 - body.bindOffCourses)])
    ++body.bindOffCourses;
  const int first = body.castOnCourses, end = courses - body.bindOffCourses;
  if (first >= end)
    throw ChartError(source + ": no fabric: the program knits no courses past its cast-on");

  // The body's passes, by course. Several passes in one course (the carriers of a jacquard taking
  // turns) make a jacquard body, laid out by needle below.
  std::map<int, Pass> passes;  // by pass number
  for (const Loop& l : loops)
    if (l.course >= first && l.course < end) {
      Pass& p = passes[l.pass];
      p.loops.push_back(l.id);
      p.course = l.course;
    }
  std::vector<std::vector<const Pass*>> byCourse(at(end - first));
  for (const auto& [number, p] : passes) byCourse[at(p.course - first)].push_back(&p);
  body.jacquard = std::any_of(byCourse.begin(), byCourse.end(),
                              [](const std::vector<const Pass*>& c) { return c.size() > 1; });

  std::vector<int> rowOf(loops.size(), -1);
  std::int64_t lowest = std::numeric_limits<std::int64_t>::max();
  if (body.jacquard) {
    jacquardCourses(graph, source, byCourse, body, rowOf, lowest);
  } else {
    // Courses of the geometry: one pass, or a tube's round of two.
    for (int c = first; c < end;) {
      const Pass* p = byCourse[at(c - first)].empty() ? nullptr : byCourse[at(c - first)].front();
      if (p == nullptr) {
        ++c;  // a course number no pass took (the rules of courses can skip one)
        continue;
      }
      LayerCourse course;
      course.line = loops[at(p->loops.front())].line;
      std::vector<int> ids = p->loops;
      const Pass* q = c + 1 < end && !byCourse[at(c + 1 - first)].empty()
                          ? byCourse[at(c + 1 - first)].front()
                          : nullptr;
      Bed bp{}, bq{};
      if (q != nullptr && singleBed(graph, *p, bp) && singleBed(graph, *q, bq) && bp != bq) {
        const Loop& last = loops[at(p->loops.back())];
        const Loop& next = loops[at(q->loops.front())];
        // The back pass begins where the front pass ended (or beside it, in a tube on alternate
        // needles of the two beds).
        const std::int64_t turn = next.needle.index - last.needle.index;
        if (last.carriers == next.carriers && last.direction != next.direction && turn >= -1 && turn <= 1) {
          ids.insert(ids.end(), q->loops.begin(), q->loops.end());
          course.closed = true;
        }
      }
      c += course.closed ? 2 : 1;
      const int row = static_cast<int>(body.courses.size());
      for (const int id : ids) {
        const Loop& l = loops[at(id)];
        rowOf[at(id)] = row;
        lowest = std::min(lowest, l.needle.index);
        LayerLoop ll;
        ll.loop = id;
        ll.back = l.needle.bed == Bed::Back;
        ll.direction = static_cast<int>(l.direction);
        ll.type = l.kind == LoopKind::Tuck ? StitchType::Tuck : StitchType::Knit;
        ll.yarn = yarnOf(graph, l);
        course.loops.push_back(ll);
      }
      body.courses.push_back(std::move(course));
    }
  }
  if (body.courses.size() > static_cast<size_t>(kMaxCourses))
    throw ChartError(source + ": no fabric: " + std::to_string(body.courses.size()) +
                     " courses; a fabric has at most " + std::to_string(kMaxCourses));

  // The loop pulled through each loop on its needle index: how long the needle held it.
  std::vector<int> child(loops.size(), -1);
  for (const Loop& l : loops)
    for (const int p : l.parents)
      if (loops[at(p)].needle.index == l.needle.index && child[at(p)] < 0) child[at(p)] = l.id;

  std::int64_t highest = lowest;
  for (LayerCourse& course : body.courses) {
    // An open course that knits both beds of one needle index (full rib) gives each loop half the
    // column, in the order made; a tube's round has both beds of every index, one per layer.
    std::map<std::int64_t, int> onIndex;
    if (!course.closed)
        for (const LayerLoop& ll : course.loops) ++onIndex[loops[at(ll.loop)].needle.index];
    std::map<std::int64_t, int> seen;
    for (LayerLoop& ll : course.loops) {
      if (body.jacquard) {
        // Laid out by jacquardCourses; its loops' held courses as any loop's.
        if (ll.loop >= 0) {
          const int c = child[at(ll.loop)];
          const int childRow = c >= 0 ? rowOf[at(c)] : -1;
          ll.held = childRow > rowOf[at(ll.loop)] ? childRow - rowOf[at(ll.loop)] - 1 : 0;
        }
        continue;
      }
      const Loop& l = loops[at(ll.loop)];
      const std::int64_t column = l.needle.index - lowest;
      highest = std::max(highest, l.needle.index);
      if (column > kMaxWales)
        throw ChartError(source + ":" + std::to_string(l.line) + ": no fabric: it spans more than " +
                         std::to_string(kMaxWales) + " needles");
      ll.column = static_cast<int>(column);
      if (!course.closed && onIndex[l.needle.index] > 1) ll.half = std::min(2, ++seen[l.needle.index]);
      const int c = child[at(ll.loop)];
      const int childRow = c >= 0 ? rowOf[at(c)] : -1;
      const int row = rowOf[at(ll.loop)];
      ll.held = childRow > row ? childRow - row - 1 : 0;
    }
  }
  if (!body.jacquard) body.columns = static_cast<int>(highest - lowest + 1);

  const size_t cells = body.courses.front().loops.size();
  for (size_t i = 1; i < body.courses.size(); ++i)
    if (body.courses[i].loops.size() != cells)
      throw ChartError(source + ":" + std::to_string(body.courses[i].line) + ": course " +
                       std::to_string(i) + " of the body makes " +
                       std::to_string(body.courses[i].loops.size()) + " loops, course 0 " +
                       std::to_string(cells) +
                       ": the two-layer geometry draws courses of equal length (no shaping)");
  if (cells > static_cast<size_t>(kMaxWales))
    throw ChartError(source + ": no fabric: " + std::to_string(cells) + " loops a course; at most " +
                     std::to_string(kMaxWales));
  return body;
}

}  // namespace knitsim::knitout
