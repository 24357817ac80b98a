#include "command_view.hpp"

#include <memory>
#include <string>

#include "fabric_options.hpp"
#include "knitsim/viewer/viewer.hpp"
#include "scene_options.hpp"
#include "sweep_options.hpp"

namespace knitsim::cli {

namespace {

struct ViewState {
  FabricOptions fabric;
  SweepCliOptions sweep;
  SceneCliOptions view;
  viewer::ViewerOptions options;
  std::string screenshot;
  bool hidePanel = false;
};

void run(ViewState& s) {
  viewer::ViewerOptions options = s.options;
  options.spec = s.fabric.resolve();
  options.scene = s.view.scene(s.sweep.resolve());
  options.camera = s.view.camera();
  options.background = s.view.background();
  options.showPanel = !s.hidePanel;
  if (!s.screenshot.empty()) options.screenshot = s.screenshot;
  viewer::Viewer window(options);
  window.run();
}

}  // namespace

void addViewCommand(CLI::App& app, Action& action) {
  auto state = std::make_shared<ViewState>();
  CLI::App& cmd = *app.add_subcommand(
      "view", "An interactive window: orbit the fabric and edit its parameters live");
  state->fabric.addTo(cmd);
  state->sweep.addTo(cmd);
  state->view.addTo(cmd);
  cmd.add_option("--width", state->options.width, "window width in pixels")->capture_default_str();
  cmd.add_option("--height", state->options.height, "window height in pixels")
      ->capture_default_str();
  cmd.add_flag("--no-panel", state->hidePanel, "start with the parameter panel hidden (key P)");
  cmd.add_option("--frames", state->options.frames,
                 "draw this many frames, then close (scripted runs and tests)")
      ->check(CLI::Range(0, 1000000));
  cmd.add_option("--screenshot", state->screenshot,
                 "save the window as PNG when it closes (with --frames for scripts)")
      ->option_text("FILE");
  cmd.callback([state, &action] { action = [state] { run(*state); }; });
}

}  // namespace knitsim::cli
