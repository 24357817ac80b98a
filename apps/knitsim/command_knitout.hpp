#pragma once
// Knitting-machine programs: graph (the stitch graph as JSON), chart (the fabric as a chart),
// lint (warnings with line numbers) and knitout (a program that knits a chart).

#include <string>

#include "commands.hpp"
#include "knitsim/stitch/knitout.hpp"

namespace knitsim::cli {

void addKnitoutCommands(CLI::App& app, Action& action);

// In command_knitout_chart.cpp, apart from the mesh writers' headers (knitsim/io/io.hpp).
//! What `knitsim chart` prints: comment lines, then the chart (ChartError for two layers).
[[nodiscard]] std::string chartCommandText(const knitout::StitchGraph& graph, const std::string& source,
                                           bool bodyOnly);
//! The program `knitsim knitout` writes; the pattern (default jersey) or the chart file, and a
//! colour chart file (.txt digits or .png) for one carrier per colour, from `carrier` on;
//! `jacquard` "birdseye" or "ladder" for a double-bed jacquard with that backing ("" for none).
[[nodiscard]] std::string knitoutProgramText(const std::string& pattern, const std::string& chartPath,
                                             const std::string& colorworkPath, int courses,
                                             int wales, bool bindOff, bool hook,
                                             const std::string& carrier, double gauge,
                                             const std::string& jacquard = "");

}  // namespace knitsim::cli
