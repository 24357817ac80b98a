#include "scene_options.hpp"

#include "knitsim/spec/spec.hpp"

namespace knitsim::cli {

void SceneCliOptions::addTo(CLI::App& cmd) {
  cmd.add_option("--view", view_,
                 "fabric: the knitted structure; loop: loop (0, 0)'s yarn; path: the centrelines "
                 "with the data points; yarn: a straight piece of the yarn (--yarn-length) on a "
                 "yarn board")
      ->check(CLI::IsMember({"fabric", "loop", "path", "yarn"}))
      ->capture_default_str();
  cmd.add_option("--detail", detail_,
                 "tube: one tube of the yarn diameter; ply: each ply its own tube, twisted "
                 "(--plies, --twist, --twist-direction), where plies are 2 pixels wide or more; "
                 "fibre: the plies with their fibres and hairs (--fibres, --hairiness, "
                 "--hair-length) as ribbons at least a pixel wide")
      ->capture_default_str();
  cmd.add_option("--yarn-length", yarnLength_,
                 "yarn view: mm of yarn along x, filling the picture's width")
      ->capture_default_str();
  cmd.add_flag("--control-polygon", controlPolygon_,
               "path view: also draw each course's NURBS control polygon");
  cmd.add_flag("--no-occlusion", noOcclusion_, "skip the baked ambient occlusion");
  cmd.add_option("--shadows", shadows_,
                 "on: yarns cast shadows from the key light on each other (a shadow map); off: "
                 "the key light reaches every surface that faces it")
      ->capture_default_str();
  cmd.add_option("--grooves", grooves_,
                 "ply detail and the yarn view: on: grooves between the fibres of each ply, along "
                 "the fibres' twist (a procedural normal map); off: smooth plies")
      ->capture_default_str();
  backgroundOption_ =
      cmd.add_option("--background", background_,
                     "background colour #rrggbb (yarn view: a black yarn board, #121212)")
          ->capture_default_str();
  cmd.add_option("--camera", camera_,
                 "front: the technical face (from +z); back: the technical back (from -z); "
                 "oblique: from the front, right and above")
      ->check(CLI::IsMember({"front", "back", "oblique"}))
      ->capture_default_str();
  cmd.add_option("--azimuth", azimuth_,
                 "degrees about the vertical (+y), added to the camera preset's")
      ->capture_default_str();
  cmd.add_option("--elevation", elevation_,
                 "degrees above the fabric's horizontal, added to the camera preset's")
      ->capture_default_str();
  cmd.add_option("--zoom", zoom_, "magnification about the centre of the framed fabric")
      ->capture_default_str();
}

render::SceneOptions SceneCliOptions::scene(const SweepOptions& sweep) const {
  render::SceneOptions scene;
  scene.view = render::parseView(view_);
  scene.sweep = sweep;
  scene.controlPolygon = controlPolygon_;
  scene.ambientOcclusion = !noOcclusion_;
  scene.shadows = render::parseOnOff("shadows", shadows_);
  scene.fibreGrooves = render::parseOnOff("grooves", grooves_);
  scene.detail = parseYarnDetail(detail_);
  scene.yarnLength = parseLengthMm("yarn_length", yarnLength_);
  render::validateYarnLength(scene.yarnLength);
  return scene;
}

render::CameraOptions SceneCliOptions::camera() const {
  render::CameraOptions camera;
  camera.preset = render::parseCameraPreset(camera_);
  camera.azimuthDegrees = azimuth_;
  camera.elevationDegrees = elevation_;
  camera.zoom = zoom_;
  camera.validate();
  return camera;
}

Rgb SceneCliOptions::background() const {
  // The yarn view is judged as yarn labs do, on a black board, unless a background is given.
  if (view_ == "yarn" && !(backgroundOption_ && backgroundOption_->count() > 0))
    return parseHexColor("background", "#121212");
  return parseHexColor("background", background_);
}

}  // namespace knitsim::cli
