// The V-bed machine that replays a knitout program one operation at a time ("as if the stitches
// and rackings were performed one at a time in the order written") and records the stitch graph.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/stitch/knitout.hpp"

namespace knitsim::knitout {

namespace {

bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Needle slots strictly between two bed positions.
int needlesBetween(double a, double b) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double n = std::ceil(hi) - std::floor(lo) - 1;
  return n <= 0 ? 0 : static_cast<int>(std::min(n, 2e9));
}

}  // namespace

std::string_view toString(LoopKind kind) noexcept {
  switch (kind) {
    case LoopKind::Knit: return "knit";
    case LoopKind::Tuck: return "tuck";
    case LoopKind::Split: return "split";
  }
  return "?";
}

std::vector<int> StitchGraph::tucks() const {
  std::vector<int> out;
  for (const Loop& l : loops_)
    if (l.kind == LoopKind::Tuck) out.push_back(l.id);
  return out;
}

Machine::Machine(ReadOptions options) : options_(options) {}

void Machine::warn(long line, std::string message) {
  if (graph_.warnings_.size() < kMaxWarnings)
    graph_.warnings_.push_back({line, std::move(message)});
  else
    ++warningsLeftOut_;
}

std::vector<int> Machine::stack(const Needle& needle) const {
  const auto it = needles_.find(key(needle));
  return it == needles_.end() ? std::vector<int>{} : it->second.loops;
}

std::optional<std::pair<Needle, Direction>> Machine::carrierPosition(int carrier) const {
  if (carrier < 0 || static_cast<std::size_t>(carrier) >= carriers_.size()) return std::nullopt;
  const CarrierState& c = carriers_[static_cast<std::size_t>(carrier)];
  if (!c.inAction || !c.hasPosition) return std::nullopt;
  return std::make_pair(c.position, c.side);
}

bool Machine::carrierInAction(int carrier) const {
  return carrier >= 0 && static_cast<std::size_t>(carrier) < carriers_.size() &&
         carriers_[static_cast<std::size_t>(carrier)].inAction;
}

void Machine::ensureCarriers(std::size_t count) {
  if (carriers_.size() < count) carriers_.resize(count);
}

void Machine::useCarriers(const Operation& op, Reader& reader) {
  for (const int c : op.carriers) {
    CarrierState& s = carriers_[static_cast<std::size_t>(c)];
    if (!s.inAction) {
      warn(op.line, "carrier " + reader.headers().carriers[static_cast<std::size_t>(c)] +
                        " used before in or inhook");
      s.inAction = true;
      s.inLine = op.line;
      s.lastLoop = -1;
      s.hasPosition = false;
    }
    s.pending = false;
    if (!s.used) {
      s.used = true;
      graph_.yarnOrder_.push_back(c);
    }
    if (contains(hook_, c)) hookStitched_ = true;
  }
}

// The specification's implicit kickback: a carrier whose yarn runs from its logical position to a
// physical position beyond it is moved back before an operation in that stretch.
void Machine::kickbacks(const Operation& op, const Needle& at) {
  const double p = bedPosition(at, racking_);
  for (std::size_t c = 0; c < carriers_.size(); ++c) {
    CarrierState& s = carriers_[c];
    if (!s.inAction || !s.hasPosition || !s.overshoot || contains(op.carriers, static_cast<int>(c)))
      continue;
    const double lp = bedPosition(s.position, racking_);
    if ((s.side == Direction::Plus && p > lp) || (s.side == Direction::Minus && p < lp)) {
      graph_.kickbacks_.push_back({op.line, static_cast<int>(c), s.position, s.side});
      s.overshoot = false;
    }
  }
}

// The "set" rule: after knit, tuck, split or miss the carriers sit beside N, on the side of D.
void Machine::setCarriers(const Operation& op, const Needle& at) {
  for (const int c : op.carriers) {
    CarrierState& s = carriers_[static_cast<std::size_t>(c)];
    s.hasPosition = true;
    s.position = at;
    s.side = op.direction;
    s.overshoot = true;
  }
}

// The "motion" rule: carriers parked beside a needle whose loops move follow them.
void Machine::moveCarriers(const Operation& op, const Needle& from, const Needle& to) {
  for (std::size_t c = 0; c < carriers_.size(); ++c) {
    CarrierState& s = carriers_[c];
    if (s.inAction && s.hasPosition && s.position == from && !contains(op.carriers, static_cast<int>(c)))
      s.position = to;
  }
}

