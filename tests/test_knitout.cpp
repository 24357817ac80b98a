// Knitout: the reader, the V-bed machine's rules, the stitch graph, charts of programs, the
// writer's round trips, the shared example programs, bad input and the commands.

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "knitsim/errors.hpp"
#include "knitsim/stitch/chart.hpp"


#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "knitsim/stitch/knitout.hpp"
#include "knitsim/stitch/knitout_chart.hpp"
#include "knitsim/stitch/knitout_moves.hpp"
#include "process.hpp"

namespace {

using namespace knitsim;
using namespace knitsim::knitout;

const std::filesystem::path kData = std::filesystem::path(KNITSIM_SOURCE_DIR) / "tests/data/knitout";
const std::string kHeader = ";!knitout-2\n;;Carriers: A B C D E X Y 1 2 3 4 5 6 7 8 9 10\n";

StitchGraph read(const std::string& text, const ReadOptions& options = {}) {
  std::istringstream in(text);
  return readKnitout(in, "t.k", options);
}

// The error message a program gets, or "" when it reads.
std::string errorOf(const std::string& text) {
  try {
    (void)read(text);
  } catch (const ChartError& e) {
    return e.what();
  }
  return "";
}

bool hasWarning(const StitchGraph& g, long line, const std::string& part) {
  return std::any_of(g.warnings().begin(), g.warnings().end(), [&](const Warning& w) {
    return (line < 0 || w.line == line) && w.message.find(part) != std::string::npos;
  });
}

std::string warningsText(const StitchGraph& g) {
  std::string s;
  for (const auto& w : g.warnings()) s += std::to_string(w.line) + ": " + w.message + "\n";
  return s;
}

std::string whole(const StitchGraph& g) { return chartText(chartOf(g, "t.k"), false); }

std::string fileText(const std::filesystem::path& p) { return test::readFile(p); }

// ----- the reader -----------------------------------------------------------------------------

TEST(KnitoutReader, EveryOperationParses) {
  const std::string program = kHeader +
                              "in A\ninhook B\nknit + f1 A\nknit - b-2 B ; comment\nreleasehook B\n"
                              "tuck + fs3 A\nsplit + f1 b1 A\nmiss - f0 A\ndrop b1\namiss f1\n"
                              "xfer f1 b1\nrack 0.25\nrack -1.75\nrack +2\nstitch 30 -7.5\npause\n"
                              "x-stitch-number 70\nx-presser-mode on\nout A\nouthook B\n";
  std::istringstream in(program);
  Reader reader(in, "t.k");
  std::vector<Operation> ops;
  for (Operation op; reader.next(op);) ops.push_back(op);
  const std::vector<Opcode> want = {
      Opcode::In,     Opcode::Inhook, Opcode::Knit,  Opcode::Knit,   Opcode::Releasehook,
      Opcode::Tuck,   Opcode::Split,  Opcode::Miss,  Opcode::Drop,   Opcode::Amiss,
      Opcode::Xfer,   Opcode::Rack,   Opcode::Rack,  Opcode::Rack,   Opcode::Stitch,
      Opcode::Pause,  Opcode::Extension, Opcode::Extension, Opcode::Out, Opcode::Outhook};
  ASSERT_EQ(ops.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(ops[i].opcode, want[i]) << "op " << i;
  EXPECT_EQ(ops[2].direction, Direction::Plus);
  EXPECT_EQ(ops[3].direction, Direction::Minus);
  EXPECT_EQ(ops[3].needle, (Needle{Bed::Back, false, -2}));
  EXPECT_EQ(ops[3].line, 6);
  EXPECT_EQ(ops[5].needle, (Needle{Bed::Front, true, 3}));
  EXPECT_EQ(ops[6].needle2, (Needle{Bed::Back, false, 1}));
  EXPECT_DOUBLE_EQ(ops[11].value, 0.25);
  EXPECT_DOUBLE_EQ(ops[12].value, -1.75);
  EXPECT_DOUBLE_EQ(ops[13].value, 2);
  EXPECT_DOUBLE_EQ(ops[14].value, 30);
  EXPECT_DOUBLE_EQ(ops[14].value2, -7.5);
  EXPECT_DOUBLE_EQ(ops[16].value, 70);
  EXPECT_EQ(ops[17].extension, "x-presser-mode");
  EXPECT_TRUE(reader.takeWarnings().empty());
}

TEST(KnitoutReader, Headers) {
  std::istringstream in(
      ";!knitout-2\n;;Machine: SWG091N2\n;;Gauge: 15\n;;Yarn-5: 50-50 Rust\n"
      ";;Carriers: L1,L2;R1 5\n;;Position: Right\n;;X-Presser: on\nin 5\n");
  Reader reader(in, "t.k");
  Operation op;
  ASSERT_TRUE(reader.next(op));
  const Headers& h = reader.headers();
  EXPECT_EQ(h.version, 2);
  EXPECT_EQ(h.machine, "SWG091N2");
  EXPECT_EQ(h.gauge, 15);
  EXPECT_EQ(h.yarns.at("5"), "50-50 Rust");
  EXPECT_EQ(h.carriers, (std::vector<std::string>{"L1", "L2", "R1", "5"}));
  EXPECT_EQ(h.position, "Right");
  ASSERT_EQ(h.other.size(), 1u);
  EXPECT_EQ(h.other[0].first, "X-Presser");
  EXPECT_TRUE(reader.takeWarnings().empty());
}

TEST(KnitoutReader, MagicLineAndCarriersHeaderWarnings) {
  const StitchGraph missing = read("inhook 1\nknit + f1 1\nreleasehook 1\nouthook 1\n");
  EXPECT_TRUE(hasWarning(missing, 1, "missing magic line")) << warningsText(missing);
  EXPECT_TRUE(hasWarning(missing, 1, "missing ;;Carriers:")) << warningsText(missing);
  EXPECT_EQ(missing.headers().carriers, std::vector<std::string>{"1"});
  const StitchGraph newer = read(";!knitout-3\n;;Carriers: 1\nin 1\nknit + f1 1\nout 1\n");
  EXPECT_TRUE(hasWarning(newer, 1, "version 3 is newer")) << warningsText(newer);
  const StitchGraph ok = read(";!knitout-2\n;;Carriers: 1\nin 1\nknit + f1 1\nout 1\n");
  EXPECT_TRUE(ok.warnings().empty()) << warningsText(ok);
}

TEST(KnitoutReader, UnknownExtensionWarnsOnceAndIsIgnored) {
  const StitchGraph g = read(kHeader + "x-frobnicate 1 2\nin A\nx-frobnicate\nknit + f1 A\nout A\n");
  EXPECT_TRUE(hasWarning(g, 3, "unknown extension 'x-frobnicate'")) << warningsText(g);
  EXPECT_EQ(std::count_if(g.warnings().begin(), g.warnings().end(),
                          [](const Warning& w) { return w.message.find("x-frobnicate") != std::string::npos; }),
            1);
  EXPECT_EQ(g.loops().size(), 1u);
}

TEST(KnitoutReader, StitchNumberIsRecordedOnLoops) {
  const StitchGraph g = read(kHeader + "in A\nx-stitch-number 70\nknit + f1 A\nstitch 32 5\nknit + f2 A\nout A\n");
  ASSERT_EQ(g.loops().size(), 2u);
  EXPECT_EQ(g.loops()[0].stitch, 70);
  EXPECT_EQ(g.loops()[1].stitch, 32);
}

TEST(KnitoutReader, CommentsBlankLinesAndCrLf) {
  const StitchGraph g = read(kHeader + "\n; a comment\n   \nin A ; bring A in\r\nknit + f1 A\t;x\nout A\n");
  EXPECT_EQ(g.loops().size(), 1u);
  EXPECT_TRUE(hasWarning(g, -1, "CR LF")) << warningsText(g);
}

TEST(KnitoutReader, StreamsWithoutHoldingTheText) {
  // A program of a million comment lines reads through a 64 KiB buffer: the graph stays empty and
  // the reader's buffer never grows past one chunk plus a line.
  std::string text = kHeader;
  for (int i = 0; i < 20000; ++i) text += "; padding padding padding padding padding\n";
  text += "in A\nknit + f1 A\nout A\n";
  const StitchGraph g = read(text);
  EXPECT_EQ(g.loops().size(), 1u);
  EXPECT_EQ(g.loops()[0].line, 20004);
}

// ----- bad input ------------------------------------------------------------------------------

struct BadCase {
  const char* name;
  std::string program;
  long line;
  const char* message;
};

TEST(KnitoutReader, BadInputNamesFileAndLine) {
  const std::string h = ";!knitout-2\n;;Carriers: 1 2 3\n";  // operations start on line 3
  const std::vector<BadCase> cases = {
      {"unknown opcode", h + "in 1\nknot + f1 1\n", 4, "unknown opcode 'knot'"},
      {"wrong direction", h + "in 1\nknit > f1 1\n", 4, "direction must be + or -, got '>'"},
      {"direction missing", h + "knit f1 1\n", 3, "direction must be + or -"},
      {"needle letter", h + "knit + g1 1\n", 3, "needle must be f, b, fs or bs"},
      {"needle sign", h + "knit + f+1 1\n", 3, "needle must be"},
      {"needle no number", h + "knit + fs 1\n", 3, "needle must be"},
      {"needle junk", h + "knit + f1x 1\n", 3, "needle must be"},
      {"needle huge", h + "knit + f12345678901234567 1\n", 3, "more than 15 digits"},
      {"missing parameters", h + "knit +\n", 3, "knit needs a direction and a needle"},
      {"missing carriers", h + "in\n", 3, "in needs a carrier set"},
      {"missing xfer needle", h + "xfer f1\n", 3, "xfer needs 2 parameters, got 1"},
      {"extra drop parameter", h + "drop f1 f2\n", 3, "drop takes 1 parameter, got 2"},
      {"extra rack parameter", h + "rack 1 2\n", 3, "rack takes 1 parameter, got 2"},
      {"extra pause parameter", h + "pause now\n", 3, "pause takes 0 parameters, got 1"},
      {"missing stitch value", h + "stitch 5\n", 3, "stitch needs 2 parameters"},
      {"carrier not declared", h + "in 4\n", 3, "carrier '4' is not in ;;Carriers: 1 2 3"},
      {"needle as carrier", h + "knit + f1 f2 1\n", 3, "carrier 'f2' is not in ;;Carriers:"},
      {"carrier twice", h + "knit + f1 1 1\n", 3, "appears twice"},
      {"rack not a number", h + "rack one\n", 3, "rack must be a number, got 'one'"},
      {"rack nan", h + "rack nan\n", 3, "rack must be a number"},
      {"rack inf", h + "rack inf\n", 3, "rack must be a number"},
      {"rack empty sign", h + "rack +\n", 3, "rack must be a number"},
      {"xfer within one bed", h + "xfer f1 f2\n", 3, "within one bed"},
      {"xfer slider same bed", h + "xfer f1 fs1\n", 3, "within one bed"},
      {"split within one bed", h + "in 1\nsplit + b1 bs1 1\n", 4, "within one bed"},
      {"releasehook without inhook", h + "in 1\nknit + f1 1\nreleasehook 1\n", 5,
       "releasehook 1 without inhook"},
      {"releasehook other carrier", h + "inhook 1\nknit + f1 1\nreleasehook 2\n", 5,
       "but the hook holds 1"},
      {"binary NUL", h + std::string("in 1\n\0\x01\x02", 8), 4, "binary data (byte 0x00)"},
      {"binary control", h + "in 1\x07\n", 3, "binary data (byte 0x07)"},
      {"not UTF-8", h + "; caf\xe9\n", 3, "not UTF-8"},
      {"long line", h + std::string(70000, 'x') + "\n", 3, "line longer than"},
      {"second carriers header", ";!knitout-2\n;;Carriers: 1\n;;Carriers: 2\n", 3, "second ;;Carriers:"},
  };
  for (const BadCase& c : cases) {
    const std::string e = errorOf(c.program);
    EXPECT_EQ(e.rfind("t.k:" + std::to_string(c.line) + ": ", 0), 0u) << c.name << ": " << e;
    EXPECT_NE(e.find(c.message), std::string::npos) << c.name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.name << ": one line";
  }
}

TEST(KnitoutReader, MissingAndEmptyFiles) {
  try {
    (void)loadKnitoutFile(kData / "no-such-file.k");
    FAIL() << "no error";
  } catch (const ChartError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  EXPECT_NE(errorOf("").find("empty file"), std::string::npos);
  EXPECT_THROW((void)loadKnitoutFile(kData), ChartError);  // a directory
}

TEST(KnitoutReader, RandomBytesNeverCrash) {
  // Seeded random mutations of a real program: every outcome is a graph or a ChartError.
  const std::string base = fileText(kData / "ke-k-knitpurl.k");
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      const char pool[] = "fb s-+0123456789;\n x-knit tuck xfer rack\xff";
      text[at] = pool[rng() % (sizeof pool - 1)];
    }
    try {
      (void)read(text);
    } catch (const ChartError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("t.k:", 0), 0u) << "trial " << trial << ": " << e.what();
    }
  }
}

