#include "knitsim/machine/knitting_machine.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>

#include "knitsim/errors.hpp"
#include "../text.hpp"

namespace knitsim {

namespace {

std::string lower(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == ' ' || c == '\t') continue;
    out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

bool isPositiveWhole(double v, double limit) {
  return std::isfinite(v) && v >= 1.0 && v <= limit && v == std::floor(v);
}

// Densities: Morton & Hearle, Physical Properties of Textile Fibres (4th ed., 2008), table of fibre
// densities. Regains: ASTM D1909, Standard Tables of Commercial Moisture Regains for Textile Fibers.
constexpr double kElastaneDensity = 1.21;
constexpr double kElastaneRegain = 0.013;
const std::array<Fibre, 6> kPresets = {
    Fibre{"cotton", 1.54, 0.085},    Fibre{"polyester", 1.38, 0.004},
    Fibre{"viscose", 1.52, 0.11},    Fibre{"wool", 1.31, 0.136},
    Fibre{"acrylic", 1.17, 0.015},   Fibre{"elastane", kElastaneDensity, kElastaneRegain},
};

[[noreturn]] void fibreError(const std::string& text) {
  std::string names;
  for (const Fibre& f : kPresets) names += f.name + ", ";
  throw InvalidParameterError("fibre", "must be one of " + names +
                                           "cotton/elastane or cotton/elastane:P (P % elastane, "
                                           "0 < P <= 30), got '" + text + "'");
}

}  // namespace

MachineType parseMachineType(const std::string& text) {
  const std::string s = lower(text);
  if (s == "circular") return MachineType::Circular;
  if (s == "flat") return MachineType::Flat;
  throw InvalidParameterError("machine", "must be circular or flat, got '" + text + "'");
}

std::string toString(MachineType type) {
  return type == MachineType::Flat ? "flat" : "circular";
}

void MachineSpec::validate() const {
  if (!std::isfinite(gauge) || gauge < kMinGauge || gauge > kMaxGauge)
    throw InvalidParameterError("gauge", "must be from 3 to 60 needles per inch, got " + detail::numberText(gauge));
  if (!std::isfinite(diameter) || diameter < kMinMachineDiameter || diameter > kMaxMachineDiameter)
    throw InvalidParameterError("machine_diameter",
                                "must be from 5 to 60 inches, got " + detail::numberText(diameter));
  if (!isPositiveWhole(feeders, kMaxFeeders))
    throw InvalidParameterError("feeders", "must be a positive whole number up to 1000, got " +
                                               detail::numberText(feeders));
  if (!std::isfinite(rpm) || rpm < 0.0)
    throw InvalidParameterError("rpm", "must be a finite number of revolutions per minute >= 0, "
                                       "got " + detail::numberText(rpm));
  if (!std::isfinite(efficiency) || efficiency < 0.0 || efficiency > 1.0)
    throw InvalidParameterError("efficiency", "must be a fraction from 0 to 1, got " +
                                                  detail::numberText(efficiency));
  if (needles && !isPositiveWhole(*needles, kMaxNeedles))
    throw InvalidParameterError("needles", "must be a positive whole number up to 100000, got " +
                                               detail::numberText(*needles));
  if (type == MachineType::Flat && !needles)
    throw InvalidParameterError("needles", "a flat machine needs the needles in work "
                                           "(--needles N)");
}

long MachineSpec::needleCount() const {
  if (needles) return std::lround(*needles);
  return std::lround(std::numbers::pi * diameter * gauge);
}

long MachineSpec::coursesPerRevolution() const { return std::lround(feeders); }

std::span<const Fibre> fibrePresets() { return kPresets; }

Fibre parseFibre(const std::string& text) {
  const std::string s = lower(text);
  for (const Fibre& f : kPresets)
    if (s == f.name) return f;
  for (const std::string prefix : {"cotton/elastane", "cotton-elastane"}) {
    if (s.rfind(prefix, 0) != 0) continue;
    double percent = 5.0;
    std::string rest = s.substr(prefix.size());
    if (!rest.empty()) {
      if (rest[0] != ':') fibreError(text);
      rest = rest.substr(1);
      if (!rest.empty() && rest.back() == '%') rest.pop_back();
      const auto [ptr, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), percent);
      if (rest.empty() || ec != std::errc() || ptr != rest.data() + rest.size() ||
          !std::isfinite(percent) || percent <= 0.0 || percent > 30.0)
        fibreError(text);
    }
    const double w = percent / 100.0;
    const Fibre& cotton = kPresets[0];
    Fibre blend;
    blend.name = "cotton/elastane:" + detail::numberText(percent);
    blend.density = 1.0 / ((1.0 - w) / cotton.density + w / kElastaneDensity);
    blend.moistureRegain = (1.0 - w) * cotton.moistureRegain + w * kElastaneRegain;
    return blend;
  }
  fibreError(text);
}

}  // namespace knitsim
