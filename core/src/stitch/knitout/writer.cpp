// Programs that knit a chart on a V-bed machine: one carrier, or one carrier per colour of a
// colourwork (single-bed float jacquard: in each course every colour knits its own needles in a
// pass of its own, and floats past the others; or a double-bed jacquard, whose passes also knit a
// backing on the back bed).

#include <algorithm>
#include <functional>
#include <ostream>

#include "knitsim/errors.hpp"
#include "knitsim/stitch/knitout_chart.hpp"

namespace knitsim::knitout {

namespace {

constexpr int kMaxWriterCourses = 100000;
constexpr int kMachineCarriers = 10;  // ;;Carriers: 1 .. 10

struct Writer {
  std::ostream& out;

  void op(const char* name, char direction, char bed, long needle, const std::string& carrier) {
    out << name << ' ' << direction << ' ' << bed << needle << ' ' << carrier << '\n';
  }
  void xfer(char fromBed, long from, char toBed, long to) {
    out << "xfer " << fromBed << from << ' ' << toBed << to << '\n';
  }
};

bool validCarrierName(const std::string& c) {
  if (c.empty() || c.find_first_of(" \t,;") != std::string::npos) return false;
  // The header names carriers 1..10.
  if (c.size() > 2 || !std::all_of(c.begin(), c.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
    return false;
  const int k = std::stoi(c);
  return k >= 1 && k <= kMachineCarriers;
}

// A yarn carrier while the program is written.
struct CarrierState {
  std::string name;
  bool in = false;
  char lastDirection = '+';  // the direction of its last pass; the next one goes the other way

  //! Brings the carrier in before its first pass (`inOp`: "in " or "inhook "); a carrier brought
  //! in later starts from the right, as the first one did. True when it was brought in now.
  bool bringIn(std::ostream& out, const char* inOp) {
    if (in) return false;
    out << inOp << name << '\n';
    in = true;
    lastDirection = '+';
    return true;
  }
};

}  // namespace

std::vector<std::string> writerCarriers(const std::string& first, int colors) {
  if (!validCarrierName(first))
    throw InvalidParameterError("carrier", "a carrier of ;;Carriers: 1 2 3 4 5 6 7 8 9 10, got '" +
                                               first + "'");
  const int start = std::stoi(first);
  if (colors < 1 || start + colors - 1 > kMachineCarriers)
    throw InvalidParameterError(
        "carrier", std::to_string(colors) + " colours need " + std::to_string(colors) +
                       " carriers from " + first + ", past the machine's 10; start at carrier " +
                       std::to_string(std::max(1, kMachineCarriers - colors + 1)) + " or lower");
  std::vector<std::string> names;
  for (int k = 0; k < colors; ++k) names.push_back(std::to_string(start + k));
  return names;
}

namespace {

// The end of a program: the other yarns out, then a chain bind-off on the front bed by the last
// yarn (every loop is on the front bed by now) or a drop-off.
void finishProgram(std::ostream& out, Writer& w, std::vector<CarrierState>& carriers, CarrierState* last,
                   const WriterOptions& options, long n) {
  const char* outOp = options.hook ? "outhook " : "out ";
  // The other yarns leave before the last one binds off.
  for (CarrierState& c : carriers)
    if (c.in && &c != last) out << outOp << c.name << '\n';

  const std::string& carrier = last->name;
  if (options.bindOff && n >= 2) {
    // Chain bind-off from the carrier's side: move the end loop onto its neighbour (back needle
    // b at front needle b + R) and knit the two together.
    out << "; bind-off\n";
    if (last->lastDirection == '+') {
      for (long j = n; j >= 2; --j) {
        w.xfer('f', j, 'b', j);
        out << "rack -1\n";
        w.xfer('b', j, 'f', j - 1);
        out << "rack 0\n";
        w.op("knit", '-', 'f', j - 1, carrier);
      }
      out << outOp << carrier << "\ndrop f1\n";
    } else {
      for (long j = 1; j <= n - 1; ++j) {
        w.xfer('f', j, 'b', j);
        out << "rack 1\n";
        w.xfer('b', j, 'f', j + 1);
        out << "rack 0\n";
        w.op("knit", '+', 'f', j + 1, carrier);
      }
      out << outOp << carrier << "\ndrop f" << n << '\n';
    }
  } else {
    // Drop-off: the loops leave the needles as they are (secure them by hand or with waste yarn).
    out << "; drop-off\n" << outOp << carrier << '\n';
    for (long j = 1; j <= n; ++j) out << "drop f" << j << '\n';
  }
}

// A double-bed jacquard (options.jacquard): the face on the front bed, every front needle knitted
// each course by the carrier of its colour; the back bed a backing knitted by the same passes. At
// racking 0.25, so that the two beds' needles of one index interleave; an alternating-tuck cast-on
// on both beds by colour 0's carrier.
void writeJacquard(std::ostream& out, Writer& w, std::vector<CarrierState>& carriers,
                   const std::function<int(int, long)>& colorAt, const WriterOptions& options) {
  const int m = options.courses;
  const long n = options.wales;
  const int colours = static_cast<int>(carriers.size());
  const char* inOp = options.hook ? "inhook " : "in ";
  CarrierState* last = &carriers.front();
  out << inOp << last->name << "\nrack 0.25\n";
  last->in = true;
  // Leftwards the back needle of an index comes first (it sits right of the front one).
  for (long j = n; j >= 1; --j) {
    if ((n - j) % 2 == 0) w.op("tuck", '-', 'b', j, last->name);
    else w.op("tuck", '-', 'f', j, last->name);
  }
  for (long j = 1; j <= n; ++j) {
    if ((n - j) % 2 == 0) w.op("tuck", '+', 'f', j, last->name);
    else w.op("tuck", '+', 'b', j, last->name);
  }
  last->lastDirection = '+';
  if (options.hook) out << "releasehook " << last->name << '\n';
  for (int i = 0; i < m; ++i) {
    out << "; course " << i << '\n';
    for (int k = 0; k < colours; ++k) {
      // Birdseye: the colours take the back needles in turn, shifting each course; ladder
      // (striped): one colour knits every back needle, the next colour the next course.
      const auto backs = [&](long j) {
        return options.jacquard == Jacquard::Birdseye ? (j + i + k) % colours == 0 : k == i % colours;
      };
      bool any = false;
      for (long j = 1; j <= n && !any; ++j) any = colorAt(i, j - 1) == k || backs(j);
      if (!any) continue;  // nothing of this colour in the course: its carrier waits
      CarrierState& c = carriers[static_cast<std::size_t>(k)];
      const bool fresh = c.bringIn(out, inOp);
      const char direction = c.lastDirection == '+' ? '-' : '+';
      for (long s = 0; s < n; ++s) {
        const long j = direction == '+' ? s + 1 : n - s;
        const bool front = colorAt(i, j - 1) == k;
        if (direction == '+' && front) w.op("knit", direction, 'f', j, c.name);
        if (backs(j)) w.op("knit", direction, 'b', j, c.name);
        if (direction == '-' && front) w.op("knit", direction, 'f', j, c.name);
      }
      c.lastDirection = direction;
      if (fresh && options.hook) out << "releasehook " << c.name << '\n';
      last = &c;
    }
  }
  // Every back loop onto the front needle of its index for the bind-off (or the drop-off).
  out << "rack 0\n";
  for (long j = 1; j <= n; ++j) w.xfer('b', j, 'f', j);
  finishProgram(out, w, carriers, last, options, n);
}

}  // namespace

void writeKnitout(std::ostream& out, const StitchChart& chart, const WriterOptions& options) {
  if (chart.empty()) throw InvalidParameterError("pattern", "the chart is empty");
  if (options.courses < 1 || options.courses > kMaxWriterCourses)
    throw InvalidParameterError("courses", "a whole number in [1, " +
                                               std::to_string(kMaxWriterCourses) + "], got " +
                                               std::to_string(options.courses));
  if (options.wales < 1 || options.wales > kMaxChartSize)
    throw InvalidParameterError("wales", "a whole number in [1, " + std::to_string(kMaxChartSize) +
                                             "], got " + std::to_string(options.wales));
  const ColorChart* colors = options.colorwork != nullptr && !options.colorwork->empty()
                                 ? options.colorwork
                                 : nullptr;
  // Colour k knits with carriers[k]; without a colour chart everything is colour 0.
  std::vector<std::string> names = options.carriers;
  if (names.empty()) names.push_back(options.carrier);
  for (const std::string& c : names)
    if (c.empty() || c.find_first_of(" \t,;") != std::string::npos)
      throw InvalidParameterError("carrier", "a carrier name without spaces, ',' or ';', got '" +
                                                 c + "'");
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size(); ++b)
      if (names[a] == names[b])
        throw InvalidParameterError("carrier", "carrier '" + names[a] + "' is given to two colours");
  // No checkKnittable: the cast-on loops are there to hold tucks and misses of course 0.
  const int m = options.courses, n = options.wales;
  const auto colorAt = [&](int i, long j) -> int { return colors ? colors->at(i, j) : 0; };
  for (int i = 0; i < m; ++i) {
    bool any = false;
    for (int j = 0; j < n; ++j) {
      if (chart.at(i, j) == StitchType::Miss) continue;
      any = true;
      if (static_cast<std::size_t>(colorAt(i, j)) >= names.size())
        throw InvalidParameterError(
            "carrier", "course " + std::to_string(i) + ", wale " + std::to_string(j) +
                           " knits colour " + std::to_string(colorAt(i, j)) + " but only " +
                           std::to_string(names.size()) + " carrier(s) are given");
    }
    if (!any)
      throw InvalidParameterError("pattern", "course " + std::to_string(i) +
                                                 " misses every needle: a course needs a stitch");
  }
  if (options.jacquard != Jacquard::None) {
    if (colors == nullptr)
      throw InvalidParameterError("jacquard", "a double-bed jacquard needs a colour chart (--colorwork)");
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j)
        if (chart.at(i, j) != StitchType::Knit)
          throw InvalidParameterError("jacquard", "course " + std::to_string(i) + ", wale " + std::to_string(j) +
                                                      " is " + std::string(toString(chart.at(i, j))) +
                                                      ": a double-bed jacquard's face is all knit stitches "
                                                      "(use --pattern jersey)");
  }
  std::vector<CarrierState> carriers(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) carriers[k].name = names[k];

