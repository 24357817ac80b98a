#include "knitsim/analysis/engineering.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

#include "knitsim/errors.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/spec/spec.hpp"
#include "../text.hpp"

namespace knitsim {

namespace {

using nlohmann::json;

std::size_t index(FabricState s) { return static_cast<std::size_t>(s); }

[[noreturn]] void constantsError(const std::string& message) {
  throw InvalidParameterError("constants", message);
}

DimensionalConstant parseConstant(const json& v, const std::string& where) {
  if (v.is_number()) return {v.get<double>(), 0.0};
  if (v.is_object()) {
    DimensionalConstant k;
    if (!v.contains("a") || !v["a"].is_number())
      constantsError(where + " must be a number or {\"a\": A, \"b\": B} (A + B·TF), got " + v.dump());
    k.a = v["a"].get<double>();
    if (v.contains("b")) {
      if (!v["b"].is_number()) constantsError(where + ".b must be a number, got " + v["b"].dump());
      k.b = v["b"].get<double>();
    }
    for (const auto& [name, _] : v.items())
      if (name != "a" && name != "b") constantsError(where + " has an unknown key '" + name + "'");
    return k;
  }
  constantsError(where + " must be a number or {\"a\": A, \"b\": B} (A + B·TF), got " + v.dump());
}

bool isStateName(const std::string& name) {
  try {
    (void)parseFabricState(name);
    return true;
  } catch (const InvalidParameterError&) {
    return false;
  }
}

// Shortest-enough numbers for CSV: 7 significant digits covers every output's precision.
void appendNumber(std::string& line, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.7g", v);
  line.append(buf, static_cast<std::size_t>(n));
}

void checkPositive(double v, const std::string& field, const std::string& what) {
  if (!std::isfinite(v) || v <= 0.0)
    throw InvalidParameterError(field, "must be " + what + " greater than 0, got " + detail::numberText(v));
}

}  // namespace

FabricState parseFabricState(const std::string& text, const std::string& field) {
  const std::string s = detail::normalisedName(text);
  if (s == "greige" || s == "grey" || s == "gray") return FabricState::Greige;
  if (s == "dry-relaxed" || s == "dry") return FabricState::DryRelaxed;
  if (s == "wet-relaxed" || s == "wet") return FabricState::WetRelaxed;
  if (s == "fully-relaxed" || s == "full" || s == "fully" || s == "finished")
    return FabricState::FullyRelaxed;
  throw InvalidParameterError(field, "must be greige, dry-relaxed, wet-relaxed or fully-relaxed "
                                     "(finished), got '" + text + "'");
}

std::string toString(FabricState state) {
  switch (state) {
    case FabricState::Greige: return "greige";
    case FabricState::DryRelaxed: return "dry-relaxed";
    case FabricState::WetRelaxed: return "wet-relaxed";
    case FabricState::FullyRelaxed: return "fully-relaxed";
  }
  return "greige";
}

std::string shortName(FabricState state) {
  switch (state) {
    case FabricState::Greige: return "greige";
    case FabricState::DryRelaxed: return "dry";
    case FabricState::WetRelaxed: return "wet";
    case FabricState::FullyRelaxed: return "full";
  }
  return "greige";
}

FabricState fabricState(RelaxationState state) {
  switch (state) {
    case RelaxationState::DryRelaxed: return FabricState::DryRelaxed;
    case RelaxationState::WetRelaxed: return FabricState::WetRelaxed;
    case RelaxationState::FullyRelaxed: return FabricState::FullyRelaxed;
  }
  return FabricState::DryRelaxed;
}

DimensionalConstants mundenDimensionalConstants() {
  DimensionalConstants c;
  c.source = "Munden";
  const auto from = [](RelaxationState s) {
    const MundenConstants m = mundenConstants(s);
    return StateConstants{{m.kc, 0.0}, {m.kw, 0.0}, {m.ks, 0.0}};
  };
  c.states[index(FabricState::Greige)] = from(RelaxationState::DryRelaxed);
  c.states[index(FabricState::DryRelaxed)] = from(RelaxationState::DryRelaxed);
  c.states[index(FabricState::WetRelaxed)] = from(RelaxationState::WetRelaxed);
  c.states[index(FabricState::FullyRelaxed)] = from(RelaxationState::FullyRelaxed);
  return c;
}

DimensionalConstants parseDimensionalConstants(const json& object, const std::string& source,
                                               const std::string& structure) {
  if (!object.is_object()) constantsError(source + " must hold a JSON object, got " + object.dump());
  const json* states = nullptr;
  if (object.contains(structure)) {
    states = &object[structure];
  } else {
    for (const auto& [name, _] : object.items())
      if (isStateName(name)) states = &object;
  }
  if (!states)
    constantsError(source + " has no structure '" + structure +
                   "' (and no states greige, dry-relaxed, wet-relaxed, fully-relaxed at its top "
                   "level)");
  if (!states->is_object())
    constantsError(source + ": '" + structure + "' must be an object of states, got " +
                   states->dump());
  DimensionalConstants c;
  c.source = source;
  c.structure = structure;
  std::array<bool, kFabricStateCount> seen{};
  for (const auto& [name, value] : states->items()) {
    if (name == "source" || (states == &object && !isStateName(name))) continue;
    const FabricState s = parseFabricState(name, "constants");
    const std::string where = source + ": " + structure + "." + name;
    if (!value.is_object())
      constantsError(where + " must be an object {\"kc\": …, \"kw\": …, \"ks\": …}, got " +
                     value.dump());
    for (const char* key : {"kc", "kw", "ks"})
      if (!value.contains(key)) constantsError(where + " is missing the key '" + key + "'");
    for (const auto& [key, _] : value.items())
      if (key != "kc" && key != "kw" && key != "ks")
        constantsError(where + " has an unknown key '" + key + "' (kc, kw, ks are allowed)");
    StateConstants k{parseConstant(value["kc"], where + ".kc"),
                     parseConstant(value["kw"], where + ".kw"),
                     parseConstant(value["ks"], where + ".ks")};
    const std::array<std::pair<const char*, DimensionalConstant>, 3> named = {
        std::pair{"kc", k.kc}, std::pair{"kw", k.kw}, std::pair{"ks", k.ks}};
    for (const auto& [key, constant] : named) {
      const double lo = constant.at(0.5);
      const double hi = constant.at(3.0);
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo <= 0.0 || hi <= 0.0)
        constantsError(where + "." + key + " must be finite and > 0 for tightness factors 0.5 to 3");
    }
    c.states[index(s)] = k;
    seen[index(s)] = true;
  }
  for (const FabricState s : kFabricStates)
    if (!seen[index(s)])
      constantsError(source + ": " + structure + " is missing the state '" + toString(s) + "'");
  return c;
}