void Machine::endPass() {
  if (!passLoops_.empty()) {
    for (const int id : passLoops_) graph_.loops_[static_cast<std::size_t>(id)].course = passCourse_;
    for (const int c : passCarriers_) {
      CarrierState& s = carriers_[static_cast<std::size_t>(c)];
      s.hasPass = true;
      s.passCourse = passCourse_;
      s.passDirection = passDirection_;
    }
    graph_.courses_ = std::max(graph_.courses_, passCourse_ + 1);
    lastPassCourse_ = passCourse_;
    lastPassCarriers_ = passCarriers_;
    ++passCount_;
  }
  passLoops_.clear();
  passCarriers_.clear();
  passCourse_ = 0;
}

void Machine::flushDrops() {
  if (dropCount_ == 0) return;
  warn(dropFirstLine_,
       (dropFirstLine_ == dropLastLine_ ? "line " + std::to_string(dropFirstLine_)
                                        : "lines " + std::to_string(dropFirstLine_) + "-" +
                                              std::to_string(dropLastLine_)) +
           ": " + std::to_string(dropCount_) + (dropCount_ == 1 ? " loop" : " loops") +
           " dropped that " + (dropCount_ == 1 ? "is" : "are") +
           " not bound off (a drop-off: the stitches below can unravel into a ladder)");
  dropCount_ = 0;
}

