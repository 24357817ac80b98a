// libFuzzer target for the constants files of `--constants FILE.json` and for sweep axes: any bytes
// must give constants or InvalidInputError (or a JSON parse error), never a crash. Built and run as
// docs/fuzzing.md shows.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "knitsim/analysis/engineering.hpp"
#include "knitsim/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto object = nlohmann::json::parse(text);
    const knitsim::DimensionalConstants c = knitsim::parseDimensionalConstants(object, "fuzz");
    knitsim::EngineeringInputs in;
    in.stitchLengthMm = 2.9;
    in.yarnTex = 19.7;
    (void)knitsim::analyzeEngineering(in, c);
  } catch (const nlohmann::json::exception&) {
  } catch (const knitsim::InvalidInputError&) {
  }
  try {
    (void)knitsim::parseSweepAxis(text);
  } catch (const knitsim::InvalidInputError&) {
  }
  return 0;
}