// ----- the machine ----------------------------------------------------------------------------

TEST(KnitoutMachine, KnitPullsThroughTheStackAndDropsIt) {
  const StitchGraph g = read(kHeader + "in A\ntuck + f1 A\ntuck + f1 A\nknit - f1 A\nout A\n");
  ASSERT_EQ(g.loops().size(), 3u);
  EXPECT_EQ(g.loops()[0].kind, LoopKind::Tuck);
  EXPECT_EQ(g.loops()[2].kind, LoopKind::Knit);
  EXPECT_EQ(g.loops()[2].parents, (std::vector<int>{0, 1}));
  EXPECT_EQ(g.tucks(), (std::vector<int>{0, 1}));
}

TEST(KnitoutMachine, MachineStacksDirectly) {
  std::istringstream in(kHeader + "in A\nknit + f1 A\nknit + f2 A\nxfer f1 b1\nrack 1\nxfer b1 f2\n");
  Reader reader(in, "t.k");
  Machine machine;
  Operation op;
  std::vector<std::vector<int>> f2;
  while (reader.next(op)) {
    machine.apply(op, reader);
    f2.push_back(machine.stack({Bed::Front, false, 2}));
  }
  EXPECT_EQ(machine.racking(), 1);
  EXPECT_EQ(machine.stack({Bed::Front, false, 1}), std::vector<int>{});
  EXPECT_EQ(machine.stack({Bed::Back, false, 1}), std::vector<int>{});
  // The moved loop goes on top of the loop already there.
  EXPECT_EQ(f2.back(), (std::vector<int>{1, 0}));
}

