#pragma once
// Knitting-machine programs in the knitout format (v0.6 of the CMU Textiles Lab's specification,
// magic line ";!knitout-2"): a streaming reader, a V-bed machine that replays the program one
// operation at a time, and the stitch graph the program knits. docs/knitout.md says what is
// supported and what is approximate.
//
// Conventions of the format: at racking R, back needle index b sits opposite front needle b + R;
// positions below are front-bed needle units ("bed positions"). Carriers are strings, named by
// the ;;Carriers: header; here they are indices into Headers::carriers.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace knitsim::knitout {

//! Front or back needle bed. Sliders ("fs", "bs") belong to a bed and hold loops but do not knit.
enum class Bed : std::uint8_t { Front, Back };

struct Needle {
  Bed bed = Bed::Front;
  bool slider = false;
  std::int64_t index = 0;
  friend bool operator==(const Needle&, const Needle&) = default;
};
//! "f12", "bs-3".
[[nodiscard]] std::string toString(const Needle& needle);
//! The needle's bed position at racking R: front needles at their index, back at index + R.
[[nodiscard]] double bedPosition(const Needle& needle, double racking) noexcept;
//! Most digits a needle index may have (indices beyond ±10^15 are not machines).
inline constexpr int kMaxNeedleDigits = 15;

//! +1 for "+" (increasing needle numbers), -1 for "-".
enum class Direction : std::int8_t { Minus = -1, Plus = 1 };

enum class Opcode : std::uint8_t {
  In, Inhook, Releasehook, Out, Outhook,
  Knit, Tuck, Split, Miss, Drop, Amiss, Xfer,
  Rack, Stitch, Pause, Extension,
};
[[nodiscard]] std::string_view toString(Opcode opcode) noexcept;

//! One operation line. drop/amiss/xfer are kept as written; the machine treats them as knit,
//! tuck and split with no carriers, as the specification defines them.
struct Operation {
  Opcode opcode = Opcode::Pause;
  long line = 0;
  Direction direction = Direction::Plus;
  Needle needle;             //!< N
  Needle needle2;            //!< N2 of split and xfer
  std::vector<int> carriers; //!< CS, in the order written (indices into Headers::carriers)
  double value = 0;          //!< rack R, stitch L, x-stitch-number
  double value2 = 0;         //!< stitch T
  std::string extension;     //!< the x- opcode's name
};

//! A message tied to a line of the program (line 0: the whole file).
struct Warning {
  long line = 0;
  std::string message;
};

//! The comment header.
struct Headers {
  std::optional<int> version;                //!< N of ";!knitout-N"
  bool hasCarriers = false;                  //!< a ;;Carriers: header was given
  std::vector<std::string> carriers;         //!< carrier names (header order, then first use)
  std::optional<double> gauge;               //!< ;;Gauge: needles per inch
  std::string machine;                       //!< ;;Machine:
  std::string position;                      //!< ;;Position:
  std::map<std::string, std::string> yarns;  //!< ;;Yarn-C: carrier name -> "type colour"
  std::vector<std::pair<std::string, std::string>> other;  //!< X- and unknown headers
};

//! Longest line the reader accepts, in bytes.
inline constexpr std::size_t kMaxLineBytes = 1 << 16;
//! Most warnings kept; the rest are counted.
inline constexpr std::size_t kMaxWarnings = 10000;

//! Reads a program line by line: memory stays bounded by the longest line and the carriers.
//! Malformed lines throw ChartError "SOURCE:LINE: what is wrong".
class Reader {
 public:
  Reader(std::istream& in, std::string source);
  //! The next operation, or false at the end of the file.
  bool next(Operation& op);

  [[nodiscard]] const Headers& headers() const noexcept { return headers_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] long line() const noexcept { return line_; }
  //! Throws ChartError "SOURCE:LINE: message" for the current line.
  [[noreturn]] void fail(const std::string& message) const;
  //! Moves the warnings gathered so far out.
  std::vector<Warning> takeWarnings();
  void warn(long line, std::string message);

 private:
  bool readLine(std::string& line);
  void parseHeader(std::string_view text);
  void parseOperation(std::string_view text, Operation& op);
  int carrier(std::string_view name);

  std::istream& in_;
  std::string source_;
  std::string buffer_;
  std::size_t bufferPos_ = 0;
  bool eof_ = false;
  long line_ = 0;
  bool inHeader_ = true;
  bool warnedCarriers_ = false;
  bool warnedCr_ = false;
  Headers headers_;
  std::unordered_map<std::string, int> carrierIndex_;
  std::vector<std::string> unknownExtensions_;
  std::vector<Warning> warnings_;
};

enum class LoopKind : std::uint8_t { Knit, Tuck, Split };
[[nodiscard]] std::string_view toString(LoopKind kind) noexcept;

