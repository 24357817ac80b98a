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
  const YarnDetail detail = scene.detail;
  if (scene.view != View::Yarn) scene.detail = YarnDetail::Tube;
  Scene built = buildScene(fabric, scene, options.image.background);
  out.camera = frameBounds(built.bounds, options.camera, options.image.width, options.image.height);
  // Plies a couple of pixels wide or more are drawn ply by ply; narrower ones as the tube.
  bool plies = false;
  if (detail != YarnDetail::Tube && (scene.view == View::Fabric || scene.view == View::Loop)) {
    const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
    double thinnest = fabric.loop().yarnDiameter;
    for (const Yarn& y : fabric.yarns()) thinnest = std::min(thinnest, y.diameter);
    const double plyPixels = plyLayout(yarn.plies, thinnest).plyDiameter /
                             out.camera.worldPerPixel(options.image.height);
    plies = !scene.adaptiveDetail || plyPixels >= kPlyMinPixels;
  }
  // Loops a few pixels wide: one periodic tile repeated (the course id pass needs the loops).
  if (scene.adaptiveDetail && scene.impostor && scene.view == View::Fabric &&
      !options.image.courseIds &&
      impostorApplies(fabric, out.camera, options.image.height)) {
    built = buildImpostorScene(fabric, scene);
  } else if (scene.adaptiveDetail && scene.view != View::Path && scene.view != View::Yarn) {
    // The camera from the requested sweep frames the coarser one too: same yarn, fewer facets.
    const SweepOptions lod =
        levelOfDetail(fabric, scene.sweep, out.camera.worldPerPixel(options.image.height));
    if (plies || lod.samplesPerLoop != scene.sweep.samplesPerLoop || lod.sides != scene.sweep.sides) {
      scene.sweep = lod;
      scene.detail = plies ? detail : YarnDetail::Tube;
      built = buildScene(fabric, scene, options.image.background);
    }
  } else if (plies) {
    scene.detail = detail;
    built = buildScene(fabric, scene, options.image.background);
  }
  out.detail = scene.view == View::Yarn ? detail : scene.detail;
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
