#include "stitch_keys.hpp"

#include <nlohmann/json.hpp>

#include "knitsim/errors.hpp"
#include "knitsim/stitch/knitout.hpp"
#include "knitsim/stitch/knitout_chart.hpp"
#include "knitsim/stitch/knitout_layers.hpp"
#include "knitsim/stitch/knitout_moves.hpp"

namespace knitsim::detail {

namespace {

using nlohmann::json;

void setMaxFloat(FabricSpec& spec, double v, const std::string& shown) {
  if (v != std::floor(v) || v < 1 || v > 1000)
    throw InvalidParameterError("max_float",
                                "must be a whole number of needles from 1 to 1000, got " + shown);
  spec.maxFloat = static_cast<int>(v);
}

// A stitch source (a built-in name, a chart file, a knitout program) replaces the one before it
// and what was read from it.
void clearStitchSource(FabricSpec& spec) {
  spec.patternName.clear();
  spec.chartFile.clear();
  spec.knitoutFile.clear();
  spec.twoLayer.reset();
  spec.loopMoves.reset();
}

void setPatternName(FabricSpec& spec, const std::string& name) {
  spec.pattern = builtinPattern(name);
  clearStitchSource(spec);
  spec.patternName = name;
}

// A knitout program's body: its size is the fabric's unless given, and its gauge gives the needle
// pitch W unless W is given.
void takeKnitoutBody(FabricSpec& spec, const knitout::StitchGraph& graph, const std::string& file,
                     int courses, int wales) {
  spec.knitoutFile = file;
  if (!spec.explicitKeys.contains("courses")) spec.courses = courses;
  if (!spec.explicitKeys.contains("wales")) spec.wales = wales;
  if (graph.headers().gauge && *graph.headers().gauge > 0 && !spec.explicitKeys.contains("loop_width"))
    spec.loop.loopWidth = 25.4 / *graph.headers().gauge;
}

}  // namespace

bool setStitchKeyFromText(FabricSpec& spec, std::string_view key, const std::string& text) {
  if (key == "pattern") {
    setPatternName(spec, text);
  } else if (key == "chart") {
    spec.pattern = loadChartFile(text);
    clearStitchSource(spec);
    spec.chartFile = text;
  } else if (key == "knitout") {
    const knitout::StitchGraph graph = knitout::loadKnitoutFile(text);
    clearStitchSource(spec);
    if (graph.twoLayerLine() != 0) {
      // Two layers: the body's loops in yarn order (knitsim/stitch/knitout_layers.hpp) give the
      // geometry; the pattern is their chart, one cell a loop.
      auto body = std::make_shared<const TwoLayerBody>(knitout::twoLayerBody(graph, text));
      spec.pattern = twoLayerChart(*body);
      // A jacquard's carriers colour its cells in the order they come in (a --colorwork file is
      // kept, and refused by Fabric).
      if (spec.colorworkFile.empty()) spec.colorwork = twoLayerColorChart(*body);
      takeKnitoutBody(spec, graph, text, static_cast<int>(body->courses.size()), body->cellsPerCourse());
      spec.twoLayer = std::move(body);
      spec.explicitKeys.insert(std::string(key));
      return true;
    }
    // One layer: the body is a whole fabric; its smallest repeat is what the geometry builds once.
    const StitchChart body = knitout::knitoutStitchChart(graph, text);
    // Loops moved to other needles are drawn cell by cell: the repeat is the whole body.
    if (auto moves = knitout::loopMoves(graph, text)) {
      spec.pattern = body;
      spec.loopMoves = std::make_shared<const LoopMoves>(std::move(*moves));
    } else {
      spec.pattern = smallestRepeat(body);
    }
    // Several carriers in the body: the fabric is a colourwork of the carriers (stripes or
    // jacquard), coloured by `colors` in the order the program brings them in.
    if (auto colors = knitout::knitoutColorChart(graph, text)) {
      spec.colorwork = smallestRepeat(*colors);
      spec.colorworkFile.clear();
    } else if (spec.colorworkFile.empty()) {
      spec.colorwork.reset();
    }
    takeKnitoutBody(spec, graph, text, body.rows(), body.columns());
  } else if (key == "colorwork") {
    spec.colorwork = loadColorChart(text);
    spec.colorworkFile = text;
  } else if (key == "max_float") {
    double v = 0.0;
    try {
      size_t used = 0;
      v = std::stod(text, &used);
      if (used != text.size()) v = -1;
    } catch (const std::exception&) {
      v = -1;
    }
    setMaxFloat(spec, v, "'" + text.substr(0, 40) + "'");
  } else {
    return false;
  }
  spec.explicitKeys.insert(std::string(key));
  return true;
}

bool setStitchKeyFromJson(FabricSpec& spec, std::string_view key, const json& value) {
  if (key == "pattern" && value.is_array()) {
    std::vector<std::string> rows;
    for (const json& row : value) {
      if (!row.is_string())
        throw InvalidParameterError("pattern", "must be a built-in name or an array of chart row "
                                               "strings (top row first), e.g. [\"KP\", \"PK\"]");
      rows.push_back(row.get<std::string>());
    }
    spec.pattern = chartFromRows(rows);
    spec.patternName.clear();
    spec.chartFile.clear();
    spec.twoLayer.reset();
    spec.loopMoves.reset();
    spec.explicitKeys.insert("pattern");
    return true;
  }
  if (key == "max_float") {
    if (!value.is_number())
      throw InvalidParameterError("max_float", "must be a whole number of needles from 1 to 1000");
    setMaxFloat(spec, value.get<double>(), value.dump());
    spec.explicitKeys.insert("max_float");
    return true;
  }
  if (key == "pattern" || key == "chart" || key == "colorwork" || key == "knitout") {
    if (!value.is_string())
      throw InvalidParameterError(std::string(key), key == "pattern"
                                                        ? "must be a built-in name or an array of chart rows"
                                                        : "must be a file name (a JSON string)");
    return setStitchKeyFromText(spec, key, value.get<std::string>());
  }
  return false;
}

void stitchKeysToJson(const FabricSpec& spec, json& out) {
  if (!spec.knitoutFile.empty()) {
    out["knitout"] = spec.knitoutFile;
  } else if (!spec.chartFile.empty()) {
    out["chart"] = spec.chartFile;
  } else if (!spec.patternName.empty()) {
    if (spec.patternName != "jersey") out["pattern"] = spec.patternName;
  } else {
    // Rows in the chart file's orientation: the top row (last course) first.
    json rows = json::array();
    const std::string text = chartToText(spec.pattern);
    size_t start = 0;
    while (start < text.size()) {
      const size_t end = text.find('\n', start);
      rows.push_back(text.substr(start, end - start));
      start = end + 1;
    }
    out["pattern"] = rows;
  }
  if (!spec.colorworkFile.empty()) out["colorwork"] = spec.colorworkFile;
  if (spec.maxFloat != 5) out["max_float"] = spec.maxFloat;
}

}  // namespace knitsim::detail