//! A loop of yarn formed by knit, tuck or split with carriers.
struct Loop {
  int id = 0;
  LoopKind kind = LoopKind::Knit;
  std::vector<int> carriers;  //!< the yarns that form it (plated: all of them, first = face yarn)
  Needle needle;              //!< where it was made
  double position = 0;        //!< its bed position when made
  long line = 0;
  int course = -1;            //!< course in the fabric (see docs/knitout.md)
  std::int64_t wale = 0;      //!< needle index minus the lowest needle index of any loop
  std::vector<int> parents;   //!< loops pulled through it, bottom of the stack first
  double stitch = 0;          //!< stitch value in effect (stitch L, or x-stitch-number)
  bool castOn = false;        //!< first loop ever on its needle index
  bool shifted = false;       //!< moved to another needle index by a transfer
  bool dropped = false;       //!< left the needles by drop (not by being knitted through)
  int pass = 0;               //!< carriage pass it was made in
  Direction direction = Direction::Plus;  //!< the direction of the operation that made it
  //! Courses begun when it left its needle index by a drop or a transfer to another index
  //! (-1: it stayed, until knitted through or to the end).
  int heldUntil = -1;
};

//! Yarn of one carrier between two consecutive loops of that carrier.
struct Float {
  int carrier = 0;
  int from = 0, to = 0;       //!< loop ids
  double fromPosition = 0, toPosition = 0;
  int needlesPassed = 0;      //!< needle positions strictly between the two loops
  long line = 0;              //!< line of the second loop
};

//! Loops moved from one needle to another (xfer, or the old loops of a split).
struct Transfer {
  long line = 0;
  Needle from, to;
  double racking = 0;
  std::vector<int> loops;  //!< in stack order; they go on top of what `to` held
  bool aligned = true;     //!< the racking aligns the two needles
};

struct Drop {
  long line = 0;
  Needle needle;
  std::vector<int> loops;
};

//! A yarn carrier moved back to its logical position before an operation beyond it, so that the
//! yarn between its last stitch and its overshoot is not caught (the specification's implicit
//! kickback).
struct Kickback {
  long line = 0;
  int carrier = 0;
  Needle needle;       //!< the carrier's logical position: beside this needle ...
  Direction side = Direction::Plus;  //!< ... on this side
};

//! Options of the replay.
struct ReadOptions {
  int maxFloat = 5;  //!< floats passing more needles than this get a warning
};

//! What the program knits.
class StitchGraph {
 public:
  [[nodiscard]] const std::vector<Loop>& loops() const noexcept { return loops_; }
  [[nodiscard]] const std::vector<Float>& floats() const noexcept { return floats_; }
  [[nodiscard]] const std::vector<Transfer>& transfers() const noexcept { return transfers_; }
  [[nodiscard]] const std::vector<Drop>& drops() const noexcept { return drops_; }
  [[nodiscard]] const std::vector<Kickback>& kickbacks() const noexcept { return kickbacks_; }
  //! Ids of the tuck loops.
  [[nodiscard]] std::vector<int> tucks() const;
  //! Carriers in the order the program brings them in.
  [[nodiscard]] const std::vector<int>& yarnOrder() const noexcept { return yarnOrder_; }
  [[nodiscard]] const Headers& headers() const noexcept { return headers_; }
  [[nodiscard]] const std::vector<Warning>& warnings() const noexcept { return warnings_; }
  [[nodiscard]] const std::string& carrierName(int carrier) const {
    return headers_.carriers.at(static_cast<std::size_t>(carrier));
  }
  [[nodiscard]] int courses() const noexcept { return courses_; }
  [[nodiscard]] std::int64_t lowestNeedle() const noexcept { return lowestNeedle_; }
  [[nodiscard]] std::int64_t highestNeedle() const noexcept { return highestNeedle_; }
  [[nodiscard]] long operations() const noexcept { return operations_; }
  //! Where the fabric first has two layers (a loop formed on a needle whose opposite-bed needle
  //! of the same index holds loops): its line, or 0 for a single-layer fabric, and why.
  [[nodiscard]] long twoLayerLine() const noexcept { return twoLayerLine_; }
  [[nodiscard]] const std::string& twoLayerReason() const noexcept { return twoLayerReason_; }

 private:
  friend class Machine;
  std::vector<Loop> loops_;
  std::vector<Float> floats_;
  std::vector<Transfer> transfers_;
  std::vector<Drop> drops_;
  std::vector<Kickback> kickbacks_;
  std::vector<int> yarnOrder_;
  Headers headers_;
  std::vector<Warning> warnings_;
  int courses_ = 0;
  std::int64_t lowestNeedle_ = 0, highestNeedle_ = 0;
  long operations_ = 0;
  long twoLayerLine_ = 0;
  std::string twoLayerReason_;
};