DimensionalConstants loadDimensionalConstants(const std::string& value,
                                              const std::string& structure) {
  const std::string v = detail::normalisedName(value);
  if (v.empty() || v == "munden") return mundenDimensionalConstants();
  if (v == "physical")
    // The relaxation finds one state, the frictionless elastic minimum of a dry yarn; the
    // engineering outputs need four (greige to fully relaxed) and the shrinkage between them.
    constantsError("'physical' is not offered: the mechanics relaxation (--relax=physical) "
                   "predicts one relaxed state, with no greige, wet or fully relaxed one to take "
                   "shrinkage from; give a JSON file of kc, kw, ks per state, or leave --constants "
                   "out for Munden's");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(value, ec))
    constantsError("the file '" + value + "' does not exist or is not a file (a JSON file, "
                   "'munden' or 'physical' is allowed)");
  std::ifstream in(value, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) constantsError("the file '" + value + "' cannot be read");
  json object;
  try {
    object = json::parse(text.str());
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    constantsError("'" + value + "' is not valid JSON: " + what);
  }
  return parseDimensionalConstants(object, value, structure);
}

void EngineeringInputs::validate() const {
  machine.validate();
  checkPositive(stitchLengthMm, "stitch_length", "a finite length in mm");
  checkPositive(yarnTex, "yarn_count", "a finite linear density (tex)");
  if (!std::isfinite(fibre.moistureRegain) || fibre.moistureRegain < 0.0)
    throw InvalidParameterError("fibre", "moisture regain must be finite and >= 0");
}

