#include "yarn_keys.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/spec/spec.hpp"
#include "../text.hpp"
#include "knitsim/spec/yarn_structure.hpp"

namespace knitsim {

namespace {

using nlohmann::json;

using detail::numberText;

// Typical figures of five commercial yarn types; docs/rendering.md ("Yarn presets") gives each
// figure's source. Twist factors are metric, αm = turns/m / sqrt(Nm) (αm ≈ 30.25 αe).
constexpr std::array kPresets = {
    YarnPreset{"ring-cotton", "ring-spun combed cotton single for knitting", 1, 106.0, 85.0, 0.0,
               TwistDirection::Z, 0.17, 1.54, 3.0, 1.5},
    YarnPreset{"open-end-cotton", "rotor (open-end) spun cotton single", 1, 125.0, 100.0, 0.0,
               TwistDirection::Z, 0.18, 1.54, 2.5, 1.4},
    YarnPreset{"worsted-wool", "two-ply worsted wool (Z singles, S ply twist)", 2, 80.0, 90.0, 0.0,
               TwistDirection::S, 0.45, 1.31, 2.0, 2.0},
    YarnPreset{"acrylic", "two-ply high-bulk acrylic staple yarn for knitting", 2, 70.0, 75.0, 0.0,
               TwistDirection::S, 0.33, 1.17, 2.5, 2.0},
    YarnPreset{"polyester-filament", "flat polyester multifilament with a producer twist", 1, 0.0,
               0.0, 200.0, TwistDirection::Z, 0.35, 1.38, 0.0, 0.0},
};

std::string presetNames() {
  std::string names;
  for (const YarnPreset& p : kPresets) names += (names.empty() ? "" : ", ") + std::string(p.name);
  return names;
}

void checkPlies(double v, const std::string& shown) {
  if (v != std::floor(v) || v < 1 || v > kMaxYarnPlies)
    throw InvalidParameterError("plies", "must be a whole number from 1 to " +
                                             std::to_string(kMaxYarnPlies) + ", got " + shown);
}

void checkTwist(double v, const std::string& shown) {
  if (!std::isfinite(v) || v < 0.0)
    throw InvalidParameterError("twist", "must be a finite number of turns per metre, 0 or more, got " +
                                             shown);
}

void checkFibres(double v, const std::string& shown) {
  if (v != std::floor(v) || v < 1 || v > kMaxFibresPerPly)
    throw InvalidParameterError("fibres", "must be a whole number of fibres per ply from 1 to " +
                                              std::to_string(kMaxFibresPerPly) + ", got " + shown);
}

void checkHairiness(double v, const std::string& shown) {
  if (!std::isfinite(v) || v < 0.0 || v > kMaxHairiness)
    throw InvalidParameterError("hairiness", "must be a number of protruding fibres per mm from 0 to " +
                                                 numberText(kMaxHairiness) + ", got " + shown);
}

void checkHairLength(double v, const std::string& shown) {
  if (!std::isfinite(v) || v < 0.0 || v > kMaxHairLengthMm)
    throw InvalidParameterError("hair_length", "must be a length in mm from 0 to " +
                                                   numberText(kMaxHairLengthMm) + ", got " + shown);
}

// The yarn's linear density: the count's, or else the tex of the yarn drawn, from its diameter
// (d = 4.44e-3 · sqrt(tex / ρ) cm inverted), so the default twist suits the yarn's thickness.
double yarnTex(const FabricSpec& spec) {
  if (spec.yarnCount) return spec.yarnCount->tex();
  if (std::isfinite(spec.loop.yarnDiameter) && spec.loop.yarnDiameter > 0.0 &&
      std::isfinite(spec.fibreDensity) && spec.fibreDensity > 0.0) {
    const double ratio = spec.loop.yarnDiameter / 0.0444;
    return spec.fibreDensity * ratio * ratio;
  }
  return kDefaultYarnCount.tex();
}

}  // namespace

TwistDirection parseTwistDirection(std::string_view text) {
  if (text == "S" || text == "s") return TwistDirection::S;
  if (text == "Z" || text == "z") return TwistDirection::Z;
  throw InvalidParameterError("twist_direction",
                              "must be S or Z (ISO 2: the plies of an S yarn held vertically follow "
                              "the middle of the letter S), got " + quoteInput(text));
}

std::string_view toString(TwistDirection direction) {
  return direction == TwistDirection::S ? "S" : "Z";
}

std::span<const YarnPreset> yarnPresets() { return kPresets; }

const YarnPreset& yarnPreset(std::string_view name) {
  for (const YarnPreset& p : kPresets)
    if (p.name == name) return p;
  throw InvalidParameterError("yarn_preset", "must be one of " + presetNames() + ", got " +
                                                 quoteInput(name));
}

double defaultTwistPerMetre(const YarnPreset& preset, int plies, double tex) {
  if (preset.twistPerMetre > 0.0) return preset.twistPerMetre;
  if (!(tex > 0.0)) return 0.0;
  const double factor = plies > 1 && preset.plyTwistFactor > 0.0 ? preset.plyTwistFactor
                                                                 : preset.singlesTwistFactor;
  return factor * std::sqrt(1000.0 / tex);  // Nm = 1000 / tex of the resultant yarn
}

double surfaceHelixAngle(double diameterMm, double twistPerMetre) {
  return std::atan(std::numbers::pi * diameterMm * twistPerMetre / 1000.0);
}

ResolvedYarn resolveYarnStructure(const FabricSpec& spec) {
  const YarnStructure& y = spec.yarnStructure;
  const YarnPreset& preset = yarnPreset(y.preset.empty() ? "ring-cotton" : y.preset);
  ResolvedYarn out;
  const int countPlies = spec.yarnCount ? spec.yarnCount->plies : 1;
  if (y.plies) {
    checkPlies(*y.plies, std::to_string(*y.plies));
    if (spec.yarnCount && countPlies > 1 && countPlies != *y.plies)
      throw InvalidParameterError("plies", "is " + std::to_string(*y.plies) + " but yarn_count " +
                                               toString(*spec.yarnCount) + " names " +
                                               std::to_string(countPlies) + " plies");
    out.plies = *y.plies;
  } else if (countPlies > 1) {
    if (countPlies > kMaxYarnPlies)
      throw InvalidParameterError("plies", "yarn_count " + toString(*spec.yarnCount) + " names " +
                                               std::to_string(countPlies) + " plies; at most " +
                                               std::to_string(kMaxYarnPlies) + " can be drawn");
    out.plies = countPlies;
  } else {
    out.plies = y.preset.empty() ? 1 : preset.plies;
  }
  out.tex = yarnTex(spec);
  out.twistPerMetre = y.twist ? *y.twist : defaultTwistPerMetre(preset, out.plies, out.tex);
  checkTwist(out.twistPerMetre, numberText(out.twistPerMetre));
  // A plied yarn defaults to S ply twist (on Z singles), a single to Z, unless the preset says.
  out.direction = y.direction ? *y.direction
                              : (y.preset.empty() ? (out.plies > 1 ? TwistDirection::S : TwistDirection::Z)
                                                  : preset.direction);
  if (y.fibres) {
    checkFibres(*y.fibres, std::to_string(*y.fibres));
    out.fibresPerPly = *y.fibres;
  } else {
    const double perPly = out.tex / out.plies / preset.fibreTex;
    out.fibresPerPly = static_cast<int>(std::clamp(std::round(perPly), 1.0,
                                                   static_cast<double>(kMaxFibresPerPly)));
  }
  out.hairiness = y.hairiness.value_or(preset.hairiness);
  checkHairiness(out.hairiness, numberText(out.hairiness));
  out.hairLengthMm = y.hairLength.value_or(preset.hairLengthMm);
  checkHairLength(out.hairLengthMm, numberText(out.hairLengthMm));
  // The helix angle at the surface of the thickest yarn. A twist given past the limit is an
  // error; a default one (from a count finer than the diameter drawn, or a thicker stripe) is
  // held at the limit.
  double thickest = spec.loop.yarnDiameter;
  for (double d : spec.courseYarnDiameters) thickest = std::max(thickest, d);
  if (std::isfinite(thickest) && thickest > 0.0) {
    const double degrees = surfaceHelixAngle(thickest, out.twistPerMetre) * 180.0 / std::numbers::pi;
    const double limit = std::tan(kMaxSurfaceHelixDegrees * std::numbers::pi / 180.0) /
                         (std::numbers::pi * thickest) * 1000.0;
    if (degrees > kMaxSurfaceHelixDegrees && !y.twist) out.twistPerMetre = limit;
    else if (degrees > kMaxSurfaceHelixDegrees) {
      throw InvalidParameterError(
          "twist", numberText(out.twistPerMetre) + " turns per metre on a " + numberText(thickest) +
                       " mm yarn winds its surface at " + numberText(std::round(degrees * 10) / 10) +
                       "° to the axis, past the " + numberText(kMaxSurfaceHelixDegrees) +
                       "° no yarn holds; at most " + numberText(std::floor(limit)) +
                       " turns per metre for this diameter");
    }
  }
  return out;
}

namespace detail {

namespace {

bool isYarnKey(std::string_view key) {
  return key == "plies" || key == "twist" || key == "twist_direction" || key == "fibres" ||
         key == "hairiness" || key == "hair_length" || key == "yarn_preset";
}

void setPreset(FabricSpec& spec, const std::string& name) {
  const YarnPreset& preset = yarnPreset(name);
  spec.yarnStructure.preset = std::string(preset.name);
  // The preset's fibre sets d from the count as the fibre preset does, unless a density was given.
  if (!spec.explicitKeys.contains("fibre_density")) spec.fibreDensity = preset.fibreDensity;
}

}  // namespace

bool setYarnKeyFromText(FabricSpec& spec, std::string_view key, const std::string& text) {
  if (!isYarnKey(key)) return false;
  const std::string field(key);
  YarnStructure& y = spec.yarnStructure;
  const std::string shown = quoteInput(text);
  if (key == "yarn_preset") {
    setPreset(spec, text);
  } else if (key == "twist_direction") {
    y.direction = parseTwistDirection(text);
  } else if (key == "plies" || key == "fibres") {
    long v = 0;
    try {
      v = parseWholeNumber(field, text);
    } catch (const InvalidParameterError&) {
      v = -1;
    }
    if (key == "plies") {
      checkPlies(static_cast<double>(v), shown);
      y.plies = static_cast<int>(v);
    } else {
      checkFibres(static_cast<double>(v), shown);
      y.fibres = static_cast<int>(v);
    }
  } else if (key == "hair_length") {
    const double v = parseLengthMm(field, text);
    checkHairLength(v, shown);
    y.hairLength = v;
  } else {
    const double v = parseFiniteNumber(field, text);
    if (key == "twist") {
      checkTwist(v, shown);
      y.twist = v;
    } else {
      checkHairiness(v, shown);
      y.hairiness = v;
    }
  }
  spec.explicitKeys.insert(field);
  return true;
}

bool setYarnKeyFromJson(FabricSpec& spec, std::string_view key, const json& value) {
  if (!isYarnKey(key)) return false;
  const std::string field(key);
  if (key == "yarn_preset" || key == "twist_direction" || (key == "hair_length" && value.is_string())) {
    if (!value.is_string())
      throw InvalidParameterError(field, "must be a string, got " + value.dump(-1, ' ', true,
                                                                             json::error_handler_t::replace)
                                                                        .substr(0, kMaxQuotedInput));
    return setYarnKeyFromText(spec, key, value.get<std::string>());
  }
  const std::string shown = value.dump(-1, ' ', true, json::error_handler_t::replace).substr(0, kMaxQuotedInput);
  if (!value.is_number()) {
    const char* what = key == "plies" ? "a whole number from 1 to 6"
                       : key == "fibres" ? "a whole number of fibres per ply"
                                         : "a number (a JSON number)";
    throw InvalidParameterError(field, std::string("must be ") + what + ", got " + shown);
  }
  const double v = value.get<double>();
  YarnStructure& y = spec.yarnStructure;
  if (key == "plies") {
    checkPlies(v, shown);
    y.plies = static_cast<int>(v);
  } else if (key == "fibres") {
    checkFibres(v, shown);
    y.fibres = static_cast<int>(v);
  } else if (key == "twist") {
    checkTwist(v, shown);
    y.twist = v;
  } else if (key == "hairiness") {
    checkHairiness(v, shown);
    y.hairiness = v;
  } else {
    checkHairLength(v, shown);
    y.hairLength = v;
  }
  spec.explicitKeys.insert(field);
  return true;
}

void yarnKeysToJson(const FabricSpec& spec, json& out) {
  const YarnStructure& y = spec.yarnStructure;
  if (!y.preset.empty()) out["yarn_preset"] = y.preset;
  if (y.plies) out["plies"] = *y.plies;
  if (y.twist) out["twist"] = *y.twist;
  if (y.direction) out["twist_direction"] = std::string(toString(*y.direction));
  if (y.fibres) out["fibres"] = *y.fibres;
  if (y.hairiness) out["hairiness"] = *y.hairiness;
  if (y.hairLength) out["hair_length"] = *y.hairLength;
}

}  // namespace detail

}  // namespace knitsim