  Writer w{out};
  out << ";!knitout-2\n";
  out << ";;Machine: SWGN2\n";
  out << ";;Gauge: " << options.gauge << '\n';
  out << ";;Carriers: 1 2 3 4 5 6 7 8 9 10\n";
  out << ";;Position: Center\n";
  out << "; knitsim: " << m << " courses x " << n << " wales on f1..f" << n
      << "; needle j is wale j-1\n";

  if (options.jacquard != Jacquard::None) {
    writeJacquard(out, w, carriers, colorAt, options);
    return;
  }
  // The colours each course knits, in the order their passes go: first appearance from wale 0.
  const auto courseColors = [&](int i) {
    std::vector<int> order;
    for (int j = 0; j < n; ++j)
      if (chart.at(i, j) != StitchType::Miss &&
          std::find(order.begin(), order.end(), colorAt(i, j)) == order.end())
        order.push_back(colorAt(i, j));
    return order;
  };
  const char* inOp = options.hook ? "inhook " : "in ";

  // Alternating-tuck cast-on on the front bed, by the yarn of course 0's first pass: every other
  // needle leftwards, the rest rightwards.
  CarrierState* last = &carriers[static_cast<std::size_t>(courseColors(0).front())];
  out << inOp << last->name << '\n';
  last->in = true;
  for (long j = n; j >= 1; j -= 2) w.op("tuck", '-', 'f', j, last->name);
  last->lastDirection = '-';
  if (n >= 2) {
    for (long j = (n % 2 == 0) ? 1 : 2; j <= n; j += 2) w.op("tuck", '+', 'f', j, last->name);
    last->lastDirection = '+';
  }
  if (options.hook) out << "releasehook " << last->name << '\n';