//! A V-bed machine: loop stacks on every needle and slider, racking, carriers and the yarn
//! inserting hook. apply() replays one operation and grows the graph; finish() closes it.
class Machine {
 public:
  explicit Machine(ReadOptions options = {});

  //! Replays `op`. Machine rules broken on purpose by the program (xfer within one bed,
  //! releasehook without inhook) throw ChartError through `reader.fail`; doubtful ones warn.
  void apply(const Operation& op, Reader& reader);
  //! Ends the replay: end-of-program checks, courses and wales. The machine is spent afterwards.
  StitchGraph finish(Reader& reader);

  [[nodiscard]] double racking() const noexcept { return racking_; }
  //! Loop ids on `needle`, bottom of the stack first.
  [[nodiscard]] std::vector<int> stack(const Needle& needle) const;
  //! A carrier's logical position: the needle and side, or nothing while out of action.
  [[nodiscard]] std::optional<std::pair<Needle, Direction>> carrierPosition(int carrier) const;
  [[nodiscard]] bool carrierInAction(int carrier) const;
  [[nodiscard]] const StitchGraph& graph() const noexcept { return graph_; }

 private:
  struct NeedleKey {
    std::int64_t index;
    std::uint8_t place;  // bed * 2 + slider
    friend bool operator==(const NeedleKey&, const NeedleKey&) = default;
  };
  struct NeedleKeyHash {
    std::size_t operator()(const NeedleKey& k) const noexcept {
      return std::hash<std::int64_t>()(k.index * 4 + k.place);
    }
  };
  struct NeedleState {
    std::vector<int> loops;
    long emptiedLine = 0;       // line of the xfer or drop that last emptied it
    bool emptiedByDrop = false;
    bool everHeld = false;
  };
  struct CarrierState {
    bool inAction = false;
    bool pending = false;      // in/inhook seen, not used yet
    long inLine = 0;
    int lastLoop = -1;         // last loop of the current piece of yarn
    bool hasPosition = false;
    Needle position;
    Direction side = Direction::Plus;
    bool overshoot = false;    // physically beyond the logical position (kickback due)
    bool used = false;         // in the yarn order
    bool hasPass = false;      // the course and direction of its last pass
    int passCourse = 0;
    Direction passDirection = Direction::Plus;
  };

  static NeedleKey key(const Needle& n) noexcept {
    return {n.index, static_cast<std::uint8_t>((n.bed == Bed::Back ? 2 : 0) + (n.slider ? 1 : 0))};
  }
  NeedleState& state(const Needle& n) { return needles_[key(n)]; }
  void ensureCarriers(std::size_t count);
  void useCarriers(const Operation& op, Reader& reader);
  void kickbacks(const Operation& op, const Needle& at);
  void setCarriers(const Operation& op, const Needle& at);
  void moveCarriers(const Operation& op, const Needle& from, const Needle& to);
  int formLoop(const Operation& op, LoopKind kind, Reader& reader);
  void transfer(const Operation& op, const Needle& from, const Needle& to, Reader& reader);
  void drop(const Operation& op, Reader& reader);
  void endPass();
  void flushDrops();
  void warn(long line, std::string message);

  ReadOptions options_;
  StitchGraph graph_;
  std::unordered_map<NeedleKey, NeedleState, NeedleKeyHash> needles_;
  std::unordered_map<std::int64_t, bool> indexUsed_;  // needle indices that ever held a loop
  std::vector<CarrierState> carriers_;
  double racking_ = 0;
  double stitch_ = 0;
  // The yarn inserting hook.
  std::vector<int> hook_;
  long hookLine_ = 0;
  bool hookStitched_ = false;
  // The carriage pass being formed: its loops get one course when it ends.
  std::vector<int> passLoops_;
  std::vector<int> passCarriers_;
  Direction passDirection_ = Direction::Plus;
  double passLastPosition_ = 0;
  Needle passLastNeedle_;
  int passCourse_ = 0;
  // The last finished pass: another yarn's pass after it belongs to its course or a later one.
  int lastPassCourse_ = 0;
  std::vector<int> lastPassCarriers_;
  int passCount_ = 0;
  // Consecutive drops of loops that are not bound off, reported as one drop-off warning.
  long dropFirstLine_ = 0, dropLastLine_ = 0;
  int dropCount_ = 0;
  std::size_t warningsLeftOut_ = 0;
};

//! Reads and replays a whole program. Throws ChartError for malformed input.
[[nodiscard]] StitchGraph readKnitout(std::istream& in, const std::string& source,
                                      const ReadOptions& options = {});
//! The same from a file; a missing or unreadable file is a ChartError too.
[[nodiscard]] StitchGraph loadKnitoutFile(const std::filesystem::path& path,
                                          const ReadOptions& options = {});

}  // namespace knitsim::knitout
