#include "command_plan.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "fabric_options.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/io/io.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/spec/spec.hpp"

namespace knitsim::cli {

namespace {

std::string fixed(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

std::vector<std::string> splitOn(const std::string& text, char sep) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, sep)) items.push_back(item);
  if (!text.empty() && text.back() == sep) items.emplace_back();
  return items;
}

// "A,B,C" or "START:STOP:STEP" (STOP included): numbers for --gauges, --diameters,
// --stitch-lengths.
std::vector<double> parseNumberList(const std::string& field, const std::string& text) {
  std::vector<double> values;
  const auto parts = splitOn(text, ':');
  if (parts.size() == 3) {
    const double start = parseFiniteNumber(field, parts[0]);
    const double stop = parseFiniteNumber(field, parts[1]);
    const double step = parseFiniteNumber(field, parts[2]);
    if (step <= 0.0 || stop < start)
      throw InvalidParameterError(field, "START:STOP:STEP needs STEP > 0 and STOP >= START, got '" +
                                             text + "'");
    const double n = std::floor((stop - start) / step + 1e-9) + 1.0;
    if (n > 10000) throw InvalidParameterError(field, "at most 10000 values, got '" + text + "'");
    for (long k = 0; k < static_cast<long>(n); ++k)
      values.push_back(start + static_cast<double>(k) * step);
  } else if (parts.size() == 1) {
    for (const std::string& item : splitOn(text, ',')) values.push_back(parseFiniteNumber(field, item));
  } else {
    throw InvalidParameterError(field, "must be A,B,C or START:STOP:STEP, got '" + text + "'");
  }
  if (values.empty()) throw InvalidParameterError(field, "no values in '" + text + "'");
  return values;
}

// "24Ne,30Ne" or "20Ne:40Ne:2" (START and STOP in one system, STEP in that system).
std::vector<YarnCount> parseCountList(const std::string& text) {
  std::vector<YarnCount> counts;
  const auto parts = splitOn(text, ':');
  if (parts.size() == 3) {
    const YarnCount start = parseYarnCount(parts[0]);
    const YarnCount stop = parseYarnCount(parts[1]);
    const double step = parseFiniteNumber("counts", parts[2]);
    if (start.system != stop.system || step <= 0.0 || stop.value < start.value)
      throw InvalidParameterError("counts", "START:STOP:STEP needs START and STOP in one system, "
                                            "STEP > 0 and STOP >= START, got '" + text + "'");
    const double n = std::floor((stop.value - start.value) / step + 1e-9) + 1.0;
    if (n > 1000) throw InvalidParameterError("counts", "at most 1000 counts, got '" + text + "'");
    for (long k = 0; k < static_cast<long>(n); ++k)
      counts.push_back({start.value + static_cast<double>(k) * step, start.system});
  } else if (parts.size() == 1) {
    for (const std::string& item : splitOn(text, ',')) counts.push_back(parseYarnCount(item));
  } else {
    throw InvalidParameterError("counts", "must be A,B,C or START:STOP:STEP, got '" + text + "'");
  }
  if (counts.empty()) throw InvalidParameterError("counts", "no counts in '" + text + "'");
  return counts;
}

void row(std::ostream& out, const std::string& name, const std::string& value,
         const std::string& unit = "") {
  char line[200];
  std::snprintf(line, sizeof line, "%-24s %14s  %s", name.c_str(), value.c_str(), unit.c_str());
  std::string text(line);
  while (!text.empty() && text.back() == ' ') text.pop_back();
  out << text << '\n';
}

struct PlanState {
  FabricOptions fabric;
  std::string output = "-";
  bool json = false;
  bool csv = false;
  std::string constants;
  std::string counts, gauges, diameters, stitchLengths, tightness = "1.0:1.9";
  std::string targetGsm, gsmTolerance = "5", targetWidth, widthTolerance = "2.5";
  std::string maxShrinkageLength, maxShrinkageWidth, targetState = "fully-relaxed";
  bool tubular = false;
  std::size_t limit = 20;
  std::string render;
};

std::optional<double> optionalNumber(const std::string& field, const std::string& text) {
  if (text.empty()) return std::nullopt;
  return parseFiniteNumber(field, text);
}

