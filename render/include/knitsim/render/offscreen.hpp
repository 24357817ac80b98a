#pragma once
// One call from a fabric to pixels: headless context, scene, camera, image.

#include "knitsim/fabric.hpp"
#include "knitsim/progress.hpp"
#include "knitsim/render/camera.hpp"
#include "knitsim/render/headless_context.hpp"
#include "knitsim/render/renderer.hpp"
#include "knitsim/render/scene.hpp"

namespace knitsim::render {

struct RenderOptions {
  SceneOptions scene;
  CameraOptions camera;
  ImageOptions image;
  //! Reported after each phase: scene built (0.3), uploaded (0.4), drawn and read back (1). The
  //! draw is one call per loop mesh, so a big fabric spends most of its time between 0.4 and 1.
  ProgressCallback progress;
};

//! An image and the camera that took it, so points of the model can be found in it.
struct Rendering {
  Image image;
  Camera camera;
  DrawStatistics statistics;
  SweepOptions sweep;  //!< the resolution drawn, after levelOfDetail
  //! What was drawn (chooseDetailLevel): ply only where plies are wide enough; for an impostor,
  //! its tile's detail.
  YarnDetail detail = YarnDetail::Tube;
  double sceneSeconds = 0.0;  //!< sweep, occlusion, upload
  double drawSeconds = 0.0;   //!< draw, resolve, read back
};

//! A headless context and a renderer kept for several renders (tests, sweeps of settings).
class OffscreenRenderer {
 public:
  //! Throws RenderError when no OpenGL can be had.
  OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  ~OffscreenRenderer();
  //! Validates the options, makes this renderer's context current on the calling thread, builds
  //! the scene, frames it and renders. Several renderers may live in one process.
  [[nodiscard]] Rendering render(const Fabric& fabric, const RenderOptions& options);
  [[nodiscard]] const std::string& contextDescription() const noexcept {
    return context_.description();
  }

 private:
  HeadlessContext context_;  // declared first: made current before, destroyed after, the renderer
  Renderer renderer_;
};

//! The one-shot form: a context for this image only.
[[nodiscard]] Rendering renderToImage(const Fabric& fabric, const RenderOptions& options);

}  // namespace knitsim::render