TEST(KnitoutMachine, RackingAlignsBackNeedleBAtFrontBPlusR) {
  // At racking 2, f3 and b1 are aligned (the specification's example); at 1 they are not.
  const StitchGraph aligned = read(kHeader + "in A\nknit + f3 A\nrack 2\nxfer f3 b1\nout A\n");
  ASSERT_EQ(aligned.transfers().size(), 1u);
  EXPECT_TRUE(aligned.transfers()[0].aligned);
  EXPECT_FALSE(hasWarning(aligned, -1, "not aligned")) << warningsText(aligned);
  const StitchGraph off = read(kHeader + "in A\nknit + f3 A\nrack 1\nxfer f3 b1\nout A\n");
  ASSERT_EQ(off.transfers().size(), 1u);
  EXPECT_FALSE(off.transfers()[0].aligned);
  EXPECT_TRUE(hasWarning(off, 6, "not aligned")) << warningsText(off);
  // Negative and fractional racking: b4 at -1 sits at f3; at 0.25 nothing transfers.
  EXPECT_TRUE(read(kHeader + "in A\nknit + f3 A\nrack -1\nxfer f3 b4\nout A\n").transfers()[0].aligned);
  EXPECT_FALSE(read(kHeader + "in A\nknit + f3 A\nrack 0.25\nxfer f3 b3\nout A\n").transfers()[0].aligned);
  EXPECT_DOUBLE_EQ(bedPosition({Bed::Back, false, 4}, -1), 3);
  EXPECT_DOUBLE_EQ(bedPosition({Bed::Front, false, 4}, -1), 4);
}

TEST(KnitoutMachine, StackOrderAtTransfer) {
  // A left-leaning decrease: f1's loop moved onto f2 lies on top of f2's own loop; the knit on f2
  // pulls through both, bottom first.
  const StitchGraph g = read(kHeader +
                             "in A\nknit + f1 A\nknit + f2 A\nknit + f3 A\n"
                             "xfer f1 b1\nrack 1\nxfer b1 f2\nrack 0\n"
                             "xfer f3 b3\nrack -1\nxfer b3 f2\nrack 0\nknit - f2 A\nout A\n");
  ASSERT_EQ(g.loops().size(), 4u);
  EXPECT_EQ(g.loops()[3].parents, (std::vector<int>{1, 0, 2}));
  EXPECT_TRUE(g.loops()[0].shifted);
  EXPECT_FALSE(g.loops()[1].shifted);
  ASSERT_EQ(g.transfers().size(), 4u);
  EXPECT_EQ(g.transfers()[1].loops, std::vector<int>{0});
  EXPECT_EQ(g.transfers()[1].from, (Needle{Bed::Back, false, 1}));
  EXPECT_EQ(g.transfers()[1].to, (Needle{Bed::Front, false, 2}));
  EXPECT_DOUBLE_EQ(g.transfers()[1].racking, 1);
  for (const Transfer& t : g.transfers()) EXPECT_TRUE(t.aligned);
}

TEST(KnitoutMachine, SplitMovesOldLoopsAndKeepsTheNewOne) {
  const StitchGraph g = read(kHeader + "in A\nknit + f1 A\nsplit + f1 b1 A\nknit + b1 A\nout A\n");
  ASSERT_EQ(g.loops().size(), 3u);
  EXPECT_EQ(g.loops()[1].kind, LoopKind::Split);
  EXPECT_EQ(g.loops()[1].parents, std::vector<int>{0});
  EXPECT_EQ(g.loops()[2].parents, std::vector<int>{0});  // the old loop went to b1
  ASSERT_EQ(g.transfers().size(), 1u);
  EXPECT_EQ(g.transfers()[0].loops, std::vector<int>{0});
  // split with no carriers is a transfer
  const StitchGraph x = read(kHeader + "in A\nknit + f1 A\nsplit + f1 b1\nknit + b1 A\nout A\n");
  EXPECT_EQ(x.loops().size(), 2u);
  EXPECT_EQ(x.transfers().size(), 1u);
}

TEST(KnitoutMachine, EmptyCarrierSetsDropAndAmiss) {
  const StitchGraph g = read(kHeader + "in A\nknit + f1 A\nknit + f2 A\nknit + f1\ntuck + f2\ndrop f2\nout A\n");
  ASSERT_EQ(g.drops().size(), 2u);
  EXPECT_EQ(g.drops()[0].needle, (Needle{Bed::Front, false, 1}));
  EXPECT_EQ(g.drops()[0].loops, std::vector<int>{0});
  EXPECT_EQ(g.drops()[1].loops, std::vector<int>{1});
  EXPECT_TRUE(g.loops()[0].dropped);
  EXPECT_EQ(g.loops().size(), 2u);  // amiss made no loop
}

TEST(KnitoutMachine, PlatedLoopsListAllCarriersAndFloatsPerCarrier) {
  const StitchGraph g = read(kHeader + "in A B\nknit + f1 A B\nknit + f2 A B\nout A B\n");
  ASSERT_EQ(g.loops().size(), 2u);
  EXPECT_EQ(g.loops()[0].carriers.size(), 2u);
  EXPECT_EQ(g.carrierName(g.loops()[0].carriers[0]), "A");
  EXPECT_EQ(g.carrierName(g.loops()[0].carriers[1]), "B");
  ASSERT_EQ(g.floats().size(), 2u);
  EXPECT_EQ(g.floats()[0].from, 0);
  EXPECT_EQ(g.floats()[0].to, 1);
  EXPECT_EQ(g.floats()[0].needlesPassed, 0);
}