EngineeringInputs engineeringInputs(const FabricSpec& spec) {
  EngineeringInputs in;
  in.machine = spec.machine;
  if (!spec.stitchLength)
    throw InvalidParameterError("stitch_length", "the engineering outputs need a stitch length "
                                                 "(--stitch-length MM)");
  if (!spec.yarnCount)
    throw InvalidParameterError("yarn_count", "the engineering outputs need a yarn count "
                                              "(--yarn-count 30Ne or --yarn-tex 19.7)");
  in.stitchLengthMm = *spec.stitchLength;
  in.yarnTex = spec.yarnCount->tex();
  in.fibre = spec.fibre ? *spec.fibre : Fibre{"cotton", spec.fibreDensity, 0.085};
  in.fibre.density = spec.fibreDensity;  // an explicit fibre_density wins over the preset's
  in.state = fabricState(spec.relaxationState);
  return in;
}

Shrinkage shrinkageBetween(const StateOutputs& from, const StateOutputs& to) {
  // Length of a course ∝ 1 / courses per cm, width ∝ 1 / wales per cm (same needles, same l).
  return {from.state, to.state, 100.0 * (1.0 - from.coursesPerCm / to.coursesPerCm),
          100.0 * (1.0 - from.walesPerCm / to.walesPerCm)};
}

EngineeringAnalysis analyzeEngineering(const EngineeringInputs& in,
                                       const DimensionalConstants& constants) {
  in.validate();
  EngineeringAnalysis a;
  a.inputs = in;
  a.constantsSource = constants.source;
  const MachineSpec& m = in.machine;
  const double lMm = in.stitchLengthMm;
  const double lCm = lMm / 10.0;
  a.needles = m.needleCount();
  a.coursesPerRevolution = m.coursesPerRevolution();
  a.tightnessFactor = std::sqrt(in.yarnTex) / lMm;
  const double coursesPerHour = m.rpm * 60.0 * m.efficiency * static_cast<double>(a.coursesPerRevolution);
  a.yarnPerCourseM = static_cast<double>(a.needles) * lMm / 1000.0;
  // Yarn mass knitted per hour: every needle takes l of yarn in every course.
  a.productionKgPerHour = coursesPerHour * a.yarnPerCourseM * in.yarnTex / 1000.0 / 1000.0;
  a.yarnPerKgM = 1.0e6 / in.yarnTex;  // a kg of fabric is a kg of yarn: 1000 g / (tex g / 1000 m)
  const bool circular = m.type == MachineType::Circular;
  for (const FabricState s : kFabricStates) {
    const StateConstants& k = constants[s];
    StateOutputs& o = a.states[index(s)];
    o.state = s;
    o.kc = k.kc.at(a.tightnessFactor);
    o.kw = k.kw.at(a.tightnessFactor);
    o.ks = k.ks.at(a.tightnessFactor);
    if (!(o.kc > 0.0) || !(o.kw > 0.0) || !(o.ks > 0.0) || !std::isfinite(o.kc + o.kw + o.ks))
      constantsError("the constants of " + toString(s) + " are not > 0 at tightness factor " +
                     detail::numberText(a.tightnessFactor));
    o.coursesPerCm = o.kc / lCm;
    o.walesPerCm = o.kw / lCm;
    o.loopsPerCm2 = o.ks / (lCm * lCm);
    o.openWidthCm = static_cast<double>(a.needles) / o.walesPerCm;
    if (circular) o.tubularWidthCm = o.openWidthCm / 2.0;
    // loops/cm² · 10⁴ cm²/m² · l (m) · tex (g per 1000 m) = loops/cm² · l[mm] · tex / 100.
    o.arealDensityGsm = o.loopsPerCm2 * lMm * in.yarnTex / 100.0;
    o.arealDensityOvenDryGsm = o.arealDensityGsm / (1.0 + in.fibre.moistureRegain);
    o.metresPerKg = 1.0e5 / (o.arealDensityGsm * o.openWidthCm);
    o.productionMPerHour = coursesPerHour / o.coursesPerCm / 100.0;
  }
  const StateOutputs& greige = a.states[index(FabricState::Greige)];
  for (StateOutputs& o : a.states) {
    const Shrinkage sh = shrinkageBetween(greige, o);
    o.shrinkageLengthPct = sh.lengthPct;
    o.shrinkageWidthPct = sh.widthPct;
  }
  return a;
}

