#pragma once
// Fabric engineering: what a knitting mill asks of a plain (single jersey) fabric, from the machine,
// the yarn and the stitch length alone, with no loop geometry (so a sweep of thousands of settings
// takes milliseconds). Courses and wales per cm follow Munden's law, courses/cm = kc / l and
// wales/cm = kw / l, loops/cm² = ks / l² (l the stitch length in cm), with one set of constants for
// each relaxation state: greige (off the machine), dry relaxed, wet relaxed, fully relaxed
// (finished). From them: the width of the tube, the weight, the production and the shrinkage
// between states; and back, `planFabric`: which counts and stitch lengths meet a buyer's targets.

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/machine/knitting_machine.hpp"

namespace knitsim {

//! The states a fabric passes through, in order.
enum class FabricState : std::uint8_t {
  Greige,        //!< off the machine, before any relaxation treatment
  DryRelaxed,    //!< left to recover in air
  WetRelaxed,    //!< soaked and dried flat
  FullyRelaxed,  //!< washed and tumble dried: the reference state, what finishing aims for
};
inline constexpr std::array kFabricStates = {FabricState::Greige, FabricState::DryRelaxed,
                                             FabricState::WetRelaxed, FabricState::FullyRelaxed};
inline constexpr std::size_t kFabricStateCount = kFabricStates.size();

//! "greige" (or "grey", "gray"), "dry-relaxed", "wet-relaxed", "fully-relaxed" (or "finished"),
//! '_' or ' ' for '-', any case, or the short "dry", "wet", "full". Throws
//! InvalidParameterError(field, ...) otherwise.
[[nodiscard]] FabricState parseFabricState(const std::string& text,
                                           const std::string& field = "state");
//! "greige", "dry-relaxed", "wet-relaxed", "fully-relaxed".
[[nodiscard]] std::string toString(FabricState state);
//! Short column prefix: "greige", "dry", "wet", "full".
[[nodiscard]] std::string shortName(FabricState state);
[[nodiscard]] FabricState fabricState(RelaxationState state);

//! One dimensional constant, a + b·TF with TF the tightness factor √tex / l[mm]. Munden's are
//! constant (b = 0); a mill's regression on its own fabrics may let them vary with tightness, which
//! is what makes shrinkage depend on the stitch length.
struct DimensionalConstant {
  double a = 0.0;
  double b = 0.0;
  [[nodiscard]] double at(double tightnessFactor) const { return a + b * tightnessFactor; }
};

//! kc, kw, ks of one state: courses/cm · l, wales/cm · l, loops/cm² · l², l in cm.
struct StateConstants {
  DimensionalConstant kc;
  DimensionalConstant kw;
  DimensionalConstant ks;
};

//! The constants of every state for one structure, and where they came from.
struct DimensionalConstants {
  std::string source;  //!< "Munden" or the file's path
  std::string structure = "jersey";
  std::array<StateConstants, kFabricStateCount> states;
  [[nodiscard]] const StateConstants& operator[](FabricState s) const {
    return states[static_cast<std::size_t>(s)];
  }
};

//! Munden's plain-knit constants (knitsim/machine/machine_settings.hpp) for dry, wet and fully
//! relaxed. Greige takes the dry-relaxed values: Munden's dry state is the fabric off the machine
//! after it has recovered in air, and no published constants describe it before that. A mill that
//! measures its greige fabric gives its own in a constants file.
[[nodiscard]] DimensionalConstants mundenDimensionalConstants();

//! A constants object: {"jersey": {"greige": {"kc": 5.0, "kw": 3.8, "ks": 19.0}, "dry-relaxed":
//! {...}, "wet-relaxed": {...}, "fully-relaxed": {...}}, "rib": {...}, "source": "..."}. Each of
//! kc, kw, ks is a number or {"a": A, "b": B} for A + B·TF. `structure` picks the structure;
//! without a structure key, the states may also be given at the top level (for jersey). Every
//! state and every key is required, all finite, and kc, kw, ks > 0 over the tightness factors
//! 0.5–3. Throws InvalidParameterError("constants", ...) naming the missing state or key.
[[nodiscard]] DimensionalConstants parseDimensionalConstants(const nlohmann::json& object,
                                                             const std::string& source,
                                                             const std::string& structure = "jersey");
//! `--constants VALUE`: empty or "munden" gives Munden's; "physical" throws
//! InvalidParameterError("constants", ...) (the mechanics relaxation gives one state, not four);
//! anything else is a JSON file's path (missing, unreadable or invalid: the same error).
[[nodiscard]] DimensionalConstants loadDimensionalConstants(const std::string& value,
                                                            const std::string& structure = "jersey");

//! What the engineering outputs need: no loop parameters at all.
struct EngineeringInputs {
  MachineSpec machine;
  double stitchLengthMm = 0.0;  //!< yarn fed per needle per course
  double yarnTex = 0.0;         //!< at commercial moisture regain
  Fibre fibre;                  //!< for the oven-dry weight
  FabricState state = FabricState::DryRelaxed;  //!< the state reported at the top level
  //! Throws InvalidParameterError naming machine keys, stitch_length or yarn_count.
  void validate() const;
};

//! The inputs of a spec: its machine, stitch_length, yarn count, fibre and relaxation_state.
//! Throws InvalidParameterError("stitch_length" / "yarn_count", ...) when the spec has none.
[[nodiscard]] EngineeringInputs engineeringInputs(const FabricSpec& spec);

//! The outputs of one state.
struct StateOutputs {
  FabricState state = FabricState::Greige;
  double kc = 0.0, kw = 0.0, ks = 0.0;  //!< the constants used, at this tightness factor
  double coursesPerCm = 0.0;            //!< kc / l
  double walesPerCm = 0.0;              //!< kw / l
  double loopsPerCm2 = 0.0;             //!< ks / l²
  double openWidthCm = 0.0;             //!< needles / wales per cm
  std::optional<double> tubularWidthCm;  //!< circular only: half the open width (the tube laid flat)
  double arealDensityGsm = 0.0;         //!< loops/cm² · l[mm] · tex / 100 = ks · tex / l[mm]
  double arealDensityOvenDryGsm = 0.0;  //!< the same without the fibre's moisture regain
  double metresPerKg = 0.0;             //!< metres of fabric (open width) per kg
  double productionMPerHour = 0.0;      //!< metres of fabric in this state per hour
  double shrinkageLengthPct = 0.0;      //!< from greige to this state: 100 · (1 - kc_greige / kc)
  double shrinkageWidthPct = 0.0;       //!< from greige to this state: 100 · (1 - kw_greige / kw)
};

//! Shrinkage from one state to another (positive: the fabric got shorter / narrower).
struct Shrinkage {
  FabricState from = FabricState::Greige;
  FabricState to = FabricState::DryRelaxed;
  double lengthPct = 0.0;
  double widthPct = 0.0;
};
[[nodiscard]] Shrinkage shrinkageBetween(const StateOutputs& from, const StateOutputs& to);

struct EngineeringAnalysis {
  EngineeringInputs inputs;
  std::string constantsSource;
  long needles = 0;                  //!< needles in work
  long coursesPerRevolution = 0;     //!< one per feeder
  double tightnessFactor = 0.0;      //!< √tex / l[mm]
  double productionKgPerHour = 0.0;  //!< rpm · 60 · efficiency · feeders · needles · l · tex
  double yarnPerCourseM = 0.0;       //!< needles · l
  double yarnPerKgM = 0.0;           //!< metres of yarn in a kg of fabric: 10⁶ / tex
  std::array<StateOutputs, kFabricStateCount> states;
  [[nodiscard]] const StateOutputs& operator[](FabricState s) const {
    return states[static_cast<std::size_t>(s)];
  }
  //! The state asked for (inputs.state).
  [[nodiscard]] const StateOutputs& analysed() const { return (*this)[inputs.state]; }
};

//! Validates the inputs and computes every state. No allocation, no geometry.
[[nodiscard]] EngineeringAnalysis analyzeEngineering(const EngineeringInputs& inputs,
                                                     const DimensionalConstants& constants);

//! The analysis as JSON: the keys of the analysed state at the top level (needles,
//! courses_per_revolution, tubular_width_cm, open_width_cm, areal_density_gsm, metres_per_kg,
//! production_kg_per_hour, production_m_per_hour, shrinkage_length_pct, shrinkage_width_pct,
//! yarn_per_course_m, ...), "states" with every state's, and "shrinkage_between_states".
[[nodiscard]] nlohmann::json engineeringToJson(const EngineeringAnalysis& analysis);

//! A spec with the geometry (W, C and then H) taken from `constants` for its relaxation state
//! rather than Munden's, where the spec has a stitch length and W, C, H were not given: so the
//! 3D fabric matches the mill's numbers. Builds one loop (H is solved on the model's loop length).
[[nodiscard]] FabricSpec applyConstantsToGeometry(const FabricSpec& resolved,
                                                  const DimensionalConstants& constants);

// ---- sweeps ------------------------------------------------------------------------------------

inline constexpr long kMaxSweepRows = 100000;

//! One swept spec key and its values as text (parsed by setSpecField).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

//! "KEY=START:STOP:STEP" (numbers, STOP included within STEP·1e-9) or "KEY=A,B,C". Throws
//! InvalidParameterError("sweep", ...) for a malformed axis, an unknown key, or no values.
[[nodiscard]] SweepAxis parseSweepAxis(const std::string& text);
//! The number of combinations. Throws InvalidParameterError("sweep", ...) when there are no axes
//! or more than kMaxSweepRows combinations.
[[nodiscard]] long sweepSize(const std::vector<SweepAxis>& axes);

//! Rows [first, last) of the sweep (row k: the last axis varies fastest), each `base` with the
//! axes' values set and analysed, on `threads` threads (0: hardware concurrency). Every row is
//! validated before any is returned; a bad value throws InvalidParameterError naming its key.
struct SweepRow {
  long index = 0;
  EngineeringAnalysis analysis;
};
[[nodiscard]] std::vector<SweepRow> runEngineeringSweep(const FabricSpec& base,
                                                        const std::vector<SweepAxis>& axes,
                                                        const DimensionalConstants& constants,
                                                        long first, long last, unsigned threads = 0);
//! Row k's value of each axis.
[[nodiscard]] std::vector<std::string> sweepValues(const std::vector<SweepAxis>& axes, long row);

//! The columns of a sweep's CSV, in order: row, "sweep_" + each axis' key (the value as given),
//! then the outputs: the inputs as used, the analysed state's, then each state's prefixed
//! "greige_", "dry_", "wet_", "full_".
[[nodiscard]] std::vector<std::string> sweepCsvColumns(const std::vector<SweepAxis>& axes);
void writeSweepCsv(std::ostream& out, const std::vector<SweepAxis>& axes,
                   const std::vector<SweepRow>& rows);
//! {"columns": [...], "rows": [{column: value, ...}, ...]}: the CSV's columns and cells, numbers as
//! numbers, a flat bed's tubular width as null.
void writeSweepJson(std::ostream& out, const std::vector<SweepAxis>& axes,
                    const std::vector<SweepRow>& rows);

// ---- planning ----------------------------------------------------------------------------------

//! What the buyer asks for, in `state`. A target left empty is not checked.
struct PlanTargets {
  std::optional<double> gsm;                 //!< g/m²
  double gsmTolerance = 5.0;                 //!< ± g/m²
  std::optional<double> widthCm;             //!< open width (tubular when widthTubular)
  double widthToleranceCm = 2.5;             //!< ± cm
  bool widthTubular = false;
  std::optional<double> maxShrinkageLengthPct;  //!< greige to `state`
  std::optional<double> maxShrinkageWidthPct;
  FabricState state = FabricState::FullyRelaxed;
  //! Throws InvalidParameterError naming the target ("target_gsm", ...) when below zero.
  void validate() const;
};

//! The choices: each count × gauge × diameter × stitch length is a candidate.
struct PlanRequest {
  PlanTargets targets;
  std::vector<YarnCount> counts;
  std::vector<double> gauges;
  std::vector<double> diameters;
  //! Stitch lengths in mm; empty: 60 lengths per count spanning the knittable tightness factors.
  std::vector<double> stitchLengthsMm;
  MachineSpec machine;  //!< everything but gauge and diameter
  Fibre fibre;
  double minTightness = 1.0;  //!< knittable tightness factors √tex / l[mm], single jersey
  double maxTightness = 1.9;
  std::size_t limit = 20;     //!< candidates returned; 0: all
};

struct PlanCandidate {
  YarnCount count;
  double yarnTex = 0.0;
  double gauge = 0.0;
  double diameter = 0.0;
  double stitchLengthMm = 0.0;
  double tightnessFactor = 0.0;
  double arealDensityGsm = 0.0;
  double openWidthCm = 0.0;
  std::optional<double> tubularWidthCm;
  double shrinkageLengthPct = 0.0;
  double shrinkageWidthPct = 0.0;
  long needles = 0;
  double productionKgPerHour = 0.0;
  double score = 0.0;  //!< Σ (miss / tolerance)²: 0 when every target is hit exactly
  bool meetsTargets = false;
  std::string misses;  //!< which targets it misses, "" when it meets them
};

struct PlanResult {
  bool possible = false;  //!< some knittable candidate meets every target
  std::vector<PlanCandidate> candidates;  //!< those meeting the targets first, then by score
  long evaluated = 0;     //!< knittable candidates looked at
};

//! Throws InvalidParameterError for bad targets, empty choices, or a bad machine.
[[nodiscard]] PlanResult planFabric(const PlanRequest& request, const DimensionalConstants& constants);
[[nodiscard]] nlohmann::json planToJson(const PlanResult& result);
void writePlanCsv(std::ostream& out, const PlanResult& result);

}  // namespace knitsim