int Machine::formLoop(const Operation& op, LoopKind kind, Reader& reader) {
  const Needle& n = op.needle;
  useCarriers(op, reader);
  kickbacks(op, n);
  if (kind == LoopKind::Split) kickbacks(op, op.needle2);
  if (n.slider)
    warn(op.line, std::string(toString(op.opcode)) + " on slider " + toString(n) +
                      ": sliders hold loops but do not knit");

  const double pos = bedPosition(n, racking_);
  NeedleState& ns = state(n);
  // A pass is one carriage stroke: the same carriers, one direction, needles in order.
  bool samePass = !passLoops_.empty() && passCarriers_ == op.carriers &&
                  passDirection_ == op.direction &&
                  ((pos - passLastPosition_) * static_cast<int>(op.direction) > 0 ||
                   (pos == passLastPosition_ && !(passLastNeedle_ == n)));
  for (const int id : ns.loops)
    if (graph_.loops_[static_cast<std::size_t>(id)].course < 0) samePass = false;
  if (!samePass) {
    endPass();
    // A yarn's courses follow one another: a pass back the other way starts the next course.
    for (const int c : op.carriers) {
      const CarrierState& s = carriers_[static_cast<std::size_t>(c)];
      if (s.hasPass)
        passCourse_ = std::max(passCourse_, s.passCourse + (s.passDirection != op.direction ? 1 : 0));
    }
    // Yarns that take turns in one course (colourwork: each colour's pass knits its own needles)
    // share it: a pass of other yarns never goes below the course before it, even where all its
    // needles held their loops through that course or it is the first pass of a new carrier.
    if (passCount_ > 0 && lastPassCarriers_ != op.carriers)
      passCourse_ = std::max(passCourse_, lastPassCourse_);
  }
  // endPass gives the loops of the finished pass their course, so ns.loops' courses are known.
  int candidate = 0;
  for (const int id : ns.loops)
    candidate = std::max(candidate, graph_.loops_[static_cast<std::size_t>(id)].course + 1);

  if (kind != LoopKind::Tuck && ns.loops.empty() && ns.everHeld) {
    if (ns.emptiedByDrop)
      warn(op.line, "knit on " + toString(n) + ", whose loops were dropped at line " +
                        std::to_string(ns.emptiedLine) +
                        ": the wale below is a ladder (loops dropped that were not bound off)");
    else
      warn(op.line, "knit on empty needle " + toString(n) + " outside a cast-on (emptied by the "
                    "transfer at line " + std::to_string(ns.emptiedLine) +
                        "): a yarn-over eyelet, or a missing loop");
  }

  if (!n.slider && graph_.twoLayerLine_ == 0) {
    const Needle opposite{n.bed == Bed::Front ? Bed::Back : Bed::Front, false, n.index};
    const auto it = needles_.find(key(opposite));
    if (it != needles_.end() && !it->second.loops.empty()) {
      graph_.twoLayerLine_ = op.line;
      graph_.twoLayerReason_ =
          std::string(toString(op.opcode)) + " on " + toString(n) + " while " + toString(opposite) +
          " holds loops (made at line " +
          std::to_string(graph_.loops_[static_cast<std::size_t>(it->second.loops.back())].line) +
          "): the fabric has two layers (a tube, double jersey, interlock or full rib)";
    }
  }

  Loop loop;
  loop.id = static_cast<int>(graph_.loops_.size());
  loop.kind = kind;
  loop.carriers = op.carriers;
  loop.needle = n;
  loop.position = pos;
  loop.line = op.line;
  loop.stitch = stitch_;
  loop.castOn = !ns.everHeld;
  loop.pass = passCount_;
  loop.direction = op.direction;
  if (kind == LoopKind::Tuck) {
    ns.loops.push_back(loop.id);
  } else {
    loop.parents = std::move(ns.loops);
    ns.loops.assign(1, loop.id);
  }
  ns.everHeld = true;
  if (graph_.loops_.empty()) {
    graph_.lowestNeedle_ = graph_.highestNeedle_ = n.index;
  } else {
    graph_.lowestNeedle_ = std::min(graph_.lowestNeedle_, n.index);
    graph_.highestNeedle_ = std::max(graph_.highestNeedle_, n.index);
  }
  const int id = loop.id;
  const std::vector<int> parents = loop.parents;
  graph_.loops_.push_back(std::move(loop));

  if (kind == LoopKind::Split && !parents.empty()) {
    // The old loops go to N2; the new loop stays on N.
    NeedleState& to = state(op.needle2);
    Transfer t{op.line, n, op.needle2, racking_, parents,
               bedPosition(n, racking_) == bedPosition(op.needle2, racking_)};
    for (const int p : parents) {
      to.loops.push_back(p);
      if (op.needle2.index != n.index) {
        graph_.loops_[static_cast<std::size_t>(p)].shifted = true;
        graph_.loops_[static_cast<std::size_t>(p)].heldUntil = passCourse_;
      }
    }
    to.everHeld = true;
    graph_.transfers_.push_back(std::move(t));
  }
  if (kind == LoopKind::Split) moveCarriers(op, n, op.needle2);

  for (const int c : op.carriers) {
    CarrierState& s = carriers_[static_cast<std::size_t>(c)];
    if (s.lastLoop >= 0) {
      const Loop& from = graph_.loops_[static_cast<std::size_t>(s.lastLoop)];
      Float f{c, s.lastLoop, id, from.position, pos, needlesBetween(from.position, pos), op.line};
      if (f.needlesPassed > options_.maxFloat)
        warn(op.line, "float of carrier " + reader.headers().carriers[static_cast<std::size_t>(c)] +
                          " passes " + std::to_string(f.needlesPassed) + " needles from " +
                          toString(from.needle) + " (line " + std::to_string(from.line) + ") to " +
                          toString(n) + " (more than --max-float " +
                          std::to_string(options_.maxFloat) + ")");
      graph_.floats_.push_back(f);
    }
    s.lastLoop = id;
  }
  setCarriers(op, n);

  passLoops_.push_back(id);
  passCarriers_ = op.carriers;
  passDirection_ = op.direction;
  passLastPosition_ = pos;
  passLastNeedle_ = n;
  passCourse_ = std::max(passCourse_, candidate);
  return id;
}

void Machine::transfer(const Operation& op, const Needle& from, const Needle& to, Reader& reader) {
  (void)reader;
  kickbacks(op, from);
  kickbacks(op, to);
  endPass();
  const bool aligned = bedPosition(from, racking_) == bedPosition(to, racking_);
  if (!aligned) {
    std::ostringstream r;
    r << racking_;
    warn(op.line, std::string(toString(op.opcode)) + " " + toString(from) + " " + toString(to) +
                      " at racking " + r.str() + ": the needles are not aligned (" +
                      toString(from.bed == Bed::Back ? from : to) + " sits opposite f" +
                      std::to_string(static_cast<long long>(
                          std::floor(bedPosition(from.bed == Bed::Back ? from : to, racking_)))) +
                      (std::floor(racking_) != racking_ ? "+" : "") + ")");
  }
  NeedleState& src = state(from);
  if (!src.loops.empty()) {
    std::vector<int> moved = std::move(src.loops);
    src.loops.clear();
    src.emptiedLine = op.line;
    src.emptiedByDrop = false;
    NeedleState& dst = state(to);
    for (const int id : moved) {
      dst.loops.push_back(id);
      if (to.index != from.index) {
        graph_.loops_[static_cast<std::size_t>(id)].shifted = true;
        graph_.loops_[static_cast<std::size_t>(id)].heldUntil = graph_.courses_;
      }
    }
    dst.everHeld = true;
    graph_.transfers_.push_back({op.line, from, to, racking_, std::move(moved), aligned});
  }
  moveCarriers(op, from, to);
}