void writePlanTable(std::ostream& out, const PlanResult& r, const PlanTargets& t) {
  out << (r.possible ? "possible" : "impossible") << ": " << r.evaluated
      << " knittable candidates, targets in the " << toString(t.state) << " state";
  if (!r.possible)
    out << "; none meets every target, the nearest achievable are listed";
  out << "\n\n";
  char line[320];
  std::snprintf(line, sizeof line, "%4s %-8s %6s %6s %5s %8s %7s %7s %7s %7s %7s %6s  %s\n", "rank",
                "count", "tex", "gauge", "dia", "L mm", "TF", "g/m²", "open cm", "len %", "wid %",
                "kg/h", "meets targets");
  out << line;
  int rank = 1;
  for (const PlanCandidate& c : r.candidates) {
    const std::string meets = c.meetsTargets ? "yes" : "no: " + c.misses;
    std::snprintf(line, sizeof line,
                  "%4d %-8s %6.2f %6.4g %5.4g %8.3f %7.3f %7.1f %7.1f %7.2f %7.2f %6.2f  %s\n",
                  rank++, toString(c.count).c_str(), c.yarnTex, c.gauge, c.diameter,
                  c.stitchLengthMm, c.tightnessFactor, c.arealDensityGsm, c.openWidthCm,
                  c.shrinkageLengthPct, c.shrinkageWidthPct, c.productionKgPerHour, meets.c_str());
    out << line;
  }
}

RelaxationState relaxationFor(FabricState s) {
  switch (s) {
    case FabricState::WetRelaxed: return RelaxationState::WetRelaxed;
    case FabricState::FullyRelaxed: return RelaxationState::FullyRelaxed;
    default: return RelaxationState::DryRelaxed;  // greige: the geometry of the dry state
  }
}

void renderBest(const PlanState& s, const FabricSpec& base, const PlanCandidate& best,
                const PlanTargets& targets, const DimensionalConstants& constants) {
  FabricSpec spec = base;
  spec.stitchLength = best.stitchLengthMm;
  spec.yarnCount = best.count;
  spec.machine.gauge = best.gauge;
  spec.machine.diameter = best.diameter;
  spec.relaxationState = relaxationFor(targets.state);
  for (const char* key : {"loop_width", "loop_height", "course_spacing", "yarn_diameter"})
    spec.explicitKeys.erase(std::string(key));
  spec = applyConstantsToGeometry(resolveFabricSpec(spec), constants);
  spec.validate();
  const Fabric fabric = s.fabric.build(spec);
  render::OffscreenRenderer renderer;
  render::RenderOptions options;
  const render::Rendering r = renderer.render(fabric, options);
  render::writePng(s.render, r.image);
}

void runPlan(const PlanState& s) {
  if (!s.render.empty()) {
    const auto ext = std::filesystem::path(s.render).extension().string();
    if (ext != ".png" && ext != ".PNG")
      throw InvalidParameterError("render", "the picture is written as PNG: name a .png file, "
                                            "got '" + s.render + "'");
  }
  const FabricSpec base = s.fabric.resolve();
  const DimensionalConstants constants = loadDimensionalConstants(s.constants);
  PlanRequest req;
  PlanTargets& t = req.targets;
  t.gsm = optionalNumber("target_gsm", s.targetGsm);
  t.gsmTolerance = parseFiniteNumber("gsm_tolerance", s.gsmTolerance);
  t.widthCm = optionalNumber("target_width", s.targetWidth);
  t.widthToleranceCm = parseFiniteNumber("width_tolerance", s.widthTolerance);
  t.widthTubular = s.tubular;
  t.maxShrinkageLengthPct = optionalNumber("max_shrinkage_length", s.maxShrinkageLength);
  t.maxShrinkageWidthPct = optionalNumber("max_shrinkage_width", s.maxShrinkageWidth);
  t.state = parseFabricState(s.targetState, "target_state");
  t.validate();
  if (!t.gsm && !t.widthCm && !t.maxShrinkageLengthPct && !t.maxShrinkageWidthPct)
    throw InvalidParameterError("target_gsm", "give at least one target: --target-gsm, "
                                              "--target-width, --max-shrinkage-length or "
                                              "--max-shrinkage-width");
  if (!s.counts.empty()) req.counts = parseCountList(s.counts);
  else if (base.yarnCount) req.counts = {*base.yarnCount};
  else
    throw InvalidParameterError("yarn_count", "give the yarn: --yarn-count 30Ne, or --counts to "
                                              "choose among several");
  req.gauges = s.gauges.empty() ? std::vector<double>{base.machine.gauge}
                                : parseNumberList("gauges", s.gauges);
  req.diameters = s.diameters.empty() ? std::vector<double>{base.machine.diameter}
                                      : parseNumberList("diameters", s.diameters);
  if (!s.stitchLengths.empty()) req.stitchLengthsMm = parseNumberList("stitch_lengths", s.stitchLengths);
  const auto tf = splitOn(s.tightness, ':');
  if (tf.size() != 2)
    throw InvalidParameterError("tightness_range", "must be MIN:MAX, got '" + s.tightness + "'");
  req.minTightness = parseFiniteNumber("tightness_range", tf[0]);
  req.maxTightness = parseFiniteNumber("tightness_range", tf[1]);
  req.machine = base.machine;
  for (const double g : req.gauges) {
    MachineSpec m = base.machine;
    m.gauge = g;
    m.validate();
  }
  for (const double d : req.diameters) {
    MachineSpec m = base.machine;
    m.diameter = d;
    m.validate();
  }
  req.fibre = base.fibre ? *base.fibre : Fibre{"cotton", base.fibreDensity, 0.085};
  req.fibre.density = base.fibreDensity;
  req.limit = s.limit;
  const PlanResult result = planFabric(req, constants);
  writeOutput(s.output, [&](std::ostream& out) {
    if (s.json) out << planToJson(result).dump(2) << '\n';
    else if (s.csv) writePlanCsv(out, result);
    else writePlanTable(out, result, t);
  });
  if (!s.render.empty()) {
    if (result.candidates.empty())
      throw InvalidParameterError("render", "no knittable candidate to render");
    renderBest(s, base, result.candidates.front(), t, constants);
  }
}

}  // namespace