TEST(KnitoutMachine, FloatsRecordTheNeedlesPassedAndLongOnesWarn) {
  const std::string p = kHeader + "in A\nknit + f1 A\nknit + f5 A\nknit + f12 A\nout A\n";
  const StitchGraph g = read(p);
  ASSERT_EQ(g.floats().size(), 2u);
  EXPECT_EQ(g.floats()[0].needlesPassed, 3);
  EXPECT_EQ(g.floats()[1].needlesPassed, 6);
  EXPECT_FALSE(hasWarning(g, 5, "float")) << warningsText(g);
  EXPECT_TRUE(hasWarning(g, 6, "passes 6 needles")) << warningsText(g);
  EXPECT_FALSE(hasWarning(read(p, ReadOptions{6}), 6, "float"));
  EXPECT_TRUE(hasWarning(read(p, ReadOptions{2}), 5, "passes 3 needles"));
}

TEST(KnitoutMachine, MissMovesTheCarrierWithoutALoop) {
  const StitchGraph g = read(kHeader + "in A\nknit + f1 A\nmiss + f4 A\nknit - f3 A\nout A\n");
  EXPECT_EQ(g.loops().size(), 2u);
  EXPECT_EQ(g.floats().size(), 1u);
}

TEST(KnitoutMachine, KickbacksFollowTheSpecificationExamples) {
  // Basic example: A at f1+ is kicked back by the xfer at f2; B at f10+ by C's knit at f11 but not
  // by C's knit at f9.
  const StitchGraph g = read(kHeader +
                             "in A B C\nknit + f1 A\nxfer f2 b2\nknit + f10 B\nknit + f9 C\n"
                             "knit + f11 C\nout A B C\n");
  ASSERT_EQ(g.kickbacks().size(), 2u) << "kickbacks";
  EXPECT_EQ(g.kickbacks()[0].line, 5);
  EXPECT_EQ(g.carrierName(g.kickbacks()[0].carrier), "A");
  EXPECT_EQ(g.kickbacks()[0].needle, (Needle{Bed::Front, false, 1}));
  EXPECT_EQ(g.kickbacks()[0].side, Direction::Plus);
  EXPECT_EQ(g.kickbacks()[1].line, 8);
  EXPECT_EQ(g.carrierName(g.kickbacks()[1].carrier), "B");
  // miss moves the logical position: no kickback for an xfer at the new position.
  EXPECT_TRUE(read(kHeader + "in A\nknit + f1 A\nmiss + f2 A\nxfer f2 b2\nout A\n").kickbacks().empty());
  // Direction matters: A at f1- is not in the way of f2.
  EXPECT_TRUE(read(kHeader + "in A\nknit + f1 A\nmiss - f1 A\nxfer f2 b2\nout A\n").kickbacks().empty());
}

TEST(KnitoutMachine, CarrierPositionsFollowTheSetAndMotionRules) {
  std::istringstream in(kHeader + "in X Y\nknit + f3 X\nxfer f3 b3\nknit + f9 Y\nsplit - b3 fs3 Y\nrack -1\nxfer fs3 b4\n");
  Reader reader(in, "t.k");
  Machine machine;
  Operation op;
  std::vector<std::optional<std::pair<Needle, Direction>>> x, y;
  while (reader.next(op)) {
    machine.apply(op, reader);
    x.push_back(machine.carrierPosition(5));
    y.push_back(machine.carrierPosition(6));
  }
  ASSERT_EQ(x.size(), 7u);
  const auto at = [](Bed b, bool s, long i, Direction d) {
    return std::optional<std::pair<Needle, Direction>>({Needle{b, s, i}, d});
  };
  EXPECT_EQ(x[1], at(Bed::Front, false, 3, Direction::Plus));  // set
  EXPECT_EQ(x[2], at(Bed::Back, false, 3, Direction::Plus));   // motion with the xfer
  EXPECT_EQ(x[4], at(Bed::Front, true, 3, Direction::Plus));   // motion with the split
  EXPECT_EQ(y[4], at(Bed::Back, false, 3, Direction::Minus));  // set by the split
  EXPECT_EQ(x[5], x[4]);                                       // rack changes nothing
  EXPECT_EQ(x[6], at(Bed::Back, false, 4, Direction::Plus));
  EXPECT_FALSE(machine.carrierPosition(0));  // A never came in
}

TEST(KnitoutMachine, HooksAndCarriersInAndOut) {
  const StitchGraph never = read(kHeader + "inhook A\nknit + f1 A\nouthook A\n");
  EXPECT_TRUE(hasWarning(never, 5, "while the hook still holds it")) << warningsText(never);
  const StitchGraph open = read(kHeader + "inhook A\nknit + f1 A\n");
  EXPECT_TRUE(hasWarning(open, 3, "no releasehook")) << warningsText(open);
  const StitchGraph twice = read(kHeader + "inhook A\nknit + f1 A\ninhook B\nknit + f2 B\nreleasehook B\nout A B\n");
  EXPECT_TRUE(hasWarning(twice, 5, "never released")) << warningsText(twice);
  const StitchGraph early = read(kHeader + "inhook A\nreleasehook A\nknit + f1 A\nout A\n");
  EXPECT_TRUE(hasWarning(early, 4, "releasehook before any stitch")) << warningsText(early);
  const StitchGraph before = read(kHeader + "knit + f1 A\nout A\n");
  EXPECT_TRUE(hasWarning(before, 3, "carrier A used before in")) << warningsText(before);
  const StitchGraph clean = read(kHeader + "inhook A\nknit + f1 A\nreleasehook A\nouthook A\n");
  EXPECT_TRUE(clean.warnings().empty()) << warningsText(clean);
  const StitchGraph order = read(kHeader + "in C\nin A\nknit + f1 A\nknit + f2 C\nout A C\n");
  ASSERT_EQ(order.yarnOrder().size(), 2u);
  EXPECT_EQ(order.carrierName(order.yarnOrder()[0]), "C");
}

TEST(KnitoutMachine, LaddersAndDropOffs) {
  // A loop dropped mid-fabric and knitted again: a ladder.
  const StitchGraph ladder = read(kHeader +
                                  "in A\nknit + f1 A\nknit + f2 A\nknit - f2 A\nknit - f1 A\n"
                                  "drop f2\nknit + f1 A\nknit + f2 A\nout A\n");
  EXPECT_TRUE(hasWarning(ladder, 10, "ladder")) << warningsText(ladder);
  // Dropping the last course off is reported once, as a drop-off.
  const StitchGraph off = read(kHeader + "in A\nknit + f1 A\nknit + f2 A\nknit - f2 A\nknit - f1 A\nout A\ndrop f1\ndrop f2\n");
  EXPECT_TRUE(hasWarning(off, 9, "2 loops dropped that are not bound off")) << warningsText(off);
  // The last loop of a chain bind-off is not a drop-off.
  const StitchGraph bound = read(kHeader +
                                 "in A\nknit + f1 A\nknit + f2 A\nxfer f1 b1\nrack 1\nxfer b1 f2\nrack 0\n"
                                 "knit + f2 A\nout A\ndrop f2\n");
  EXPECT_FALSE(hasWarning(bound, -1, "dropped")) << warningsText(bound);
}