namespace {

json stateToJson(const StateOutputs& o) {
  json j;
  j["state"] = toString(o.state);
  j["kc"] = o.kc;
  j["kw"] = o.kw;
  j["ks"] = o.ks;
  j["courses_per_cm"] = o.coursesPerCm;
  j["wales_per_cm"] = o.walesPerCm;
  j["loops_per_cm2"] = o.loopsPerCm2;
  j["tubular_width_cm"] = o.tubularWidthCm ? json(*o.tubularWidthCm) : json(nullptr);
  j["open_width_cm"] = o.openWidthCm;
  j["areal_density_gsm"] = o.arealDensityGsm;
  j["areal_density_oven_dry_gsm"] = o.arealDensityOvenDryGsm;
  j["metres_per_kg"] = o.metresPerKg;
  j["production_m_per_hour"] = o.productionMPerHour;
  j["shrinkage_length_pct"] = o.shrinkageLengthPct;
  j["shrinkage_width_pct"] = o.shrinkageWidthPct;
  return j;
}

}  // namespace

json engineeringToJson(const EngineeringAnalysis& a) {
  const EngineeringInputs& in = a.inputs;
  json j = stateToJson(a.analysed());
  j["constants"] = a.constantsSource;
  j["machine"] = {{"type", toString(in.machine.type)},
                  {"gauge", in.machine.gauge},
                  {"machine_diameter_in", in.machine.diameter},
                  {"feeders", in.machine.feeders},
                  {"rpm", in.machine.rpm},
                  {"efficiency", in.machine.efficiency}};
  j["fibre"] = {{"name", in.fibre.name},
                {"density_g_per_cm3", in.fibre.density},
                {"moisture_regain", in.fibre.moistureRegain}};
  j["stitch_length_mm"] = in.stitchLengthMm;
  j["yarn_tex"] = in.yarnTex;
  j["tightness_factor"] = a.tightnessFactor;
  j["needles"] = a.needles;
  j["courses_per_revolution"] = a.coursesPerRevolution;
  j["production_kg_per_hour"] = a.productionKgPerHour;
  j["yarn_per_course_m"] = a.yarnPerCourseM;
  j["yarn_per_kg_m"] = a.yarnPerKgM;
  json states = json::object();
  for (const StateOutputs& o : a.states) states[toString(o.state)] = stateToJson(o);
  j["states"] = states;
  json between = json::array();
  for (std::size_t i = 0; i < kFabricStateCount; ++i)
    for (std::size_t k = i + 1; k < kFabricStateCount; ++k) {
      const Shrinkage sh = shrinkageBetween(a.states[i], a.states[k]);
      between.push_back({{"from", toString(sh.from)},
                         {"to", toString(sh.to)},
                         {"length_pct", sh.lengthPct},
                         {"width_pct", sh.widthPct}});
    }
  j["shrinkage_between_states"] = between;
  return j;
}

FabricSpec applyConstantsToGeometry(const FabricSpec& resolved,
                                    const DimensionalConstants& constants) {
  if (!resolved.stitchLength || constants.source == "Munden") return resolved;
  FabricSpec spec = resolved;
  const double l = *spec.stitchLength;
  const double tf = spec.yarnCount ? std::sqrt(spec.yarnCount->tex()) / l : 0.0;
  const StateConstants& k = constants[fabricState(spec.relaxationState)];
  const auto isExplicit = [&](std::string_view key) { return spec.explicitKeys.contains(key); };
  if (!isExplicit("loop_width")) spec.loop.loopWidth = l / k.kw.at(tf);
  if (!isExplicit("course_spacing")) spec.loop.courseSpacing = l / k.kc.at(tf);
  if (!isExplicit("loop_height")) spec.loop.loopHeight = loopHeightForLoopLength(spec.loop, l);
  spec.validate();
  return spec;
}

// ---- sweeps ------------------------------------------------------------------------------------

