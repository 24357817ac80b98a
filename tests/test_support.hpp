#pragma once
// Seeded randomness for property tests: every failure message prints the seed and the inputs.

#include <cstdint>
#include <cstdlib>
#include <string>
#include <ostream>
#include <random>

#include "knitsim/errors.hpp"
#include "knitsim/fabric.hpp"

namespace knitsim::test {

//! Unoptimised or instrumented builds (the sanitizer preset builds at -O1 with ASan and UBSan)
//! run the heaviest property tests on fewer inputs, so `ctest --preset asan` finishes in minutes;
//! the release suite runs them in full.
#if defined(__SANITIZE_ADDRESS__) || !defined(__OPTIMIZE__)
inline constexpr bool kOptimizedBuild = false;
#else
inline constexpr bool kOptimizedBuild = true;
#endif

inline std::uint32_t testSeed(std::uint32_t salt = 0) {
  if (const char* env = std::getenv("KNITSIM_TEST_SEED")) return static_cast<std::uint32_t>(std::stoul(env)) + salt;
  return 20261213u + salt;
}

//! Plausible but varied loop parameters: W in [0.3, 3], H/W in [0.8, 2.2], C/H in [0.4, 0.9],
//! T/W in [0.1, 0.8], d/W in [0.05, 0.4].
inline LoopParameters randomLoop(std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  LoopParameters p;
  p.loopWidth = in(0.3, 3.0);
  p.loopHeight = p.loopWidth * in(0.8, 2.2);
  p.courseSpacing = p.loopHeight * in(0.4, 0.9);
  p.thickness = p.loopWidth * in(0.1, 0.8);
  p.yarnDiameter = p.loopWidth * in(0.05, 0.4);
  return p;
}

//! The field named by the InvalidParameterError that `f` throws, or "(no error)".
template <class F>
std::string fieldOf(F&& f) {
  try {
    f();
  } catch (const InvalidParameterError& e) {
    return e.field();
  }
  return "(no error)";
}

//! Length of one loop's centreline by a fine polyline: an estimate independent of the library's
//! quadrature (its error is far below the tolerances it is used with).
inline double polylineLoopLength(const LoopCenterline& c, int steps = 20000) {
  double length = 0.0;
  Vec3 prev = c.curve.point(0.0);
  for (int k = 1; k <= steps; ++k) {
    const Vec3 p = c.curve.point(static_cast<double>(k) / steps);
    length += (p - prev).norm();
    prev = p;
  }
  return length;
}

}  // namespace knitsim::test

namespace knitsim {
// Found by argument-dependent lookup, so failure messages can print parameters.
inline std::ostream& operator<<(std::ostream& os, const LoopParameters& p) {
  return os << "{W=" << p.loopWidth << " H=" << p.loopHeight << " d=" << p.yarnDiameter
            << " C=" << p.courseSpacing << " T=" << p.thickness << "}";
}
}  // namespace knitsim