  // Which bed each needle's loop is on.
  std::vector<char> bed(static_cast<std::size_t>(n) + 1, 'f');
  for (int i = 0; i < m; ++i) {
    out << "; course " << i << '\n';
    for (long j = 1; j <= n; ++j) {
      const StitchType s = chart.at(i, j - 1);
      char& b = bed[static_cast<std::size_t>(j)];
      if (s == StitchType::Knit && b == 'b') w.xfer('b', j, 'f', j), b = 'f';
      if (s == StitchType::Purl && b == 'f') w.xfer('f', j, 'b', j), b = 'b';
    }
    for (const int color : courseColors(i)) {
      CarrierState& c = carriers[static_cast<std::size_t>(color)];
      const bool fresh = c.bringIn(out, inOp);
      const char direction = c.lastDirection == '+' ? '-' : '+';
      for (long k = 0; k < n; ++k) {
        const long j = direction == '+' ? k + 1 : n - k;
        if (colorAt(i, j - 1) != color) continue;  // another colour's needle: this yarn floats
        switch (chart.at(i, j - 1)) {
          case StitchType::Knit: w.op("knit", direction, 'f', j, c.name); break;
          case StitchType::Purl: w.op("knit", direction, 'b', j, c.name); break;
          case StitchType::Tuck:
            w.op("tuck", direction, bed[static_cast<std::size_t>(j)], j, c.name);
            break;
          case StitchType::Miss: break;  // the yarn floats past; the needle keeps its loop
        }
      }
      c.lastDirection = direction;
      if (fresh && options.hook) out << "releasehook " << c.name << '\n';
      last = &c;
    }
  }
  // Every loop back to the front bed for the bind-off.
  for (long j = 1; j <= n; ++j)
    if (bed[static_cast<std::size_t>(j)] == 'b') w.xfer('b', j, 'f', j);
  finishProgram(out, w, carriers, last, options, n);
}

}  // namespace knitsim::knitout