SweepAxis parseSweepAxis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InvalidParameterError("sweep", "must be KEY=START:STOP:STEP or KEY=A,B,C, got '" + text +
                                             "'");
  SweepAxis axis;
  axis.key = text.substr(0, eq);
  const std::string rest = text.substr(eq + 1);
  bool known = false;
  for (const SpecKey& k : specKeys()) known = known || k.key == axis.key;
  if (!known)
    throw InvalidParameterError("sweep", "'" + axis.key + "' is not a spec key (in '" + text + "')");
  if (std::count(rest.begin(), rest.end(), ':') == 2 && rest.find(',') == std::string::npos) {
    const auto c1 = rest.find(':');
    const auto c2 = rest.find(':', c1 + 1);
    const double start = parseFiniteNumber("sweep", rest.substr(0, c1));
    const double stop = parseFiniteNumber("sweep", rest.substr(c1 + 1, c2 - c1 - 1));
    const double step = parseFiniteNumber("sweep", rest.substr(c2 + 1));
    if (step <= 0.0)
      throw InvalidParameterError("sweep", axis.key + ": STEP must be greater than 0, got '" +
                                               text + "'");
    if (stop < start)
      throw InvalidParameterError("sweep", axis.key + ": no values, STOP is below START in '" +
                                               text + "'");
    const double n = std::floor((stop - start) / step + 1e-9) + 1.0;
    if (n > static_cast<double>(kMaxSweepRows))
      throw InvalidParameterError("sweep", axis.key + ": more than 100000 values in '" + text + "'");
    for (long k = 0; k < static_cast<long>(n); ++k) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.12g", start + static_cast<double>(k) * step);
      axis.values.emplace_back(buf);
    }
  } else if (rest.find(':') == std::string::npos) {
    std::string item;
    std::istringstream in(rest);
    while (std::getline(in, item, ',')) {
      const auto first = item.find_first_not_of(" \t");
      if (first == std::string::npos)
        throw InvalidParameterError("sweep", axis.key + ": an empty value in '" + text + "'");
      item = item.substr(first, item.find_last_not_of(" \t") - first + 1);
      axis.values.push_back(item);
    }
    if (!rest.empty() && rest.back() == ',')
      throw InvalidParameterError("sweep", axis.key + ": an empty value in '" + text + "'");
  } else {
    throw InvalidParameterError("sweep", "must be KEY=START:STOP:STEP or KEY=A,B,C, got '" + text +
                                             "'");
  }
  if (axis.values.empty())
    throw InvalidParameterError("sweep", axis.key + ": no values in '" + text + "'");
  return axis;
}

long sweepSize(const std::vector<SweepAxis>& axes) {
  if (axes.empty()) throw InvalidParameterError("sweep", "give at least one KEY=VALUES");
  long n = 1;
  for (const SweepAxis& a : axes) {
    if (a.values.empty()) throw InvalidParameterError("sweep", a.key + ": no values");
    if (static_cast<double>(n) * static_cast<double>(a.values.size()) >
        static_cast<double>(kMaxSweepRows))
      throw InvalidParameterError("sweep", "at most 100000 combinations are allowed; split the "
                                           "sweep into slices (--sweep-slice) or fewer values");
    n *= static_cast<long>(a.values.size());
  }
  return n;
}

std::vector<std::string> sweepValues(const std::vector<SweepAxis>& axes, long row) {
  std::vector<std::string> values(axes.size());
  for (std::size_t i = axes.size(); i-- > 0;) {
    const long n = static_cast<long>(axes[i].values.size());
    values[i] = axes[i].values[static_cast<std::size_t>(row % n)];
    row /= n;
  }
  return values;
}

