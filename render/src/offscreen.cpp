#include "knitsim/render/offscreen.hpp"

namespace knitsim::render {

OffscreenRenderer::OffscreenRenderer() = default;

Rendering OffscreenRenderer::render(const Fabric& fabric, const RenderOptions& options) {
  options.image.validate();
  options.camera.validate();
  renderer_.setScene(buildScene(fabric, options.scene, options.image.background));
  Rendering out;
  out.camera = frameBounds(renderer_.bounds(), options.camera, options.image.width,
                           options.image.height);
  out.image = renderer_.renderImage(out.camera, options.image);
  out.statistics = renderer_.statistics();
  return out;
}

Rendering renderToImage(const Fabric& fabric, const RenderOptions& options) {
  OffscreenRenderer renderer;
  return renderer.render(fabric, options);
}

}  // namespace knitsim::render
