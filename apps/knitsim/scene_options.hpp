#pragma once
// The options of subcommands that show the fabric (render, view): what is drawn, from where, on
// which background. Parsed by the render library, so both commands reject the same mistakes alike.

#include <CLI/CLI.hpp>
#include <string>

#include "knitsim/render/camera.hpp"
#include "knitsim/render/scene.hpp"

namespace knitsim::cli {

class SceneCliOptions {
 public:
  //! --view, --detail, --yarn-length, --control-polygon, --no-occlusion, --shadows, --grooves,
  //! --background, --camera, --azimuth, --elevation, --zoom.
  void addTo(CLI::App& command);
  //! Throws InvalidParameterError naming the option's field.
  [[nodiscard]] render::SceneOptions scene(const SweepOptions& sweep) const;
  [[nodiscard]] render::CameraOptions camera() const;
  [[nodiscard]] Rgb background() const;

 private:
  std::string view_ = "fabric";
  std::string detail_ = "tube";
  std::string yarnLength_ = "5";
  CLI::Option* backgroundOption_ = nullptr;
  bool controlPolygon_ = false;
  bool noOcclusion_ = false;
  std::string shadows_ = "on";
  std::string grooves_ = "on";
  std::string background_ = "#1e2228";
  std::string camera_ = "front";
  double azimuth_ = 0.0;
  double elevation_ = 0.0;
  double zoom_ = 1.0;
};

}  // namespace knitsim::cli
