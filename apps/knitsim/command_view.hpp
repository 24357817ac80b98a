#pragma once

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace knitsim::cli {

//! `knitsim view`: the interactive viewer (knitsim::viewer).
void addViewCommand(CLI::App& app, Action& action);

}  // namespace knitsim::cli