std::vector<SweepRow> runEngineeringSweep(const FabricSpec& base, const std::vector<SweepAxis>& axes,
                                          const DimensionalConstants& constants, long first,
                                          long last, unsigned threads) {
  const long total = sweepSize(axes);
  first = std::clamp(first, 0L, total);
  last = std::clamp(last, first, total);
  const long count = last - first;
  std::vector<SweepRow> rows(static_cast<std::size_t>(count));
  if (count == 0) return rows;
  if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<long>(threads, std::max(1L, count / 256)));
  std::vector<std::exception_ptr> errors(threads);
  std::vector<long> errorRow(threads, std::numeric_limits<long>::max());
  const auto work = [&](unsigned t) {
    const long begin = first + count * t / threads;
    const long end = first + count * (t + 1) / threads;
    long row = begin;
    try {
      for (; row < end; ++row) {
        FabricSpec spec = base;
        const std::vector<std::string> values = sweepValues(axes, row);
        for (std::size_t i = 0; i < axes.size(); ++i) setSpecField(spec, axes[i].key, values[i]);
        SweepRow& out = rows[static_cast<std::size_t>(row - first)];
        out.index = row;
        out.analysis = analyzeEngineering(engineeringInputs(spec), constants);
      }
    } catch (...) {
      errors[t] = std::current_exception();
      errorRow[t] = row;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  // The error of the first bad row, whichever thread met it.
  const auto worst = std::min_element(errorRow.begin(), errorRow.end());
  if (*worst != std::numeric_limits<long>::max())
    std::rethrow_exception(errors[static_cast<std::size_t>(worst - errorRow.begin())]);
  return rows;
}

namespace {

constexpr std::array kStateColumns = {"courses_per_cm",     "wales_per_cm",
                                      "tubular_width_cm",   "open_width_cm",
                                      "areal_density_gsm",  "metres_per_kg",
                                      "production_m_per_hour", "shrinkage_length_pct",
                                      "shrinkage_width_pct"};

// One row's cells in sweepCsvColumns order; text cells are flagged so JSON can quote them.
struct Cell {
  std::string text;
  bool isText = false;
};

void addNumber(std::vector<Cell>& cells, double v) {
  Cell c;
  appendNumber(c.text, v);
  cells.push_back(std::move(c));
}

void addState(std::vector<Cell>& cells, const StateOutputs& o) {
  addNumber(cells, o.coursesPerCm);
  addNumber(cells, o.walesPerCm);
  if (o.tubularWidthCm) addNumber(cells, *o.tubularWidthCm);
  else cells.push_back({});  // a flat bed has no tube: empty in CSV, null in JSON
  for (const double v : {o.openWidthCm, o.arealDensityGsm, o.metresPerKg, o.productionMPerHour,
                         o.shrinkageLengthPct, o.shrinkageWidthPct})
    addNumber(cells, v);
}

void rowCells(std::vector<Cell>& cells, const std::vector<SweepAxis>& axes, const SweepRow& r) {
  cells.clear();
  const EngineeringAnalysis& a = r.analysis;
  const EngineeringInputs& in = a.inputs;
  cells.push_back({std::to_string(r.index), false});
  for (std::string& v : sweepValues(axes, r.index)) cells.push_back({std::move(v), true});
  cells.push_back({toString(in.state), true});
  for (const double v : {in.stitchLengthMm, in.yarnTex, a.tightnessFactor}) addNumber(cells, v);
  cells.push_back({toString(in.machine.type), true});
  for (const double v : {in.machine.gauge, in.machine.diameter, in.machine.feeders, in.machine.rpm,
                         in.machine.efficiency, static_cast<double>(a.needles),
                         static_cast<double>(a.coursesPerRevolution), a.productionKgPerHour,
                         a.yarnPerCourseM, a.yarnPerKgM})
    addNumber(cells, v);
  addState(cells, a.analysed());
  for (const StateOutputs& o : a.states) addState(cells, o);
}

}  // namespace

std::vector<std::string> sweepCsvColumns(const std::vector<SweepAxis>& axes) {
  std::vector<std::string> c{"row"};
  // The swept values as given, prefixed so they cannot clash with an output of the same name.
  for (const SweepAxis& a : axes) c.push_back("sweep_" + a.key);
  for (const char* name :
       {"state", "stitch_length_mm", "yarn_tex", "tightness_factor", "machine", "gauge",
        "machine_diameter_in", "feeders", "rpm", "efficiency", "needles",
        "courses_per_revolution", "production_kg_per_hour", "yarn_per_course_m", "yarn_per_kg_m"})
    c.emplace_back(name);
  for (const char* name : kStateColumns) c.emplace_back(name);  // the analysed state
  for (const FabricState s : kFabricStates)
    for (const char* name : kStateColumns) c.push_back(shortName(s) + "_" + name);
  return c;
}

void writeSweepCsv(std::ostream& out, const std::vector<SweepAxis>& axes,
                   const std::vector<SweepRow>& rows) {
  std::string line;
  for (const std::string& c : sweepCsvColumns(axes)) line += (line.empty() ? "" : ",") + c;
  out << line << '\n';
  std::vector<Cell> cells;
  for (const SweepRow& r : rows) {
    rowCells(cells, axes, r);
    line.clear();
    for (const Cell& c : cells) {
      if (!line.empty()) line.push_back(',');
      line += c.text;
    }
    line.push_back('\n');
    out << line;
  }
}

void writeSweepJson(std::ostream& out, const std::vector<SweepAxis>& axes,
                    const std::vector<SweepRow>& rows) {
  const std::vector<std::string> columns = sweepCsvColumns(axes);
  std::vector<std::string> keys;
  out << "{\"columns\": [";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    keys.push_back(json(columns[i]).dump() + ": ");
    out << (i ? ", " : "") << json(columns[i]).dump();
  }
  out << "],\n\"rows\": [";
  std::vector<Cell> cells;
  std::string line;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rowCells(cells, axes, rows[k]);
    line = k ? ",\n{" : "\n{";
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) line += ", ";
      line += keys[i];
      if (cells[i].isText) line += json(cells[i].text).dump();
      else line += cells[i].text.empty() ? "null" : cells[i].text;
    }
    line += "}";
    out << line;
  }
  out << "\n]}\n";
}

