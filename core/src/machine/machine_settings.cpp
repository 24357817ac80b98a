#include "knitsim/machine/machine_settings.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <sstream>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"
#include "knitsim/spec/spec.hpp"
#include "../text.hpp"

namespace knitsim {

namespace {

[[noreturn]] void stitchLengthError(const std::string& message) {
  throw InvalidParameterError("stitch_length", message);
}

std::string formatLength(double mm) {
  std::ostringstream s;
  s.precision(4);
  s << mm << " mm";
  return s.str();
}

// The absolute bounds of LoopParameters::validate for one length.
void checkLength(const char* field, double mm) {
  if (!(mm >= kMinLengthMm && mm <= kMaxLengthMm)) {
    std::ostringstream msg;
    msg << "must be from " << kMinLengthMm << " to " << kMaxLengthMm << " mm, got " << mm;
    throw InvalidParameterError(field, msg.str());
  }
}

}  // namespace

RelaxationState parseRelaxationState(const std::string& text) {
  const std::string s = detail::normalisedName(text);
  if (s == "dry-relaxed" || s == "dry") return RelaxationState::DryRelaxed;
  if (s == "wet-relaxed" || s == "wet") return RelaxationState::WetRelaxed;
  if (s == "fully-relaxed" || s == "full" || s == "fully") return RelaxationState::FullyRelaxed;
  throw InvalidParameterError("relaxation_state", "must be dry-relaxed, wet-relaxed or "
                                                  "fully-relaxed, got " + quoteInput(text));
}

std::string toString(RelaxationState state) {
  switch (state) {
    case RelaxationState::DryRelaxed: return "dry-relaxed";
    case RelaxationState::WetRelaxed: return "wet-relaxed";
    case RelaxationState::FullyRelaxed: return "fully-relaxed";
  }
  return "dry-relaxed";
}

MundenConstants mundenConstants(RelaxationState state) {
  switch (state) {
    case RelaxationState::DryRelaxed: return {5.0, 3.8, 19.0, 1.32};
    case RelaxationState::WetRelaxed: return {5.3, 4.1, 21.6, 1.29};
    case RelaxationState::FullyRelaxed: return {5.5, 4.2, 23.1, 1.31};
  }
  return {5.0, 3.8, 19.0, 1.32};
}

double loopHeightForLoopLength(const LoopParameters& loop, double target) {
  if (!std::isfinite(target) || target <= 0.0) {
    std::ostringstream msg;
    msg << "must be a finite length in mm greater than 0, got " << target;
    stitchLengthError(msg.str());
  }
  LoopParameters trial = loop;
  trial.loopHeight = loop.loopWidth;  // a valid H, so that validate() names the real culprit
  trial.validate();
  const auto excess = [&](double height) {
    trial.loopHeight = height;
    return loopLength(trial) - target;
  };
  // Bracket within the loop heights the model takes: the flattest loop is the shortest; a loop at
  // least as tall as L is longer than L (it climbs H and comes back down).
  // (A hair inside the ratio bounds, so that rounding in H/W does not put them outside.)
  const double lowest = kMinHeightRatio * loop.loopWidth * (1.0 + 1e-9);
  const double highest = kMaxHeightRatio * loop.loopWidth * (1.0 - 1e-9);
  double lo = lowest;
  double hi = std::min(target, highest);
  if (hi <= lo) hi = highest;
  double fLo = excess(lo);
  double fHi = excess(hi);
  if (fLo >= 0.0) {
    std::ostringstream msg;
    msg << "a loop of width " << loop.loopWidth << " mm and thickness " << loop.thickness
        << " mm is already " << fLo + target << " mm long at its lowest loop height ("
        << kMinHeightRatio << " W); " << target << " mm cannot be reached by any loop height";
    stitchLengthError(msg.str());
  }
  if (fHi <= 0.0) {
    std::ostringstream msg;
    msg << "no loop height up to " << kMaxHeightRatio << " W = " << hi
        << " mm gives a loop " << target << " mm long (the loop width is " << loop.loopWidth
        << " mm)";
    stitchLengthError(msg.str());
  }
  // Illinois regula falsi: bracketing like bisection, superlinear like the secant.
  int side = 0;
  double height = hi;
  for (int iteration = 0; iteration < 200; ++iteration) {
    height = (lo * fHi - hi * fLo) / (fHi - fLo);
    const double f = excess(height);
    if (std::abs(f) <= 1e-13 * target || hi - lo <= 1e-14 * hi) break;
    if ((f > 0.0) == (fHi > 0.0)) {
      hi = height;
      fHi = f;
      if (side == 1) fLo *= 0.5;
      side = 1;
    } else {
      lo = height;
      fLo = f;
      if (side == -1) fHi *= 0.5;
      side = -1;
    }
  }
  return height;
}

namespace {

// A value derived from a machine setting is out of the model's range: say which setting gave it.
// A value the user gave is named as itself.
template <typename Check>
void checkDerived(const FabricSpec& spec, const char* source, const std::string& what,
                  const Check& check) {
  try {
    check();
  } catch (const InvalidParameterError& e) {
    if (spec.explicitKeys.contains(e.field())) throw;
    throw InvalidParameterError(source, "gives " + what + " out of range (" + e.what() + ")");
  }
}

}  // namespace

FabricSpec resolveFabricSpec(const FabricSpec& given) {
  FabricSpec spec = given;
  // A knitout program's carriers colour its fabric in the order they come in: colours past those
  // given with `colors` come from a fixed palette, so that every carrier is told apart.
  if (!spec.knitoutFile.empty() && spec.colorwork && spec.colorworkFile.empty() &&
      spec.colorwork->palette.empty()) {
    static const std::array<Rgb, 10> kCarrierPalette = {{{0.93F, 0.90F, 0.84F},
                                                         {0.16F, 0.23F, 0.45F},
                                                         {0.70F, 0.15F, 0.14F},
                                                         {0.85F, 0.65F, 0.13F},
                                                         {0.20F, 0.45F, 0.25F},
                                                         {0.45F, 0.25F, 0.50F},
                                                         {0.10F, 0.10F, 0.10F},
                                                         {0.90F, 0.45F, 0.20F},
                                                         {0.40F, 0.65F, 0.80F},
                                                         {0.55F, 0.40F, 0.30F}}};
    const int needed = *std::max_element(spec.colorwork->cells.begin(), spec.colorwork->cells.end()) + 1;
    for (size_t k = spec.courseColors.size(); k < static_cast<size_t>(needed); ++k)
      spec.courseColors.push_back(kCarrierPalette[k % kCarrierPalette.size()]);
  }
  const auto isExplicit = [&](std::string_view key) { return spec.explicitKeys.contains(key); };
  // No yarn named and no diameter given: the default yarn, whose diameter is the default d.
  const bool defaultYarn = !spec.yarnCount && !isExplicit("yarn_diameter") &&
                           !isExplicit("yarn_diameters") && spec.courseYarnDiameters.empty() &&
                           spec.loop.yarnDiameter == LoopParameters{}.yarnDiameter;
  if (defaultYarn) spec.yarnCount = kDefaultYarnCount;
  const char* diameterSource = nullptr;  // the setting d was derived from, if any
  const bool countGivesDiameter = !defaultYarn || isExplicit("fibre_density");
  if (spec.yarnCount && !isExplicit("yarn_diameter") && countGivesDiameter) {
    if (!std::isfinite(spec.yarnCount->value) || spec.yarnCount->value <= 0.0)
      throw InvalidParameterError("yarn_count", "must be a finite count greater than 0, got " +
                                                    toString(*spec.yarnCount));
    if (spec.yarnCount->plies < 1 || spec.yarnCount->plies > kMaxPlies)
      throw InvalidParameterError("yarn_count", "the plies must be a whole number from 1 to " +
                                                    std::to_string(kMaxPlies));
    const double tex = spec.yarnCount->tex();
    if (!std::isfinite(tex))
      throw InvalidParameterError("yarn_count", "gives no finite linear density, got " +
                                                    toString(*spec.yarnCount));
    spec.loop.yarnDiameter = yarnDiameterFromTex(tex, spec.fibreDensity);
    diameterSource = isExplicit("yarn_count") || isExplicit("yarn_tex")
                         ? (isExplicit("yarn_tex") ? "yarn_tex" : "yarn_count")
                         : "fibre_density";
    checkDerived(spec, diameterSource, "a yarn diameter of " + formatLength(spec.loop.yarnDiameter),
                 [&] { checkLength("yarn_diameter", spec.loop.yarnDiameter); });
  }
  if (spec.stitchLength) {
    const double l = *spec.stitchLength;
    if (!std::isfinite(l) || l <= 0.0) {
      std::ostringstream msg;
      msg << "must be a finite length in mm greater than 0, got " << l;
      stitchLengthError(msg.str());
    }
    checkDerived(spec, "stitch_length", "a length", [&] { checkLength("stitch_length", l); });
    // courses/cm = Kc / l with l in cm = L / 10, so C [mm] = 10 / (courses/cm) = L / Kc.
    const MundenConstants k = mundenConstants(spec.relaxationState);
    if (!isExplicit("loop_width")) spec.loop.loopWidth = l / k.kw;
    if (!isExplicit("course_spacing")) spec.loop.courseSpacing = l / k.kc;
    if (!isExplicit("loop_height")) {
      // The bracket below assumes W, d and T inside the model's range, so check them first.
      checkDerived(spec, "stitch_length", "a loop width of " + formatLength(spec.loop.loopWidth),
                   [&] {
                     LoopParameters trial = spec.loop;
                     trial.loopHeight = trial.loopWidth;
                     trial.validate();
                   });
      spec.loop.loopHeight = loopHeightForLoopLength(spec.loop, l);
    }
  }
  // A derived value out of the model's range names the setting it came from (a value given
  // explicitly is named as itself).
  try {
    spec.loop.validate();
  } catch (const InvalidParameterError& e) {
    if (isExplicit(e.field())) throw;
    if (e.field() == "yarn_diameter" && diameterSource)
      throw InvalidParameterError(diameterSource, "gives a yarn diameter of " +
                                                      formatLength(spec.loop.yarnDiameter) +
                                                      " out of range (" + e.what() + ")");
    if (spec.stitchLength)
      throw InvalidParameterError("stitch_length",
                                  "gives loop parameters out of range (" + std::string(e.what()) + ")");
    throw;
  }
  return spec;
}

std::optional<std::string> tightnessWarning(const FabricSpec& spec) {
  const auto isExplicit = [&](std::string_view key) { return spec.explicitKeys.contains(key); };
  if (!spec.yarnCount) return std::nullopt;
  if (!isExplicit("yarn_count") && !isExplicit("yarn_tex") && !isExplicit("stitch_length"))
    return std::nullopt;  // geometry alone: the yarn is nobody's choice
  const double tex = spec.yarnCount->tex();
  const double l = spec.stitchLength ? *spec.stitchLength : loopLength(spec.loop);
  const double k = std::sqrt(tex) / l;
  if (!std::isfinite(k) || (k >= kMinKnittableTightness && k <= kMaxKnittableTightness))
    return std::nullopt;
  std::ostringstream msg;
  msg.precision(3);
  msg << "tightness_factor: sqrt(tex) / l = sqrt(" << tex << ") / " << l << " mm = " << k
      << " is outside the " << kMinKnittableTightness << " to " << kMaxKnittableTightness
      << " a single jersey can be knitted at ("
      << (k < kMinKnittableTightness ? "too slack: the loops would not hold their shape"
                                     : "too tight: the needles could not draw the loops")
      << "); the model computes it anyway";
  return msg.str();
}

}  // namespace knitsim