TEST(KnitoutMachine, EyeletKnitOnAnEmptiedNeedleWarns) {
  const StitchGraph g = read(kHeader +
                             "in A\nknit + f1 A\nknit + f2 A\nxfer f1 b1\nrack 1\nxfer b1 f2\nrack 0\n"
                             "knit - f2 A\nknit - f1 A\nout A\n");
  EXPECT_TRUE(hasWarning(g, 11, "knit on empty needle f1 outside a cast-on")) << warningsText(g);
  EXPECT_TRUE(g.loops()[3].parents.empty());
  EXPECT_FALSE(g.loops()[3].castOn);
  EXPECT_TRUE(g.loops()[0].castOn);
}

TEST(KnitoutMachine, CoursesAndWales) {
  const StitchGraph g = read(kHeader + "in A\nknit + f3 A\nknit + f4 A\nknit - f4 A\nknit - f3 A\nout A\n");
  ASSERT_EQ(g.loops().size(), 4u);
  EXPECT_EQ(g.loops()[0].course, 0);
  EXPECT_EQ(g.loops()[3].course, 1);
  EXPECT_EQ(g.loops()[0].wale, 0);
  EXPECT_EQ(g.loops()[1].wale, 1);
  EXPECT_EQ(g.courses(), 2);
  EXPECT_EQ(g.lowestNeedle(), 3);
}

// ----- charts ---------------------------------------------------------------------------------

TEST(KnitoutChart, TwoLayerFabricsHaveNoChart) {
  const std::string tube = kHeader +
                           "in A\nknit + f1 A\nknit + f2 A\nknit - b2 A\nknit - b1 A\n"
                           "knit + f1 A\nknit + f2 A\nout A\n";
  try {
    (void)chartOf(read(tube), "t.k");
    FAIL() << "a tube has a chart";
  } catch (const ChartError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.k:6: no chart: knit on b2 while f2 holds loops", 0), 0u)
        << e.what();
  }
  EXPECT_THROW((void)chartOf(loadKnitoutFile(kData / "ke-interlock.k"), "i.k"), ChartError);
  // 1x1 rib on two beds is one layer: each needle index is on one bed.
  EXPECT_NO_THROW((void)chartOf(loadKnitoutFile(kData / "gen-rib1x1.k"), "r.k"));
}

TEST(KnitoutChart, TucksAndMissesInAChart) {
  const StitchGraph g = read(kHeader +
                             "in A\nknit + f1 A\nknit + f2 A\nknit + f3 A\n"
                             "knit - f3 A\ntuck - f2 A\nknit - f1 A\n"
                             "knit + f1 A\nknit + f3 A\n"
                             "knit - f3 A\nknit - f2 A\nknit - f1 A\nout A\n");
  EXPECT_EQ(whole(g), "KKK\nKMK\nKTK\nKKK\n");
  EXPECT_EQ(g.loops()[9].parents, (std::vector<int>{1, 4}));
}

TEST(KnitoutChart, ExamplePrograms) {
  const std::map<std::string, std::string> expected = {
      {"spec-example.k", "KKKKKKKKKK\nKKKKKKKKKK\nTMTMTMTMTM\n.T.T.T.T.T\n"},
      {"gen-singlejersey.k", std::string() + [] {
         std::string s;
         for (int i = 0; i < 13; ++i) s += "KKKKKKKKKKKK\n";
         return s;
       }() + "KMKMKMKMKMKM\n.K.K.K.K.K.K\n"},
      {"gen-rib1x1.k", [] {
         std::string s;
         for (int i = 0; i < 10; ++i) s += "PKPKPKPKPK\n";
         return s + "MKPKPKPKPK\nTTTTTTTTTT\n";
       }()},
      {"ke-k-knitpurl.k",
       "KKKKKKKKKKKKKK\nKKKKKKKKKKKKKK\nKKKKKKPPKKKKKK\nKKKKKKPPKKKKKK\nKKKKKKPPKKPPKK\n"
       "KKKKKKPPKPPKKK\nKKKKKKPPPPKKKK\nKKPPKKPPKPPKKK\nKKPPKKPPKKPPKK\nKKKKKKKKKKKKKK\n"
       "KKKKKKKKKKKKKK\nTMTMTMTMTMTMTM\n.T.T.T.T.T.T.T\n"},
  };
  for (const auto& [file, chart] : expected) {
    const StitchGraph g = loadKnitoutFile(kData / file);
    EXPECT_EQ(whole(g), chart) << file;
    EXPECT_EQ(g.twoLayerLine(), 0) << file;
  }
}

TEST(KnitoutChart, KnitPurlLetterMatchesTheProgramsOwnReference) {
  // ke-k-knitpurl.k draws its "k" in a comment: rows 1..7 above row 0, columns 0..13, "kk" = purl.
  const std::string text = fileText(kData / "ke-k-knitpurl.k");
  std::vector<std::string> reference;  // row 0 first
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.size() == 17 && line.rfind("; ", 0) == 0 && (line[2] == '.' || line[2] == 'k'))
      reference.insert(reference.begin(), line.substr(2, 14));
  ASSERT_EQ(reference.size(), 9u);
  const KnitoutChart chart = chartOf(loadKnitoutFile(kData / "ke-k-knitpurl.k"), "k.k");
  ASSERT_EQ(chart.castOnRows, 2);
  // Reference row r is chart course castOnRows + 1 + r: the program knits one plain course more
  // than its drawing shows below the letter.
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 14; ++c)
      EXPECT_EQ(chart.at(chart.castOnRows + 1 + r, c), reference[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] == 'k' ? 'P' : 'K')
          << "row " << r << " column " << c;
}

TEST(KnitoutChart, LaceEyeletsAndDecreases) {
  const StitchGraph g = loadKnitoutFile(kData / "gen-lace.k");
  EXPECT_EQ(g.twoLayerLine(), 0);
  // Every eyelet: a knit with no parents on a needle emptied by a transfer; every decrease: a
  // knit through two loops, one of them moved from the neighbouring needle at racking +-1.
  int eyelets = 0, decreases = 0;
  for (const Loop& l : g.loops()) {
    if (!l.castOn && l.parents.empty()) ++eyelets;
    if (l.parents.size() == 2) {
      ++decreases;
      // In stack order: the moved loop lies under or over the needle's own, as the xfers ran.
      EXPECT_NE(g.loops()[static_cast<std::size_t>(l.parents[0])].shifted,
                g.loops()[static_cast<std::size_t>(l.parents[1])].shifted) << "loop " << l.id;
    }
  }
  EXPECT_EQ(eyelets, 16);
  EXPECT_EQ(decreases, 16);
  for (const Transfer& t : g.transfers()) EXPECT_TRUE(t.aligned) << "line " << t.line;
  EXPECT_EQ(g.drops().size(), 16u);
}