void writeEngineeringTable(std::ostream& out, const EngineeringAnalysis& a) {
  const EngineeringInputs& in = a.inputs;
  const MachineSpec& m = in.machine;
  std::string machine = toString(m.type) + ", gauge " + fixed(m.gauge, 0);
  if (m.type == MachineType::Circular) machine += ", " + fixed(m.diameter, 1) + "\" diameter";
  machine += ", " + fixed(m.feeders, 0) + " feeders, " + fixed(m.rpm, 1) + " rpm at " +
             fixed(100.0 * m.efficiency, 0) + " %";
  out << '\n';
  row(out, "fabric engineering", "", machine + "; constants: " + a.constantsSource);
  row(out, "  fibre", in.fibre.name, "density " + fixed(in.fibre.density, 3) + " g/cm³, regain " +
                                         fixed(100.0 * in.fibre.moistureRegain, 1) + " %");
  row(out, "  needles", std::to_string(a.needles));
  row(out, "  courses per revolution", std::to_string(a.coursesPerRevolution));
  row(out, "  tightness factor", fixed(a.tightnessFactor, 3), "√tex / l[mm]");
  row(out, "  production", fixed(a.productionKgPerHour, 2), "kg/h");
  row(out, "  yarn per course", fixed(a.yarnPerCourseM, 3), "m");
  row(out, "  yarn per kg of fabric", fixed(a.yarnPerKgM, 0), "m");
  char line[200];
  std::snprintf(line, sizeof line, "  %-22s %14s %14s %14s %14s\n", "state", "greige",
                "dry-relaxed", "wet-relaxed", "fully-relaxed");
  out << line;
  const auto stateRow = [&](const char* name, auto get, int digits) {
    std::string text = "  ";
    char cell[64];
    std::snprintf(cell, sizeof cell, "%-22s", name);
    text += cell;
    for (const StateOutputs& o : a.states) {
      const std::optional<double> v = get(o);
      std::snprintf(cell, sizeof cell, " %14s", v ? fixed(*v, digits).c_str() : "-");
      text += cell;
    }
    out << text << '\n';
  };
  using O = const StateOutputs&;
  stateRow("courses per cm", [](O o) { return std::optional(o.coursesPerCm); }, 2);
  stateRow("wales per cm", [](O o) { return std::optional(o.walesPerCm); }, 2);
  stateRow("tubular width cm", [](O o) { return o.tubularWidthCm; }, 1);
  stateRow("open width cm", [](O o) { return std::optional(o.openWidthCm); }, 1);
  stateRow("areal density g/m²", [](O o) { return std::optional(o.arealDensityGsm); }, 1);
  stateRow("  oven dry g/m²", [](O o) { return std::optional(o.arealDensityOvenDryGsm); }, 1);
  stateRow("metres per kg", [](O o) { return std::optional(o.metresPerKg); }, 2);
  stateRow("production m/h", [](O o) { return std::optional(o.productionMPerHour); }, 1);
  stateRow("length shrinkage %", [](O o) { return std::optional(o.shrinkageLengthPct); }, 2);
  stateRow("width shrinkage %", [](O o) { return std::optional(o.shrinkageWidthPct); }, 2);
  out << "  (shrinkage from greige to each state; analysed state: " << toString(in.state) << ")\n";
  for (std::size_t i = 0; i + 1 < kFabricStateCount; ++i) {
    const Shrinkage sh = shrinkageBetween(a.states[i], a.states[i + 1]);
    row(out, "  " + shortName(sh.from) + " -> " + shortName(sh.to),
        fixed(sh.lengthPct, 2) + " / " + fixed(sh.widthPct, 2), "% length / width shrinkage");
  }
}

