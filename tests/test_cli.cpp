// The knitsim executable run as a process: what it prints, its exit codes and its messages.

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "knitsim/geometry/nurbs.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

namespace knitsim {
namespace {

namespace fs = std::filesystem;
using test::ProcessResult;

ProcessResult knitsim(const std::string& args) {
  return test::runCommand(std::string("'") + KNITSIM_EXE + "' " + args);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string describe(const ProcessResult& r) {
  return "exit " + std::to_string(r.exitCode) + "\nstdout: " + r.out.substr(0, 300) +
         "\nstderr: " + r.err;
}

// Each test file's scratch folders carry its own prefix.
class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("knitsim_cli") {}
};

TEST(Cli, PointsIsTableIInIdOrder) {
  const auto r = knitsim("points -W 2 -H 3 -T 0.5 --origin 1,2,3");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto rows = lines(r.out);
  ASSERT_EQ(rows.size(), 18u);
  EXPECT_EQ(rows[0], "id,x,y,z");
  EXPECT_EQ(rows[1], "0,1,2,3");
  EXPECT_EQ(rows[9], "8,3,2,3");  // P8 = origin + (W, 0, 0)
  // P12 = (0.2190·W, 0.9230·H, T·sin(0.9230π)) + origin
  double x = 0, y = 0, z = 0;
  int id = 0;
  ASSERT_EQ(std::sscanf(rows[13].c_str(), "%d,%lf,%lf,%lf", &id, &x, &y, &z), 4);
  EXPECT_EQ(id, 12);
  EXPECT_NEAR(x, 1 + 0.2190 * 2, 1e-12);
  EXPECT_NEAR(y, 2 + 0.9230 * 3, 1e-12);
  EXPECT_NEAR(z, 3 + 0.5 * std::sin(0.9230 * M_PI), 1e-12);
}

// The curve JSON holds enough to evaluate each course independently: rebuild the curve from the
// file and check it meets every data point at its parameter.
TEST(Cli, CurveJsonIsSelfContained) {
  const auto r = knitsim("curve --format json -m 3 -n 4 -C 0.5");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["courses"].size(), 3u);
  for (const auto& course : doc["courses"]) {
    EXPECT_EQ(course["degree"], 3);
    const auto& data = course["data_points"];
    const auto& params = course["data_parameters"];
    ASSERT_EQ(data.size(), 16u * 4 + 1);
    ASSERT_EQ(params.size(), data.size());
    std::vector<Vec3> ctrl;
    for (const auto& p : course["control_points"]) ctrl.emplace_back(p[0], p[1], p[2]);
    const NurbsCurve c(3, course["knots"].get<std::vector<double>>(), ctrl,
                       course["weights"].get<std::vector<double>>());
    for (size_t k = 0; k < data.size(); ++k) {
      const Vec3 q(data[k][0], data[k][1], data[k][2]);
      EXPECT_LT((c.point(params[k].get<double>()) - q).norm(), 1e-9) << "course "
                                                                     << course["course"] << " k " << k;
    }
    EXPECT_NEAR(data[0][1].get<double>(), 0.5 * course["course"].get<double>(), 1e-12);
  }
}

TEST(Cli, PathSamplesEveryCourse) {
  const auto r = knitsim("path -m 2 -n 3 --samples-per-loop 10");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  const auto rows = lines(r.out);
  ASSERT_EQ(rows.size(), 1u + 2u * (3u * 10u + 1u));
  EXPECT_EQ(rows[0], "course,yarn,wale,x,y,z");
  EXPECT_EQ(rows[1].substr(0, 6), "0,0,0,");
  EXPECT_EQ(rows.back().substr(0, 6), "1,0,2,");  // the last sample is P0 of wale 3, on wale 2
}

TEST(Cli, SpecFileAndOverrides) {
  TempDir dir;
  const auto spec = dir.file("spec.json", R"({"loop_width": 2, "courses": 2, "wales": 1})");
  auto r = knitsim("points --spec '" + spec.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_EQ(lines(r.out)[9], "8,2,0,0");
  r = knitsim("points --spec '" + spec.string() + "' -W 3");  // the command line wins
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_EQ(lines(r.out)[9], "8,3,0,0");
}

TEST(Cli, OutputFileIsWrittenWholeOrNotAtAll) {
  TempDir dir;
  const fs::path out = dir.path() / "points.csv";
  auto r = knitsim("points -o '" + out.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_EQ(lines(test::readFile(out)).size(), 18u);
  EXPECT_TRUE(r.out.empty());
  r = knitsim("points -o '" + (dir.path() / "missing" / "p.csv").string() + "'");
  EXPECT_EQ(r.exitCode, 1) << describe(r);
  EXPECT_FALSE(fs::exists(dir.path() / "missing"));
  // Only the one finished file is left in the folder: no temporaries.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Cli, HelpAndVersion) {
  auto r = knitsim("--version");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("knitsim 0."), std::string::npos) << r.out;
  for (const char* cmd : {"points", "curve", "path"}) {
    r = knitsim(std::string(cmd) + " --help");
    EXPECT_EQ(r.exitCode, 0) << cmd;
    EXPECT_NE(r.out.find("--loop-width"), std::string::npos) << cmd;
    EXPECT_NE(r.out.find("--spec"), std::string::npos) << cmd;
  }
}

struct BadInput {
  std::string args;
  std::string mustMention;  // the field the one-line message names
};

// Each bad input: exit 2, nothing on stdout, one line on stderr that names the field.
TEST(Cli, BadInputGetsOneClearLine) {
  TempDir dir;
  const std::string truncated = dir.file("truncated.json", R"({"loop_width": 0.)").string();
  const std::string notObject = dir.file("array.json", "[1, 2, 3]").string();
  const std::string notJson = dir.file("text.json", "loop_width: 1").string();
  const std::string typo = dir.file("typo.json", R"({"loop_widht": 1})").string();
  const std::string wrongType = dir.file("type.json", R"({"wales": "ten"})").string();
  const std::string empty = dir.file("empty.json", "").string();
  const std::vector<BadInput> cases = {
      {"points -W 0", "loop_width"},
      {"points -W -1", "loop_width"},
      {"points -H nan", "loop_height"},
      {"points -d inf", "yarn_diameter"},
      {"points -T abc", "thickness"},
      {"points -C ''", "course_spacing"},
      {"curve -m 0", "courses"},
      {"curve -m 2.5", "courses"},
      {"curve -n -4", "wales"},
      {"curve -n 100001", "wales"},
      {"path -m 100000 -n 100000", "courses"},
      {"points --origin 1,2", "origin"},
      {"points --origin 1,2,x", "origin"},
      {"points --frobnicate", "--frobnicate"},
      {"points --colors red", "colors"},
      {"path --samples-per-loop 0", "--samples-per-loop"},
      {"curve --format xml", "--format"},
      {"points --spec '" + (dir.path() / "missing.json").string() + "'", "missing.json"},
      {"points --spec '" + dir.path().string() + "'", "directory"},
      {"points --spec '" + truncated + "'", "not valid JSON"},
      {"points --spec '" + notObject + "'", "JSON object"},
      {"points --spec '" + notJson + "'", "not valid JSON"},
      {"points --spec '" + empty + "'", "not valid JSON"},
      {"points --spec '" + typo + "'", "loop_widht"},
      {"points --spec '" + wrongType + "'", "wales"},
      {"", "subcommand"},
      {"knit", "knit"},
      // Finite but outside the model's range.
      {"points -W 1e308", "loop_width"},
      {"points -H 1e308", "loop_height"},
      {"analyze -C 0.001 -m 500 -n 2", "course_spacing"},  // was exit 1: the clearance reach
      {"points --origin 1e308,1e308,1e308", "origin"},
      {"points --yarn-count 1e-300Ne", "yarn_count"},
      {"points -L 1e308", "stitch_length"},
      {"points --spec '" + dir.file("big.json", R"({"loop_width": 1e400})").string() + "'",
       "loop_width"},
      // Conflicts (item 15).
      {"points --yarn-count 30Ne --yarn-tex 20", "yarn_tex"},
      {"points --yarn-count 30Ne --yarn-tex 20", "yarn_count"},
      {"export '" + (dir.path() / "a.ply").string() + "' --aspect 3", "aspect"},
      // Values the flag parser aborted on.
      {"points --relax=json", "relax"},
      {"points --relax=99999999999999999999", "relax"},
      // The option as the user wrote it, with its range (item 6).
      {"render '" + (dir.path() / "a.png").string() + "' --msaa 0", "--msaa:"},
      {"render '" + (dir.path() / "a.png").string() + "' --width 1e4", "--width: must be a whole number, got '1e4'"},
      {"export '" + (dir.path() / "a.ply").string() + "' --samples-per-loop 99999999999", "from 4 to 4096"},
      // Misspellings.
      {"anlyze", "did you mean 'analyze'"},
      {"points --stich-length 3", "did you mean --stitch-length"},
      {"points --stich-length=3", "--stich-length"},
      {"points --yarn-count 30 Ne", "not expected"},
      {"points --spec /dev/zero", "not a regular file"},
      {"points --spec '" + dir.file("deep.json", R"({"loop_width": )" + std::string(100000, '[') +
                                                     std::string(100000, ']') + "}").string() + "'",
       "nests"},
  };
  for (const BadInput& c : cases) {
    const auto r = knitsim(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << describe(r);
    EXPECT_TRUE(r.out.empty()) << c.args << "\n" << describe(r);
    EXPECT_EQ(lines(r.err).size(), 1u) << c.args << "\n" << describe(r);
    EXPECT_NE(r.err.find(c.mustMention), std::string::npos) << c.args << "\n" << describe(r);
    EXPECT_EQ(r.err.find("terminate"), std::string::npos) << c.args;
    EXPECT_LT(r.err.size(), 700u) << c.args << "\n" << describe(r);
  }
  // Nothing was written by the refused exports and renders.
  EXPECT_FALSE(fs::exists(dir.path() / "a.ply"));
  EXPECT_FALSE(fs::exists(dir.path() / "a.png"));
}

// `--relax=false` and `--relax=0` mean what they say.
TEST(Cli, RelaxFlagTakesItsValue) {
  for (const char* off : {"--relax=false", "--relax=0", "--relax=no", "--relax=off"}) {
    const auto r = knitsim(std::string("analyze --json -m 2 -n 2 ") + off);
    ASSERT_EQ(r.exitCode, 0) << off << "\n" << describe(r);
    EXPECT_TRUE(nlohmann::json::parse(r.out)["relaxation"].is_null()) << off;
  }
}

// The same messages, one line each, whatever the text.
TEST(Cli, HostileTextGivesOneEscapedLine) {
  TempDir dir;
  const std::string huge(100000, '7');
  const std::vector<std::string> cases = {
      "points -W \"$(printf '1\\n2')\"",
      "points --relaxation-state \"$(printf 'dry\\nrelaxed\\377')\"",
      "points -W " + huge,
      "points --yarn-count \"$(printf '30\\377Ne')\"",
      "points --colors \"$(printf '#\\n\\n\\n')\"",
      "\"$(printf 'ana\\nlyze')\"",
      "points \"$(printf -- '--\\377\\n')\"",
      "points --spec '" + dir.file("key.json", "{\"loop\\nwidth\": 1}").string() + "'",
      "points --spec '" + dir.file("utf.json", "{\"relaxation_state\": \"\xff\"}").string() + "'",
      "points --spec '" + dir.file("long.json", "{\"loop_width\": \"" + std::string(1 << 20, 'x') + "\"}").string() + "'",
  };
  for (const std::string& args : cases) {
    const auto r = knitsim(args);
    const std::string shown = args.substr(0, 120);
    EXPECT_EQ(r.exitCode, 2) << shown << "\n" << describe(r).substr(0, 600);
    EXPECT_EQ(lines(r.err).size(), 1u) << shown << "\n" << r.err.substr(0, 600);
    EXPECT_LT(r.err.size(), 700u) << shown;
    EXPECT_EQ(r.err.find('\xff'), std::string::npos) << shown;
    EXPECT_EQ(r.err.find('\r'), std::string::npos) << shown;
  }
}

// A FIFO as --spec is refused at once instead of waiting for a writer, and - is
// standard input.
TEST(Cli, SpecFromAFifoOrStandardInput) {
  TempDir dir;
  const fs::path fifo = dir.path() / "spec.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto r = knitsim("points --spec '" + fifo.string() + "'");
  EXPECT_EQ(r.exitCode, 2) << describe(r);
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  const fs::path spec = dir.file("w.json", R"({"loop_width": 2, "wales": 1, "courses": 1})");
  r = test::runCommand("sh -c \"'" + std::string(KNITSIM_EXE) + "' points --spec - < '" +
                       spec.string() + "'\"");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_EQ(lines(r.out)[9], "8,2,0,0");
}

// Mills' yarn counts and lengths with their unit.
TEST(Cli, YarnCountsAndLengthsAsWritten) {
  const auto json = [](const std::string& args) {
    const auto r = knitsim("analyze --json -m 2 -n 2 " + args);
    EXPECT_EQ(r.exitCode, 0) << args << "\n" << describe(r);
    return r.exitCode == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  };
  const auto plied = json("--yarn-count 2/30Nm -L 2.8mm");
  const auto resultant = json("--yarn-count 15Nm -L 2.8");
  EXPECT_NEAR(plied.value("yarn_tex", 0.0), 1000.0 / 15.0, 1e-9);
  EXPECT_NEAR(plied.value("areal_density_gsm", 0.0), resultant.value("areal_density_gsm", 1.0), 1e-9);
  EXPECT_NEAR(json("--yarn-count 30/1Ne").value("yarn_tex", 0.0), 590.5 / 30.0, 1e-9);
  EXPECT_NEAR(json("--yarn-count 150D").value("yarn_tex", 0.0), 150.0 / 9.0, 1e-9);
  EXPECT_NEAR(json("-W 0.074cm").value("loop_width_mm", 0.0), 0.74, 1e-12);
  const auto help = knitsim("analyze --help");
  EXPECT_NE(help.out.find("2/30Nm"), std::string::npos);
  EXPECT_NE(help.out.find("2.8mm"), std::string::npos);
}

// The defaults are a 20 tex jersey, so their GSM is known.
TEST(Cli, DefaultsReportTheirAreaDensity) {
  const auto r = knitsim("analyze --json");
  ASSERT_EQ(r.exitCode, 0) << describe(r);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["areal_density_gsm"].is_number()) << r.out;
  EXPECT_NEAR(j["areal_density_gsm"].get<double>(), 136.0, 3.0);
  EXPECT_NEAR(j["yarn_tex"].get<double>(), 20.0, 1e-12);
  EXPECT_NEAR(j["yarn_diameter_mm"].get<double>(), 0.16, 1e-12);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// analyse, --colours and --fiber-density are accepted; an implausible fabric is warned about.
TEST(Cli, AliasesAndWarnings) {
  auto r = knitsim("analyse -m 2 -n 2");
  EXPECT_EQ(r.exitCode, 0) << describe(r);
  r = knitsim("points --colours '#ff0000' --fiber-density 1.3 --yarn-count 20tex");
  EXPECT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = knitsim("points -L 29");
  EXPECT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_NE(r.err.find("knitsim: warning: tightness_factor"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
  r = knitsim("points -L 2.8");
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// The course JSON is written a course at a time: a fabric whose JSON tree would not fit in the
// memory allowed still streams out. The tree took about 2 KB a loop.
TEST(Cli, CurveJsonStreams) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit allows";
#else
  // About 550 MB of text from 200 000 loops, under a limit the whole tree (about 1 GB) passes.
  const auto r = test::runCommand("sh -c \"ulimit -v 500000; '" + std::string(KNITSIM_EXE) +
                                  "' curve --format json -m 200 -n 1000 >/dev/null && echo written\"");
  EXPECT_EQ(r.exitCode, 0) << describe(r);
  EXPECT_EQ(r.out, "written\n") << describe(r);
#endif
}

TEST(Cli, SpecKeyTypoSuggestsTheKey) {
  TempDir dir;
  const auto r = knitsim("points --spec '" + dir.file("t.json", R"({"thicknes": 1})").string() + "'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("did you mean 'thickness'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace knitsim