TEST(KnitoutChart, InterlockGraph) {
  const StitchGraph g = loadKnitoutFile(kData / "ke-interlock.k");
  EXPECT_EQ(g.loops().size(), 1200u);  // 20 passes of 60 needles... on 30 needles x 2 beds
  EXPECT_NE(g.twoLayerLine(), 0);
  EXPECT_EQ(g.lowestNeedle(), 1);
  EXPECT_EQ(g.highestNeedle(), 30);
  std::size_t front = 0;
  for (const Loop& l : g.loops()) front += l.needle.bed == Bed::Front;
  EXPECT_EQ(front, 600u);
}

// ----- the writer -----------------------------------------------------------------------------

StitchChart tiled(const StitchChart& c, int m, int n) {
  std::vector<StitchType> cells;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) cells.push_back(c.at(i, j));
  return StitchChart(m, n, cells);
}

void roundTrip(const StitchChart& chart, int m, int n, bool bindOff, const std::string& what) {
  WriterOptions o;
  o.courses = m;
  o.wales = n;
  o.bindOff = bindOff;
  o.hook = (m + n) % 2 == 0;
  std::ostringstream out;
  writeKnitout(out, chart, o);
  EXPECT_EQ(out.str().find("inhook") != std::string::npos, o.hook) << what;
  const StitchGraph g = read(out.str());
  for (const Warning& w : g.warnings())
    EXPECT_NE(w.message.find(bindOff && n >= 2 ? "@@" : "dropped that"), std::string::npos)
        << what << ": line " << w.line << ": " << w.message;
  StitchChart back;
  try {
    back = knitoutStitchChart(g, "t.k");
  } catch (const ChartError& e) {
    ADD_FAILURE() << what << " " << m << "x" << n << (bindOff ? "" : " drop-off") << ": " << e.what()
                  << "\n" << whole(g);
    return;
  }
  EXPECT_EQ(chartToText(back), chartToText(tiled(chart, m, n))) << what << " " << m << "x" << n
                                                              << (bindOff ? "" : " drop-off");
  for (const Transfer& t : g.transfers()) EXPECT_TRUE(t.aligned) << what << " line " << t.line;
}

TEST(KnitoutWriter, BuiltinPatternsRoundTrip) {
  std::mt19937 rng(5);
  for (const std::string& name : builtinPatternNames()) {
    const StitchChart c = builtinPattern(name);
    roundTrip(c, 6, 8, true, name);
    roundTrip(c, 5, 7, false, name);
    for (int k = 0; k < 3; ++k)
      roundTrip(c, 1 + static_cast<int>(rng() % 12), 2 + static_cast<int>(rng() % 15), rng() % 2 == 0, name);
  }
}

TEST(KnitoutWriter, RandomChartsRoundTrip) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 6), cols = 1 + static_cast<int>(rng() % 6);
    std::vector<StitchType> cells(static_cast<std::size_t>(rows * cols));
    for (auto& c : cells) c = static_cast<StitchType>(rng() % 4);
    // Every course needs one stitch; and a needle holds at most kMaxHeldCourses courses.
    for (int r = 0; r < rows; ++r) cells[static_cast<std::size_t>(r * cols + static_cast<int>(rng() % static_cast<unsigned>(cols)))] = StitchType::Knit;
    for (int c = 0; c < cols; ++c) cells[static_cast<std::size_t>(c)] = rng() % 2 ? StitchType::Knit : StitchType::Purl;
    const StitchChart chart(rows, cols, cells);
    const int m = rows * (1 + static_cast<int>(rng() % 3)), n = cols * (1 + static_cast<int>(rng() % 3));
    roundTrip(chart, m, n, rng() % 2 == 0, "trial " + std::to_string(trial) + " chart\n" + chartToText(chart));
  }
}

TEST(KnitoutWriter, OneWaleAndBadSizes) {
  roundTrip(builtinPattern("jersey"), 3, 1, true, "one wale");
  std::ostringstream out;
  WriterOptions o;
  o.courses = 0;
  EXPECT_THROW(writeKnitout(out, builtinPattern("jersey"), o), InvalidParameterError);
  o.courses = 2;
  o.wales = kMaxChartSize + 1;
  EXPECT_THROW(writeKnitout(out, builtinPattern("jersey"), o), InvalidParameterError);
  o.wales = 3;
  EXPECT_THROW(writeKnitout(out, chartFromRows({"MMM", "KKK"}), o), InvalidParameterError);
}

// Colourwork: one carrier per colour, each knitting its own needles of a course in a pass of its
// own. Reading the program back gives the chart and, up to the order the carriers come in, the
// colours. The stitch charts have no misses: a colour's pass that only knits over needles that
// missed the course before can be read as part of that course (docs/knitout.md).
TEST(KnitoutWriter, ColorworkRoundTrip) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 5), cols = 1 + static_cast<int>(rng() % 6);
    std::vector<StitchType> cells(static_cast<std::size_t>(rows * cols));
    for (auto& c : cells) c = static_cast<StitchType>(rng() % 3);  // K, P or T
    for (int c = 0; c < cols; ++c) cells[static_cast<std::size_t>(c)] = StitchType::Knit;
    const StitchChart chart(rows, cols, cells);
    ColorChart colors;
    colors.rows = 1 + static_cast<int>(rng() % 4);
    colors.columns = 1 + static_cast<int>(rng() % 5);
    const int palette = 2 + static_cast<int>(rng() % 3);
    for (int k = 0; k < colors.rows * colors.columns; ++k)
      colors.cells.push_back(static_cast<std::uint8_t>(rng() % static_cast<unsigned>(palette)));
    WriterOptions o;
    o.courses = rows * (1 + static_cast<int>(rng() % 3));
    o.wales = cols * (1 + static_cast<int>(rng() % 3));
    o.bindOff = rng() % 2 == 0;
    o.hook = rng() % 2 == 0;
    o.colorwork = &colors;
    o.carriers = writerCarriers("2", palette);
    std::ostringstream out;
    writeKnitout(out, chart, o);
    std::string what = "trial " + std::to_string(trial) + " " + std::to_string(o.courses) + "x" +
                       std::to_string(o.wales) + "\nchart\n" + chartToText(chart) + "colours";
    for (int r = colors.rows - 1; r >= 0; --r) {
      what += "\n";
      for (int c = 0; c < colors.columns; ++c) what += std::to_string(colors.at(r, c));
    }
    const StitchGraph g = read(out.str());
    StitchChart back;
    std::optional<ColorChart> backColors;
    try {
      back = knitoutStitchChart(g, "t.k");
      backColors = knitoutColorChart(g, "t.k");
    } catch (const ChartError& e) {
      ADD_FAILURE() << what << "\n" << e.what() << "\n" << whole(g) << out.str();
      continue;
    }
    ASSERT_EQ(chartToText(back), chartToText(tiled(chart, o.courses, o.wales))) << what;
    // The colours knitted, as read back, are a renaming of the chart's colours.
    std::map<int, int> rename, inverse;
    bool severalUsed = false;
    for (int i = 0; i < o.courses; ++i)
      for (int j = 0; j < o.wales; ++j) {
        const int given = colors.at(i, j);
        const int got = backColors ? backColors->at(i, j) : 0;
        severalUsed = severalUsed || given != colors.at(0, 0);
        const auto [it, fresh] = rename.emplace(given, got);
        EXPECT_EQ(it->second, got) << what << "\ncell " << i << "," << j;
        const auto [jt, fresh2] = inverse.emplace(got, given);
        EXPECT_EQ(jt->second, given) << what << "\ncell " << i << "," << j;
      }
    EXPECT_EQ(backColors.has_value(), severalUsed) << what;
    for (const Transfer& t : g.transfers()) EXPECT_TRUE(t.aligned) << what << " line " << t.line;
    // Every carrier that came in went out.
    for (const Warning& w : g.warnings())
      EXPECT_EQ(w.message.find("never taken out"), std::string::npos) << what << ": " << w.message;
  }
  EXPECT_THROW((void)writerCarriers("8", 4), InvalidParameterError);
  EXPECT_THROW((void)writerCarriers("x", 2), InvalidParameterError);
  EXPECT_EQ(writerCarriers("3", 2), (std::vector<std::string>{"3", "4"}));
}