void SweepCommandOptions::addTo(CLI::App& command) {
  command
      .add_option("--sweep", axes,
                  "KEY=START:STOP:STEP or KEY=A,B,C (repeatable): one CSV (or --json) row of the "
                  "engineering outputs per combination, no geometry; at most 100000 rows")
      ->option_text("KEY=VALUES")
      ->group("Sweep");
  command
      .add_option("--sweep-slice", slice,
                  "I/N: only the I-th (0-based) of N contiguous slices of the rows, for GNU "
                  "parallel or a Slurm array; the row column keeps the global index")
      ->option_text("I/N")
      ->group("Sweep");
  command.add_option("--threads", threads, "threads for the sweep (0: every core)")
      ->group("Sweep");
}

void SweepCommandOptions::run(const FabricSpec& base, const DimensionalConstants& constants,
                              const std::string& output, bool json) const {
  std::vector<SweepAxis> parsed;
  for (const std::string& a : axes) parsed.push_back(parseSweepAxis(a));
  const long total = sweepSize(parsed);
  long first = 0;
  long last = total;
  if (!slice.empty()) {
    const auto slash = slice.find('/');
    if (slash == std::string::npos)
      throw InvalidParameterError("sweep_slice", "must be I/N with 0 <= I < N, got '" + slice + "'");
    const long i = parseWholeNumber("sweep_slice", slice.substr(0, slash));
    const long n = parseWholeNumber("sweep_slice", slice.substr(slash + 1));
    if (n < 1 || i < 0 || i >= n)
      throw InvalidParameterError("sweep_slice", "must be I/N with 0 <= I < N, got '" + slice + "'");
    first = total * i / n;
    last = total * (i + 1) / n;
  }
  const std::vector<SweepRow> rows =
      runEngineeringSweep(base, parsed, constants, first, last, threads);
  writeOutput(output, [&](std::ostream& out) {
    if (json) writeSweepJson(out, parsed, rows);
    else writeSweepCsv(out, parsed, rows);
  });
}

void addPlanCommand(CLI::App& app, Action& action) {
  auto state = std::make_shared<PlanState>();
  CLI::App& cmd = *app.add_subcommand(
      "plan",
      "From targets (g/m², width, shrinkage) to the yarn counts, gauges and stitch lengths that "
      "meet them, best first; impossible targets get the nearest achievable candidates");
  state->fabric.addTo(cmd);
  cmd.add_option("-o,--output", state->output, "output file, written atomically; - is stdout")
      ->option_text("FILE");
  cmd.add_flag("--json", state->json, "JSON {\"possible\": bool, \"candidates\": [...]}");
  cmd.add_flag("--csv", state->csv, "CSV, one candidate a row");
  cmd.add_option("--constants", state->constants,
                 "munden (default), FILE.json with kc, kw, ks per state, (physical is refused)")
      ->option_text("SOURCE");
  const char* g = "Targets";
  cmd.add_option("--target-gsm", state->targetGsm, "areal density in g/m²")->group(g);
  cmd.add_option("--gsm-tolerance", state->gsmTolerance, "± g/m² [default: 5]")->group(g);
  cmd.add_option("--target-width", state->targetWidth, "open width in cm (--tubular: the tube)")
      ->group(g);
  cmd.add_option("--width-tolerance", state->widthTolerance, "± cm [default: 2.5]")->group(g);
  cmd.add_flag("--tubular", state->tubular, "--target-width is the tubular (laid-flat) width")
      ->group(g);
  cmd.add_option("--max-shrinkage-length", state->maxShrinkageLength,
                 "largest length shrinkage from greige to the target state, %")
      ->group(g);
  cmd.add_option("--max-shrinkage-width", state->maxShrinkageWidth,
                 "largest width shrinkage from greige to the target state, %")
      ->group(g);
  cmd.add_option("--target-state", state->targetState,
                 "the state the targets are for [default: fully-relaxed, i.e. finished]")
      ->group(g);
  const char* c = "Choices";
  cmd.add_option("--counts", state->counts, "yarn counts: 24Ne,30Ne or 20Ne:40Ne:2 "
                                            "[default: --yarn-count]")
      ->group(c);
  cmd.add_option("--gauges", state->gauges, "gauges: 24,28 or 18:32:2 [default: --gauge]")->group(c);
  cmd.add_option("--diameters", state->diameters,
                 "machine diameters in inches: 30,34 [default: --machine-diameter]")
      ->group(c);
  cmd.add_option("--stitch-lengths", state->stitchLengths,
                 "mm: 2.4:3.4:0.02 or a list [default: 60 spanning the knittable tightness]")
      ->group(c);
  cmd.add_option("--tightness-range", state->tightness,
                 "knittable tightness factors √tex/l[mm], MIN:MAX [default: 1.0:1.9]")
      ->group(c);
  cmd.add_option("--limit", state->limit, "candidates listed, best first; 0: all [default: 20]")
      ->group(c);
  cmd.add_option("--render", state->render, "also render the best candidate to this .png")
      ->option_text("BEST.png");
  cmd.callback([state, &action] { action = [state] { runPlan(*state); }; });
}

}  // namespace knitsim::cli