void Machine::drop(const Operation& op, Reader& reader) {
  (void)reader;
  kickbacks(op, op.needle);
  endPass();
  NeedleState& ns = state(op.needle);
  if (ns.loops.empty()) return;
  for (const int id : ns.loops) {
    Loop& l = graph_.loops_[static_cast<std::size_t>(id)];
    l.dropped = true;
    l.heldUntil = graph_.courses_;
    // The last loop of a chain bind-off holds a loop moved from its neighbour: it is the end of
    // the bind-off, not a drop-off.
    const bool boundOff = std::any_of(l.parents.begin(), l.parents.end(), [&](int p) {
      return graph_.loops_[static_cast<std::size_t>(p)].shifted;
    });
    if (!l.parents.empty() && !boundOff) {
      if (dropCount_ == 0) dropFirstLine_ = op.line;
      dropLastLine_ = op.line;
      ++dropCount_;
    }
  }
  graph_.drops_.push_back({op.line, op.needle, std::move(ns.loops)});
  ns.loops.clear();
  ns.emptiedLine = op.line;
  ns.emptiedByDrop = true;
}

void Machine::apply(const Operation& op, Reader& reader) {
  ++graph_.operations_;
  ensureCarriers(reader.headers().carriers.size());
  const bool isDrop = op.opcode == Opcode::Drop || (op.opcode == Opcode::Knit && op.carriers.empty());
  if (!isDrop) flushDrops();
  const auto name = [&](int c) -> const std::string& {
    return reader.headers().carriers[static_cast<std::size_t>(c)];
  };
  const auto names = [&](const std::vector<int>& cs) {
    std::string s;
    for (const int c : cs) s += (s.empty() ? "" : " ") + name(c);
    return s;
  };
  const auto checkBeds = [&](const Needle& a, const Needle& b) {
    if (a.bed == b.bed)
      reader.fail(std::string(toString(op.opcode)) + " " + toString(a) + " " + toString(b) +
                  " within one bed: " + std::string(toString(op.opcode)) +
                  " moves loops between the front and back beds");
  };

  switch (op.opcode) {
    case Opcode::In:
    case Opcode::Inhook:
      endPass();
      for (const int c : op.carriers) {
        CarrierState& s = carriers_[static_cast<std::size_t>(c)];
        if (s.inAction) warn(op.line, "carrier " + name(c) + " is already in");
        s.inAction = true;
        s.pending = true;
        s.inLine = op.line;
        s.lastLoop = -1;
        s.hasPosition = false;
        if (!s.used) {
          s.used = true;
          graph_.yarnOrder_.push_back(c);
        }
      }
      if (op.opcode == Opcode::Inhook) {
        if (!hook_.empty())
          warn(op.line, "inhook while the hook still holds " + names(hook_) + " (inhook at line " +
                            std::to_string(hookLine_) + ", never released)");
        hook_ = op.carriers;
        hookLine_ = op.line;
        hookStitched_ = false;
      }
      break;
    case Opcode::Releasehook: {
      if (hook_.empty()) reader.fail("releasehook " + names(op.carriers) + " without inhook");
      std::vector<int> a = hook_, b = op.carriers;
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (a != b)
        reader.fail("releasehook " + names(op.carriers) + " but the hook holds " + names(hook_) +
                    " (inhook at line " + std::to_string(hookLine_) + ")");
      if (!hookStitched_)
        warn(op.line, "releasehook before any stitch with " + names(hook_) + " (inhook at line " +
                          std::to_string(hookLine_) + ")");
      hook_.clear();
      break;
    }
    case Opcode::Out:
    case Opcode::Outhook:
      endPass();
      for (const int c : op.carriers) {
        CarrierState& s = carriers_[static_cast<std::size_t>(c)];
        if (!s.inAction) warn(op.line, std::string(toString(op.opcode)) + " of carrier " + name(c) +
                                           ", which is not in");
        else if (s.pending)
          warn(op.line, "carrier " + name(c) + " taken out without a stitch since line " +
                            std::to_string(s.inLine));
        if (contains(hook_, c)) {
          warn(op.line, std::string(toString(op.opcode)) + " of carrier " + name(c) +
                            " while the hook still holds it (inhook at line " +
                            std::to_string(hookLine_) + ", never released)");
          hook_.erase(std::remove(hook_.begin(), hook_.end(), c), hook_.end());
        }
        s.inAction = false;
        s.pending = false;
        s.hasPosition = false;
        s.lastLoop = -1;
      }
      break;
    case Opcode::Knit:
      if (op.carriers.empty())
        drop(op, reader);
      else
        formLoop(op, LoopKind::Knit, reader);
      break;
    case Opcode::Tuck:
      if (op.carriers.empty())
        kickbacks(op, op.needle);  // a-miss: the needle moves, no yarn
      else
        formLoop(op, LoopKind::Tuck, reader);
      break;
    case Opcode::Split:
      checkBeds(op.needle, op.needle2);
      if (op.carriers.empty()) {
        transfer(op, op.needle, op.needle2, reader);
      } else {
        if (bedPosition(op.needle, racking_) != bedPosition(op.needle2, racking_))
          warn(op.line, "split " + toString(op.needle) + " " + toString(op.needle2) +
                            ": the racking does not align the needles");
        formLoop(op, LoopKind::Split, reader);
      }
      break;
    case Opcode::Miss:
      useCarriers(op, reader);
      kickbacks(op, op.needle);
      setCarriers(op, op.needle);
      break;
    case Opcode::Drop:
      drop(op, reader);
      break;
    case Opcode::Amiss:
      kickbacks(op, op.needle);
      break;
    case Opcode::Xfer:
      checkBeds(op.needle, op.needle2);
      transfer(op, op.needle, op.needle2, reader);
      break;
    case Opcode::Rack:
      endPass();
      racking_ = op.value;
      break;
    case Opcode::Stitch:
      stitch_ = op.value;
      break;
    case Opcode::Extension:
      if (op.extension == "x-stitch-number") stitch_ = op.value;
      break;
    case Opcode::Pause:
      break;
  }
}

