#include "command_render.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "fabric_options.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "sweep_options.hpp"

namespace knitsim::cli {

namespace {

struct RenderState {
  FabricOptions fabric;
  SweepCliOptions sweep;
  std::string output;
  render::ImageOptions image;
  std::string view = "fabric";
  bool controlPolygon = false;
  bool noOcclusion = false;
  bool fullDetail = false;
  std::string background = "#1e2228";
  std::string camera = "front";
  double azimuth = 0.0;
  double elevation = 0.0;
  double zoom = 1.0;
  bool verbose = false;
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
  image.background = parseHexColor("background", s.background);
  image.validate();
  render::CameraOptions camera;
  camera.preset = render::parseCameraPreset(s.camera);
  camera.azimuthDegrees = s.azimuth;
  camera.elevationDegrees = s.elevation;
  camera.zoom = s.zoom;
  camera.validate();
  render::SceneOptions scene;
  scene.view = render::parseView(s.view);
  scene.sweep = s.sweep.resolve();
  scene.controlPolygon = s.controlPolygon;
  scene.ambientOcclusion = !s.noOcclusion;
  scene.adaptiveDetail = !s.fullDetail;
  const Fabric fabric(s.fabric.resolve());

  const auto start = std::chrono::steady_clock::now();
  render::OffscreenRenderer renderer;
  const double tContext = secondsSince(start);
  const render::Rendering r = renderer.render(fabric, {scene, camera, image});
  const auto writeStart = std::chrono::steady_clock::now();
  render::writePng(s.output, r.image);
  const double tWrite = secondsSince(writeStart);
  if (s.verbose) {
    const auto& st = r.statistics;
    std::cerr << "knitsim render: " << renderer.contextDescription() << "\n"
              << "knitsim render: " << image.width << "x" << image.height << ", " << image.samples
              << "x MSAA, sweep " << r.sweep.samplesPerLoop << " rings x " << r.sweep.sides
              << " sides, " << st.meshesUploaded << " loop mesh(es), " << st.instances
              << " instances, " << st.triangles << " triangles in " << st.drawCalls
              << " draw call(s)\n"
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
  cmd.add_option("--view", state->view,
                 "fabric: the knitted structure; loop: loop (0, 0)'s yarn; path: the centrelines "
                 "with the data points")
      ->check(CLI::IsMember({"fabric", "loop", "path"}))
      ->capture_default_str();
  cmd.add_flag("--control-polygon", state->controlPolygon,
               "path view: also draw each course's NURBS control polygon");
  cmd.add_option("--background", state->background, "background colour #rrggbb")
      ->capture_default_str();
  cmd.add_option("--camera", state->camera,
                 "front: the technical face (from +z); back: the technical back (from -z); "
                 "oblique: from the front, right and above")
      ->check(CLI::IsMember({"front", "back", "oblique"}))
      ->capture_default_str();
  cmd.add_option("--azimuth", state->azimuth,
                 "degrees about the vertical (+y), added to the camera preset's")
      ->capture_default_str();
  cmd.add_option("--elevation", state->elevation,
                 "degrees above the fabric's horizontal, added to the camera preset's")
      ->capture_default_str();
  cmd.add_option("--zoom", state->zoom, "magnification about the centre of the framed fabric")
      ->capture_default_str();
  cmd.add_option("--msaa", state->image.samples, "multisample anti-aliasing samples per pixel")
      ->capture_default_str();
  cmd.add_flag("--no-occlusion", state->noOcclusion, "skip the baked ambient occlusion");
  cmd.add_flag("--full-detail", state->fullDetail,
               "sweep at --samples-per-loop and --sides exactly, even where loops are a few "
               "pixels wide (by default the sweep is coarsened to about 3 pixels a facet)");
  cmd.add_flag("-v,--verbose", state->verbose, "report the GL driver, counts and timings on stderr");
  cmd.callback([state, &action] { action = [state] { run(*state); }; });
}

}  // namespace knitsim::cli
