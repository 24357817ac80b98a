#pragma once
// `knitsim export FILE`: the swept fabric as a mesh file, its format named by the extension.

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace knitsim::cli {

//! Registers the export subcommand.
void addExportCommand(CLI::App& app, Action& action);

}  // namespace knitsim::cli
