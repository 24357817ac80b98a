#include "knitsim/render/offscreen.hpp"

#include <chrono>

namespace knitsim::render {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

OffscreenRenderer::OffscreenRenderer() = default;

// The renderer's GL objects belong to this context: delete them there, not in whichever
// renderer's context happens to be current.
OffscreenRenderer::~OffscreenRenderer() {
  try {
    context_.makeCurrent();
  } catch (const RenderError&) {
    // Nothing to draw with any more; the context's destruction frees its objects.
  }
}

Rendering OffscreenRenderer::render(const Fabric& fabric, const RenderOptions& options) {
  options.image.validate();
  options.camera.validate();
  context_.makeCurrent();  // another renderer in this process may have made its own current
  Rendering out;
  const auto sceneStart = std::chrono::steady_clock::now();
  SceneOptions scene = options.scene;
  // Framed from the tube: the plies fill the same envelope. The yarn view frames its own piece.
  if (scene.view != View::Yarn) scene.detail = YarnDetail::Tube;
  Scene built = buildScene(fabric, scene, options.image.background);
  out.camera = frameBounds(built.bounds, options.camera, options.image.width, options.image.height);
  // The detail the pixel size affords: plies where they are a couple of pixels wide, the tube
  // narrower, the impostor (built at the asked detail) for loops a few pixels wide. The course id
  // pass needs the loops.
  SceneOptions wanted = options.scene;
  if (options.image.courseIds) wanted.impostor = false;
  const DetailLevel level =
      chooseDetailLevel(fabric, wanted, out.camera, options.image.height);
  if (!(level == DetailLevel{scene.detail, false, scene.sweep}))
    built = buildDetailScene(fabric, wanted, level, options.image.background);
  scene.detail = level.detail;
  scene.sweep = level.sweep;
  out.detail = level.detail;
  out.sweep = scene.sweep;
  const auto report = [&](double fraction) {
    if (options.progress) options.progress(fraction);
  };
  report(0.3);
  renderer_.setScene(built);
  out.sceneSeconds = secondsSince(sceneStart);
  report(0.4);
  const auto drawStart = std::chrono::steady_clock::now();
  out.image = renderer_.renderImage(out.camera, options.image);
  out.drawSeconds = secondsSince(drawStart);
  out.statistics = renderer_.statistics();
  report(1.0);
  return out;
}

Rendering renderToImage(const Fabric& fabric, const RenderOptions& options) {
  OffscreenRenderer renderer;
  return renderer.render(fabric, options);
}

}  // namespace knitsim::render
