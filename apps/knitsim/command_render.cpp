#include "command_render.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "fabric_options.hpp"
#include "progress.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "scene_options.hpp"
#include "sweep_options.hpp"

namespace knitsim::cli {

namespace {

struct RenderState {
  FabricOptions fabric;
  SweepCliOptions sweep;
  std::string output;
  render::ImageOptions image;
  SceneCliOptions view;
  bool fullDetail = false;
  bool noImpostor = false;
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void run(const RenderState& s) {
  const auto ext = std::filesystem::path(s.output).extension().string();
  if (ext != ".png" && ext != ".PNG")
    throw InvalidParameterError("output", "the picture is written as PNG: name a .png file, got '" +
                                              s.output + "'");
  render::ImageOptions image = s.image;
  image.background = s.view.background();
  image.validate();
  const render::CameraOptions camera = s.view.camera();
  render::SceneOptions scene = s.view.scene(s.sweep.resolve());
  scene.adaptiveDetail = !s.fullDetail;
  scene.impostor = !s.noImpostor;
  const Fabric fabric = s.fabric.build();

  const auto start = std::chrono::steady_clock::now();
  render::OffscreenRenderer renderer;
  const double tContext = secondsSince(start);
  TerminalProgress progress("rendering");
  const render::Rendering r = renderer.render(fabric, {scene, camera, image, progress.callback()});
  progress.clear();
  const auto writeStart = std::chrono::steady_clock::now();
  render::writePng(s.output, r.image);
  const double tWrite = secondsSince(writeStart);
  if (s.fabric.verbose()) {
    const auto& st = r.statistics;
    std::cerr << "knitsim render: " << renderer.contextDescription() << "\n"
              << "knitsim render: " << image.width << "x" << image.height << ", " << image.samples
              << "x MSAA, sweep " << r.sweep.samplesPerLoop << " rings x " << r.sweep.sides
              << " sides, detail " << toString(r.detail) << ", " << st.meshesUploaded << " loop mesh(es), " << st.instances
              << " instances, " << st.triangles << " triangles in " << st.drawCalls
              << " draw call(s)" << (st.impostor ? ", impostor (one periodic tile repeated)" : "")
              << (st.shadows ? ", shadow map of " + std::to_string(st.shadowTriangles) + " triangles"
                             : std::string(", no shadows"))
              << "\n"
              << "knitsim render: context " << tContext << " s, scene (sweep + occlusion + upload) "
              << r.sceneSeconds << " s, draw + read back " << r.drawSeconds << " s, PNG " << tWrite
              << " s, total " << secondsSince(start) << " s\n";
  }
}

}  // namespace

void addRenderCommand(CLI::App& app, Action& action) {
  auto state = std::make_shared<RenderState>();
  CLI::App& cmd = *app.add_subcommand(
      "render", "A PNG picture of the fabric, one loop, or the centrelines, drawn headless (EGL)");
  state->fabric.addTo(cmd);
  state->sweep.addTo(cmd);
  cmd.add_option("FILE", state->output, "output .png file, written atomically")->required();
  cmd.add_option("--width", state->image.width, "image width in pixels")->capture_default_str();
  cmd.add_option("--height", state->image.height, "image height in pixels")->capture_default_str();
  state->view.addTo(cmd);
  cmd.add_option("--msaa", state->image.samples, "multisample anti-aliasing samples per pixel")
      ->capture_default_str();
  cmd.add_flag("--full-detail", state->fullDetail,
               "sweep at --samples-per-loop and --sides exactly, even where loops are a few "
               "pixels wide (by default the sweep is coarsened to about 3 pixels a facet)");
  cmd.add_flag("--no-impostor", state->noImpostor,
               "draw every loop even where loops are under 6 pixels (by default one periodic tile "
               "of the fabric is drawn into a texture and repeated over the fabric's mid-plane)");
  cmd.callback([state, &action] { action = [state] { run(*state); }; });
}

}  // namespace knitsim::cli