StitchGraph Machine::finish(Reader& reader) {
  endPass();
  flushDrops();
  const auto name = [&](std::size_t c) { return reader.headers().carriers[c]; };
  if (!hook_.empty()) {
    std::string s;
    for (const int c : hook_) s += (s.empty() ? "" : " ") + name(static_cast<std::size_t>(c));
    warn(hookLine_, "the hook still holds " + s + " at the end: no releasehook after this inhook");
  }
  for (std::size_t c = 0; c < carriers_.size(); ++c) {
    const CarrierState& s = carriers_[c];
    if (s.inAction && s.pending)
      warn(s.inLine, "carrier " + name(c) + " brought in but never used");
    else if (s.inAction)
      warn(s.inLine, "carrier " + name(c) + " is never taken out (out or outhook)");
  }
  for (Loop& l : graph_.loops_) l.wale = l.needle.index - graph_.lowestNeedle_;
  if (warningsLeftOut_ > 0)
    graph_.warnings_.push_back({0, std::to_string(warningsLeftOut_) + " more warnings left out"});
  // The reader's warnings (syntax, headers) and the machine's, in line order.
  std::vector<Warning> all = reader.takeWarnings();
  all.insert(all.end(), std::make_move_iterator(graph_.warnings_.begin()),
             std::make_move_iterator(graph_.warnings_.end()));
  std::stable_sort(all.begin(), all.end(),
                   [](const Warning& a, const Warning& b) { return a.line < b.line; });
  graph_.warnings_ = std::move(all);
  graph_.headers_ = reader.headers();
  return std::move(graph_);
}

StitchGraph readKnitout(std::istream& in, const std::string& source, const ReadOptions& options) {
  Reader reader(in, source);
  Machine machine(options);
  Operation op;
  while (reader.next(op)) machine.apply(op, reader);
  if (reader.line() == 0) throw ChartError(source + ": empty file: not a knitout program");
  return machine.finish(reader);
}

StitchGraph loadKnitoutFile(const std::filesystem::path& path, const ReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ChartError(path.string() + ": is a directory, not a knitout program");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ChartError(path.string() + ": cannot open the knitout program (missing file?)");
  return readKnitout(in, path.string(), options);
}

}  // namespace knitsim::knitout