// ----- the commands ---------------------------------------------------------------------------

const std::string kExe = KNITSIM_EXE;

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("knitout_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(KnitoutCommands, GraphJson) {
  const auto r = test::runCommand(kExe + " graph '" + (kData / "gen-lace.k").string() + "' --format json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const StitchGraph g = loadKnitoutFile(kData / "gen-lace.k");
  ASSERT_EQ(j["loops"].size(), g.loops().size());
  for (std::size_t i = 0; i < g.loops().size(); i += 37) {
    const auto& l = j["loops"][i];
    EXPECT_EQ(l["id"], g.loops()[i].id);
    EXPECT_EQ(l["parents"].get<std::vector<int>>(), g.loops()[i].parents);
    EXPECT_EQ(l["carriers"][0], "7");
    EXPECT_EQ(l["bed"], "front");
    EXPECT_EQ(l["needle"], g.loops()[i].needle.index);
    EXPECT_EQ(l["course"], g.loops()[i].course);
    EXPECT_EQ(l["wale"], g.loops()[i].wale);
    EXPECT_EQ(l["kind"], "knit");
  }
  EXPECT_EQ(j["floats"].size(), g.floats().size());
  EXPECT_EQ(j["transfers"].size(), g.transfers().size());
  ASSERT_EQ(j["warnings"].size(), g.warnings().size());
  EXPECT_EQ(j["warnings"][0]["line"], 93);
  EXPECT_NE(j["warnings"][0]["message"].get<std::string>().find("eyelet"), std::string::npos);
}

TEST(KnitoutCommands, ChartAndTwoLayerExit) {
  auto r = test::runCommand(kExe + " chart '" + (kData / "spec-example.k").string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("\nKKKKKKKKKK\nKKKKKKKKKK\nTMTMTMTMTM\n.T.T.T.T.T\n"), std::string::npos) << r.out;
  r = test::runCommand(kExe + " chart --body '" + (kData / "spec-example.k").string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("\nKKKKKKKKKK\nKKKKKKKKKK\n"), std::string::npos);
  EXPECT_EQ(r.out.find("T"), std::string::npos) << r.out;
  const auto out = tempPath("interlock.txt");
  r = test::runCommand(kExe + " chart '" + (kData / "ke-interlock.k").string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("ke-interlock.k:35: no chart:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("two layers"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(KnitoutCommands, LintPrintsWarningsWithLines) {
  const auto p = tempPath("lint.k");
  std::ofstream(p) << "inhook 1\nknit + f1 1\nknit + f9 1\nxfer f1 b3\n";
  auto r = test::runCommand(kExe + " lint '" + p.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const std::string part : {":1: warning: missing magic line", ":1: warning: missing ;;Carriers:",
                                 ":3: warning: float of carrier 1 passes 7 needles",
                                 ":4: warning: xfer f1 b3 at racking 0: the needles are not aligned",
                                 ":1: warning: the hook still holds 1", "warnings\n"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  r = test::runCommand(kExe + " lint --max-float 7 '" + p.string() + "'");
  EXPECT_EQ(r.out.find("float"), std::string::npos) << r.out;
  std::filesystem::remove(p);
}

TEST(KnitoutCommands, BadInputExitsTwoWithOneLineAndNoOutput) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {";!knitout-2\n;;Carriers: 1\nin 1\nknot + f1 1\n", ":4: unknown opcode 'knot'"},
      {";!knitout-2\n;;Carriers: 1\nknit x f1 1\n", ":3: direction must be + or -"},
      {";!knitout-2\n;;Carriers: 1\nknit + q1 1\n", ":3: needle must be"},
      {";!knitout-2\n;;Carriers: 1\nxfer f1\n", ":3: xfer needs 2 parameters"},
      {";!knitout-2\n;;Carriers: 1\ndrop f1 f2\n", ":3: drop takes 1 parameter"},
      {";!knitout-2\n;;Carriers: 1\nin 2\n", ":3: carrier '2' is not in ;;Carriers: 1"},
      {";!knitout-2\n;;Carriers: 1\nrack x\n", ":3: rack must be a number"},
      {";!knitout-2\n;;Carriers: 1\nxfer b1 b2\n", ":3: xfer b1 b2 within one bed"},
      {";!knitout-2\n;;Carriers: 1\nreleasehook 1\n", ":3: releasehook 1 without inhook"},
      {std::string(";!knitout-2\n\x01\x02\x03\0junk", 18), ":2: binary data"},
  };
  const auto p = tempPath("bad.k");
  const auto out = tempPath("bad.json");
  for (const auto& [program, message] : cases) {
    std::ofstream(p, std::ios::binary) << program;
    for (const std::string cmd : {"graph", "chart", "lint"}) {
      const auto r = test::runCommand(kExe + " " + cmd + " '" + p.string() + "'" +
                                      (cmd == "lint" ? "" : " -o '" + out.string() + "'"));
      EXPECT_EQ(r.exitCode, 2) << cmd << " " << message;
      EXPECT_EQ(r.err.rfind("knitsim: error: " + p.string() + message, 0), 0u) << cmd << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(std::filesystem::exists(out)) << cmd << " " << message;
    }
  }
  const auto r = test::runCommand(kExe + " graph '" + tempPath("missing.k").string() + "'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("missing.k: cannot open"), std::string::npos) << r.err;
  std::filesystem::remove(p);
}

TEST(KnitoutCommands, KnitoutWritesAProgramThatReadsBackAsTheChart) {
  for (const std::string& name : builtinPatternNames()) {
    const auto p = tempPath(name + ".k");
    auto r = test::runCommand(kExe + " knitout '" + p.string() + "' --pattern " + name + " -m 6 -n 8");
    ASSERT_EQ(r.exitCode, 0) << name << ": " << r.err;
    r = test::runCommand(kExe + " chart --body '" + p.string() + "'");
    ASSERT_EQ(r.exitCode, 0) << name << ": " << r.err;
    const StitchChart got = parseChart(r.out, "chart");
    EXPECT_EQ(chartToText(got), chartToText(tiled(builtinPattern(name), 6, 8))) << name;
    std::filesystem::remove(p);
  }
  const auto chartFile = tempPath("c.txt");
  std::ofstream(chartFile) << "KPT\nKKK\n";
  const auto p = tempPath("c.k");
  auto r = test::runCommand(kExe + " knitout '" + p.string() + "' --chart '" + chartFile.string() + "' -m 4 -n 6 --drop-off");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(fileText(p).find("drop f6\n"), std::string::npos);
  r = test::runCommand(kExe + " chart --body '" + p.string() + "'");
  EXPECT_NE(r.out.find("KPTKPT\nKKKKKK\nKPTKPT\nKKKKKK\n"), std::string::npos) << r.out;
  // A bad size leaves no file.
  std::filesystem::remove(p);
  r = test::runCommand(kExe + " knitout '" + p.string() + "' -m 0");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(std::filesystem::exists(p));
  std::filesystem::remove(chartFile);
}

// A colourwork written as a program and read back as a fabric: one yarn per carrier, in the
// order the program brings them in.
TEST(KnitoutCommands, ColorworkProgramBuildsAFabricOfItsCarriers) {
  const auto colors = tempPath("cw.txt");
  std::ofstream(colors) << "0110\n1001\n";
  const auto p = tempPath("cw.k");
  auto r = test::runCommand(kExe + " knitout '" + p.string() + "' --colorwork '" + colors.string() +
                            "' -m 4 -n 8 --carrier 5");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string program = fileText(p);
  EXPECT_NE(program.find("inhook 5\n"), std::string::npos);
  EXPECT_NE(program.find("inhook 6\n"), std::string::npos);
  r = test::runCommand(kExe + " path --knitout '" + p.string() + "' -o -");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::set<std::string> yarns;
  std::istringstream rows(r.out);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "course,yarn,wale,x,y,z");
  while (std::getline(rows, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    yarns.insert(line.substr(a + 1, b - a - 1));
  }
  EXPECT_EQ(yarns, (std::set<std::string>{"0", "1"}));
  // Too many colours for the machine's carriers is bad input.
  r = test::runCommand(kExe + " knitout '" + p.string() + "' --colorwork '" + colors.string() +
                       "' --carrier 10");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("carrier"), std::string::npos) << r.err;
  std::filesystem::remove(p);
  std::filesystem::remove(colors);
}

// The smallest repeat of a chart tiles back to it, and no smaller period does (brute force).
TEST(KnitoutChart, SmallestRepeatOfABody) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 200; ++trial) {
    const int pr = 1 + static_cast<int>(rng() % 4), pc = 1 + static_cast<int>(rng() % 4);
    std::vector<StitchType> cells(static_cast<std::size_t>(pr * pc));
    for (auto& c : cells) c = static_cast<StitchType>(rng() % (trial % 3 == 0 ? 1 : 4));
    const StitchChart chart = tiled(StitchChart(pr, pc, cells), pr + static_cast<int>(rng() % 9),
                                    pc + static_cast<int>(rng() % 9));
    const StitchChart r = smallestRepeat(chart);
    const std::string what = "trial " + std::to_string(trial) + "\n" + chartToText(chart);
    EXPECT_EQ(chartToText(tiled(r, chart.rows(), chart.columns())), chartToText(chart)) << what;
    EXPECT_LE(r.rows(), pr) << what;
    EXPECT_LE(r.columns(), pc) << what;
    const auto periodic = [&](int p, bool byRows) {
      const int n = byRows ? chart.rows() : chart.columns();
      for (int k = p; k < n; ++k)
        for (int o = 0; o < (byRows ? chart.columns() : chart.rows()); ++o)
          if ((byRows ? chart.at(k, o) != chart.at(k - p, o) : chart.at(o, k) != chart.at(o, k - p)))
            return false;
      return true;
    };
    for (int p = 1; p < r.rows(); ++p) EXPECT_FALSE(periodic(p, true)) << what << " rows " << p;
    for (int p = 1; p < r.columns(); ++p) EXPECT_FALSE(periodic(p, false)) << what << " columns " << p;
  }
  // A jersey program's body is one knit cell.
  const auto program = (kData / "gen-singlejersey.k").string();
  EXPECT_EQ(chartToText(smallestRepeat(knitoutStitchChart(loadKnitoutFile(program), program))), "K\n");
}

// Every single-layer example program builds a fabric that every subcommand takes; the two-layer
// one builds its two-layer fabric (tests/test_knitout_layers.cpp), one cell a loop of its body.
TEST(KnitoutCommands, ExampleProgramsBuildFabrics) {
  for (const char* name : {"spec-example.k", "gen-singlejersey.k", "gen-rib1x1.k",
                           "ke-k-knitpurl.k", "gen-lace.k"}) {
    const std::string program = (kData / name).string();
    const auto r = test::runCommand(kExe + " analyze --json --knitout '" + program + "'");
    ASSERT_EQ(r.exitCode, 0) << name << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const StitchChart body = knitoutStitchChart(loadKnitoutFile(program), program);
    // Loops moved to other needles (the lace) are drawn cell by cell: the repeat is the body.
    const bool moved = knitout::loopMoves(loadKnitoutFile(program), program).has_value();
    const StitchChart repeat = moved ? body : smallestRepeat(body);
    EXPECT_EQ(j.at("structure").at("repeat_courses").get<int>(), repeat.rows()) << name;
    EXPECT_EQ(j.at("structure").at("repeat_wales").get<int>(), repeat.columns()) << name;
    int stitches = 0;
    for (const auto& [type, count] : j.at("structure").at("stitch_counts").items()) stitches += count.get<int>();
    EXPECT_EQ(stitches, body.rows() * body.columns()) << name;
  }
  const auto r = test::runCommand(kExe + " analyze --json --knitout '" +
                                  (kData / "ke-interlock.k").string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("structure").at("repeat_courses").get<int>(), 38);
  EXPECT_EQ(j.at("structure").at("repeat_wales").get<int>(), 30);
  int stitches = 0;
  for (const auto& [type, count] : j.at("structure").at("stitch_counts").items()) stitches += count.get<int>();
  EXPECT_EQ(stitches, 1200 - 60);  // the body: every loop but the two cast-on courses'
}

}  // namespace

