#include "command_knitout.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <ostream>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/io/io.hpp"
#include "knitsim/stitch/knitout.hpp"

namespace knitsim::cli {

namespace {

using namespace knitsim::knitout;

void jsonString(std::ostream& out, std::string_view s) {
  out << '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out << '\\' << ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out << buf;
    } else {
      out << ch;
    }
  }
  out << '"';
}

void jsonNumber(std::ostream& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out << buf;
}

template <class T>
void jsonInts(std::ostream& out, const std::vector<T>& v) {
  out << '[';
  for (std::size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  out << ']';
}

void jsonCarriers(std::ostream& out, const StitchGraph& g, const std::vector<int>& cs) {
  out << '[';
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (i) out << ',';
    jsonString(out, g.carrierName(cs[i]));
  }
  out << ']';
}

const char* bedName(const Needle& n) {
  if (n.bed == Bed::Front) return n.slider ? "front-slider" : "front";
  return n.slider ? "back-slider" : "back";
}

// The graph as JSON, written as it goes: a large program's graph is not held twice.
void writeGraphJson(std::ostream& out, const StitchGraph& g, const std::string& source) {
  out << "{\n\"source\": ";
  jsonString(out, source);
  out << ",\n\"version\": ";
  if (g.headers().version) out << *g.headers().version; else out << "null";
  out << ",\n\"carriers\": [";
  for (std::size_t i = 0; i < g.headers().carriers.size(); ++i) {
    if (i) out << ',';
    jsonString(out, g.headers().carriers[i]);
  }
  out << "],\n\"gauge\": ";
  if (g.headers().gauge) jsonNumber(out, *g.headers().gauge); else out << "null";
  out << ",\n\"operations\": " << g.operations() << ",\n\"courses\": " << g.courses()
      << ",\n\"lowest_needle\": " << g.lowestNeedle() << ",\n\"highest_needle\": " << g.highestNeedle()
      << ",\n\"layers\": " << (g.twoLayerLine() ? 2 : 1) << ",\n\"loops\": [";
  bool first = true;
  for (const Loop& l : g.loops()) {
    out << (first ? "\n" : ",\n") << "{\"id\":" << l.id << ",\"kind\":\"" << toString(l.kind)
        << "\",\"carriers\":";
    first = false;
    jsonCarriers(out, g, l.carriers);
    out << ",\"bed\":\"" << bedName(l.needle) << "\",\"needle\":" << l.needle.index
        << ",\"course\":" << l.course << ",\"wale\":" << l.wale << ",\"parents\":";
    jsonInts(out, l.parents);
    out << ",\"face\":\""
        << (l.kind == LoopKind::Tuck ? "tuck" : l.needle.bed == Bed::Front ? "knit" : "purl")
        << "\",\"line\":" << l.line << ",\"stitch\":";
    jsonNumber(out, l.stitch);
    if (l.dropped) out << ",\"dropped\":true";
    out << '}';
  }
  out << "\n],\n\"floats\": [";
  first = true;
  for (const Float& f : g.floats()) {
    out << (first ? "\n" : ",\n") << "{\"carrier\":";
    first = false;
    jsonString(out, g.carrierName(f.carrier));
    out << ",\"from\":" << f.from << ",\"to\":" << f.to << ",\"from_position\":";
    jsonNumber(out, f.fromPosition);
    out << ",\"to_position\":";
    jsonNumber(out, f.toPosition);
    out << ",\"needles_passed\":" << f.needlesPassed << '}';
  }
  out << "\n],\n\"tucks\": ";
  jsonInts(out, g.tucks());
  out << ",\n\"transfers\": [";
  first = true;
  for (const Transfer& t : g.transfers()) {
    out << (first ? "\n" : ",\n") << "{\"line\":" << t.line << ",\"from\":\"" << toString(t.from)
        << "\",\"to\":\"" << toString(t.to) << "\",\"racking\":";
    first = false;
    jsonNumber(out, t.racking);
    out << ",\"loops\":";
    jsonInts(out, t.loops);
    out << ",\"aligned\":" << (t.aligned ? "true" : "false") << '}';
  }
  out << "\n],\n\"drops\": [";
  first = true;
  for (const Drop& d : g.drops()) {
    out << (first ? "\n" : ",\n") << "{\"line\":" << d.line << ",\"needle\":\"" << toString(d.needle)
        << "\",\"loops\":";
    first = false;
    jsonInts(out, d.loops);
    out << '}';
  }
  out << "\n],\n\"kickbacks\": [";
  first = true;
  for (const Kickback& k : g.kickbacks()) {
    out << (first ? "\n" : ",\n") << "{\"line\":" << k.line << ",\"carrier\":";
    first = false;
    jsonString(out, g.carrierName(k.carrier));
    out << ",\"needle\":\"" << toString(k.needle) << "\",\"side\":\""
        << (k.side == Direction::Plus ? '+' : '-') << "\"}";
  }
  out << "\n],\n\"yarn_order\": ";
  jsonCarriers(out, g, g.yarnOrder());
  out << ",\n\"warnings\": [";
  first = true;
  for (const Warning& w : g.warnings()) {
    out << (first ? "\n" : ",\n") << "{\"line\":" << w.line << ",\"message\":";
    first = false;
    jsonString(out, w.message);
    out << '}';
  }
  out << "\n]\n}\n";
}

