#pragma once
// Internal: fibre detail's share of the renderer. The scene side (no GL) collects each yarn
// piece's fibre curves; the GL side draws them as camera-facing ribbons, at least a pixel wide,
// whose alpha is the fibre's coverage times its true width over the drawn width, shaded with the
// Kajiya-Kay highlight along the fibre. Multisampled targets take the alpha as coverage
// (alpha-to-coverage: order-independent, depth-tested); single-sampled ones blend.

#include <memory>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/render/camera.hpp"
#include "knitsim/render/renderer.hpp"
#include "knitsim/render/scene.hpp"

namespace knitsim::render::detail {

//! Fibre detail: every yarn piece's fibres and hairs (fabric and loop views), or the straight
//! yarn's (yarn view), into scene.fibres.
void addFibreSets(Scene& scene, const Fabric& fabric, const SceneOptions& options);

class FibrePass {
 public:
  FibrePass();
  ~FibrePass();
  FibrePass(const FibrePass&) = delete;
  FibrePass& operator=(const FibrePass&) = delete;

  void upload(const std::vector<FibreSet>& sets);
  void clear();
  //! Over what is drawn, with the depth buffer of the meshes; adds to `stats`.
  void draw(const Camera& camera, int height, DrawStatistics& stats);
  //! The id pass: course + 1 where a surface fibre covers at least half a pixel (not hairs).
  void drawIds(const Camera& camera, int height);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace knitsim::render::detail