// ---- planning ----------------------------------------------------------------------------------

void PlanTargets::validate() const {
  const auto nonNegative = [](const std::optional<double>& v, const char* field) {
    if (v && (!std::isfinite(*v) || *v < 0.0))
      throw InvalidParameterError(field, "must be a finite number >= 0, got " + detail::numberText(*v));
  };
  nonNegative(gsm, "target_gsm");
  nonNegative(widthCm, "target_width");
  nonNegative(maxShrinkageLengthPct, "max_shrinkage_length");
  nonNegative(maxShrinkageWidthPct, "max_shrinkage_width");
  nonNegative(gsmTolerance, "gsm_tolerance");
  nonNegative(widthToleranceCm, "width_tolerance");
}

PlanResult planFabric(const PlanRequest& r, const DimensionalConstants& constants) {
  r.targets.validate();
  if (r.counts.empty()) throw InvalidParameterError("yarn_count", "give at least one yarn count");
  if (r.gauges.empty()) throw InvalidParameterError("gauge", "give at least one gauge");
  if (r.diameters.empty())
    throw InvalidParameterError("machine_diameter", "give at least one diameter");
  if (!std::isfinite(r.minTightness) || !std::isfinite(r.maxTightness) || r.minTightness <= 0.0 ||
      r.maxTightness < r.minTightness)
    throw InvalidParameterError("tightness_range", "must be MIN:MAX with 0 < MIN <= MAX, got " +
                                                       detail::numberText(r.minTightness) + ":" +
                                                       detail::numberText(r.maxTightness));
  for (const double l : r.stitchLengthsMm)
    checkPositive(l, "stitch_lengths", "a finite length in mm");
  const PlanTargets& t = r.targets;
  const bool manyMachines = r.gauges.size() > 1 || r.diameters.size() > 1;
  PlanResult result;
  std::vector<PlanCandidate> all;
  std::vector<double> lengths;
  for (const YarnCount& count : r.counts) {
    const double tex = count.tex();
    checkPositive(tex, "yarn_count", "a finite linear density (tex)");
    lengths = r.stitchLengthsMm;
    if (lengths.empty()) {
      // 60 stitch lengths spanning the knittable tightness factors of this count.
      const double lo = std::sqrt(tex) / r.maxTightness;
      const double hi = std::sqrt(tex) / r.minTightness;
      for (int k = 0; k < 60; ++k) lengths.push_back(lo + (hi - lo) * k / 59.0);
    }
    for (const double gauge : r.gauges)
      for (const double diameter : r.diameters) {
        EngineeringInputs in;
        in.machine = r.machine;
        in.machine.gauge = gauge;
        in.machine.diameter = diameter;
        if (in.machine.type == MachineType::Circular && manyMachines) in.machine.needles.reset();
        in.yarnTex = tex;
        in.fibre = r.fibre;
        in.state = t.state;
        for (const double l : lengths) {
          const double tf = std::sqrt(tex) / l;
          if (tf < r.minTightness * (1 - 1e-12) || tf > r.maxTightness * (1 + 1e-12)) continue;
          in.stitchLengthMm = l;
          const EngineeringAnalysis a = analyzeEngineering(in, constants);
          const StateOutputs& o = a.analysed();
          PlanCandidate c;
          c.count = count;
          c.yarnTex = tex;
          c.gauge = gauge;
          c.diameter = diameter;
          c.stitchLengthMm = l;
          c.tightnessFactor = tf;
          c.arealDensityGsm = o.arealDensityGsm;
          c.openWidthCm = o.openWidthCm;
          c.tubularWidthCm = o.tubularWidthCm;
          c.shrinkageLengthPct = o.shrinkageLengthPct;
          c.shrinkageWidthPct = o.shrinkageWidthPct;
          c.needles = a.needles;
          c.productionKgPerHour = a.productionKgPerHour;
          c.meetsTargets = true;
          const auto check = [&](const char* name, double value, double target, double tolerance) {
            const double miss = value - target;
            const double scale = std::max(tolerance, 1e-9);
            c.score += (miss / scale) * (miss / scale);
            if (std::abs(miss) > tolerance) {
              c.meetsTargets = false;
              char buf[96];
              std::snprintf(buf, sizeof buf, "%s%s %.1f (target %.1f ± %.1f)",
                            c.misses.empty() ? "" : "; ", name, value, target, tolerance);
              c.misses += buf;
            }
          };
          const auto cap = [&](const char* name, double value, double limit) {
            if (value <= limit) return;
            c.score += (value - limit) * (value - limit);  // per percentage point
            c.meetsTargets = false;
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s%s %.1f %% (max %.1f %%)", c.misses.empty() ? "" : "; ",
                          name, value, limit);
            c.misses += buf;
          };
          if (t.gsm) check("gsm", c.arealDensityGsm, *t.gsm, t.gsmTolerance);
          if (t.widthCm) {
            const double w = t.widthTubular ? c.tubularWidthCm.value_or(c.openWidthCm / 2.0)
                                            : c.openWidthCm;
            check(t.widthTubular ? "tubular width cm" : "open width cm", w, *t.widthCm,
                  t.widthToleranceCm);
          }
          if (t.maxShrinkageLengthPct)
            cap("length shrinkage", c.shrinkageLengthPct, *t.maxShrinkageLengthPct);
          if (t.maxShrinkageWidthPct)
            cap("width shrinkage", c.shrinkageWidthPct, *t.maxShrinkageWidthPct);
          result.possible = result.possible || c.meetsTargets;
          ++result.evaluated;
          all.push_back(std::move(c));
        }
      }
  }
  std::stable_sort(all.begin(), all.end(), [](const PlanCandidate& a, const PlanCandidate& b) {
    if (a.meetsTargets != b.meetsTargets) return a.meetsTargets;
    return a.score < b.score;
  });
  if (r.limit > 0 && all.size() > r.limit) all.resize(r.limit);
  result.candidates = std::move(all);
  return result;
}