struct KnitoutState {
  std::string input;
  std::string output = "-";
  std::string format = "json";
  bool body = false;
  int maxFloat = 5;
  // knitout
  std::string pattern;
  std::string chartPath;
  std::string colorworkPath;
  int courses = 20;
  int wales = 20;
  bool dropOff = false;
  bool noHook = false;
  std::string carrier = "3";
  double gauge = 15;
  std::string jacquard;
};

}  // namespace

void addKnitoutCommands(CLI::App& app, Action& action) {
  // graph
  {
    auto state = std::make_shared<KnitoutState>();
    CLI::App& cmd = *app.add_subcommand(
        "graph", "The stitch graph a knitout program knits: loops, floats, transfers, warnings");
    cmd.add_option("FILE.k", state->input, "knitout program")->required();
    cmd.add_option("--format", state->format, "output format")
        ->check(CLI::IsMember({"json"}))
        ->capture_default_str();
    cmd.add_option("--max-float", state->maxFloat, "warn about floats past more needles")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    cmd.add_option("-o,--output", state->output, "output file, written atomically; - is stdout")
        ->option_text("FILE");
    cmd.callback([state, &action] {
      action = [state] {
        const StitchGraph g = loadKnitoutFile(state->input, ReadOptions{state->maxFloat});
        writeOutput(state->output, [&](std::ostream& out) { writeGraphJson(out, g, state->input); });
      };
    });
  }
  // chart
  {
    auto state = std::make_shared<KnitoutState>();
    CLI::App& cmd = *app.add_subcommand(
        "chart", "The fabric of a single-layer knitout program as a chart (K P T M, . no stitch)");
    cmd.add_option("FILE.k", state->input, "knitout program")->required();
    cmd.add_flag("--body", state->body, "leave out the cast-on and bind-off courses");
    cmd.add_option("-o,--output", state->output, "output file, written atomically; - is stdout")
        ->option_text("FILE");
    cmd.callback([state, &action] {
      action = [state] {
        const StitchGraph g = loadKnitoutFile(state->input);
        const std::string text = chartCommandText(g, state->input, state->body);
        writeOutput(state->output, [&](std::ostream& out) { out << text; });
      };
    });
  }
  // lint
  {
    auto state = std::make_shared<KnitoutState>();
    CLI::App& cmd = *app.add_subcommand(
        "lint", "Warnings about a knitout program, with line numbers");
    cmd.add_option("FILE.k", state->input, "knitout program")->required();
    cmd.add_option("--max-float", state->maxFloat, "warn about floats past more needles")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    cmd.callback([state, &action] {
      action = [state] {
        const StitchGraph g = loadKnitoutFile(state->input, ReadOptions{state->maxFloat});
        for (const Warning& w : g.warnings())
          std::cout << state->input << ':' << w.line << ": warning: " << w.message << '\n';
        std::cout << g.warnings().size() << (g.warnings().size() == 1 ? " warning\n" : " warnings\n");
      };
    });
  }
  // knitout
  {
    auto state = std::make_shared<KnitoutState>();
    CLI::App& cmd = *app.add_subcommand(
        "knitout", "A V-bed knitout program that knits a chart or built-in pattern");
    cmd.add_option("OUT.k", state->output, "program to write (atomically); - is stdout")->required();
    auto* pattern = cmd.add_option("--pattern", state->pattern, "built-in pattern")
                        ->option_text("NAME");
    auto* chart = cmd.add_option("--chart", state->chartPath, "chart file (K P T M rows)")
                      ->option_text("FILE");
    pattern->excludes(chart);
    auto* colorwork = cmd.add_option("--colorwork", state->colorworkPath,
                                     "colour chart (.txt digits or .png): one carrier per colour, "
                                     "from --carrier on")
                          ->option_text("FILE");
    cmd.add_option("--jacquard", state->jacquard,
                   "a double-bed jacquard of the colour chart, with this backing on the back bed")
        ->check(CLI::IsMember({"birdseye", "ladder"}))
        ->needs(colorwork)
        ->option_text("birdseye|ladder");
    cmd.add_option("-m,--courses", state->courses, "courses of the body")->capture_default_str();
    cmd.add_option("-n,--wales", state->wales, "wales (needles f1..fn)")->capture_default_str();
    cmd.add_flag("--drop-off", state->dropOff, "drop the loops off instead of binding off");
    cmd.add_flag("--no-hook", state->noHook,
                 "bring the yarn in and out with in/out (machines without an inserting hook)");
    cmd.add_option("--carrier", state->carrier, "the yarn carrier")->capture_default_str();
    cmd.add_option("--gauge", state->gauge, ";;Gauge: header, needles per inch")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd.callback([state, &action] {
      action = [state] {
        const std::string text =
            knitoutProgramText(state->pattern, state->chartPath, state->colorworkPath,
                               state->courses, state->wales,
                               !state->dropOff, !state->noHook, state->carrier, state->gauge,
                               state->jacquard);
        writeOutput(state->output, [&](std::ostream& out) { out << text; });
      };
    });
  }
}

}  // namespace knitsim::cli
