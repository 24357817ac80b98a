#pragma once
// `knitsim render FILE.png`: a picture of the fabric, one loop or the centrelines, drawn headless
// with OpenGL (EGL, no display needed).

#include <CLI/CLI.hpp>

#include "commands.hpp"

namespace knitsim::cli {

//! Registers the render subcommand.
void addRenderCommand(CLI::App& app, Action& action);

}  // namespace knitsim::cli
