#pragma once
// One function a subcommand: each adds its options to the app and returns the action to run.

#include <CLI/CLI.hpp>
#include <functional>

namespace knitsim::cli {

using Action = std::function<void()>;

//! Registers every subcommand; the one the user picked sets `action`.
void addCommands(CLI::App& app, Action& action);

}  // namespace knitsim::cli
