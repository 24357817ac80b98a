#pragma once
// `knitsim analyze`: the fabric's properties (loop length, Munden's constants, cover, areal
// density) and whether its yarns pass through each other.

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace knitsim::cli {

//! Registers the analyze subcommand.
void addAnalyzeCommand(CLI::App& app, Action& action);

}  // namespace knitsim::cli