json planToJson(const PlanResult& result) {
  json list = json::array();
  for (const PlanCandidate& c : result.candidates)
    list.push_back({{"stitch_length_mm", c.stitchLengthMm},
                    {"yarn_tex", c.yarnTex},
                    {"gauge", c.gauge},
                    {"areal_density_gsm", c.arealDensityGsm},
                    {"open_width_cm", c.openWidthCm},
                    {"shrinkage_length_pct", c.shrinkageLengthPct},
                    {"shrinkage_width_pct", c.shrinkageWidthPct},
                    {"tightness_factor", c.tightnessFactor},
                    {"meets_targets", c.meetsTargets}});
  return {{"possible", result.possible}, {"candidates", list}};
}

void writePlanCsv(std::ostream& out, const PlanResult& result) {
  out << "rank,yarn_count,yarn_tex,gauge,machine_diameter_in,needles,stitch_length_mm,"
         "tightness_factor,areal_density_gsm,open_width_cm,tubular_width_cm,shrinkage_length_pct,"
         "shrinkage_width_pct,production_kg_per_hour,meets_targets,misses\n";
  long rank = 1;
  for (const PlanCandidate& c : result.candidates) {
    std::string line = std::to_string(rank++) + "," + toString(c.count);
    for (const double v : {c.yarnTex, c.gauge, c.diameter, static_cast<double>(c.needles),
                           c.stitchLengthMm, c.tightnessFactor, c.arealDensityGsm, c.openWidthCm}) {
      line.push_back(',');
      appendNumber(line, v);
    }
    line.push_back(',');
    if (c.tubularWidthCm) appendNumber(line, *c.tubularWidthCm);
    for (const double v : {c.shrinkageLengthPct, c.shrinkageWidthPct, c.productionKgPerHour}) {
      line.push_back(',');
      appendNumber(line, v);
    }
    line += c.meetsTargets ? ",true,\"\"" : ",false,\"" + c.misses + "\"";
    out << line << '\n';
  }
}

}  // namespace knitsim
