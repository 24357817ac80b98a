#pragma once
// The OpenGL 3.3 core renderer. It draws with whatever context is current, a HeadlessContext or a
// window's, so the headless command and an interactive viewer share it.

#include <memory>

#include "knitsim/render/camera.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/render_error.hpp"
#include "knitsim/render/scene.hpp"

namespace knitsim::render {

inline constexpr int kMaxImageSide = 16384;

struct ImageOptions {
  int width = 1280;
  int height = 720;
  int samples = 8;  //!< MSAA samples; clamped to what the driver offers
  Rgb background{0.118F, 0.133F, 0.157F};  //!< #1e2228
  bool courseIds = false;  //!< also return which course covers each pixel (an extra pass)

  //! Throws InvalidParameterError("width" / "height" / "samples", ...).
  void validate() const;
};

//! What the last draw did, for tests and the --verbose report.
struct DrawStatistics {
  long drawCalls = 0;
  long instances = 0;
  long triangles = 0;  //!< drawn, instances counted
  long meshesUploaded = 0;  //!< distinct loop meshes on the GPU
  //! The fabric was drawn as an Impostor: triangles are the tile's plus the quad's.
  bool impostor = false;
  //! The key light's shadows were drawn (Scene::shadows), the map with this many triangles this
  //! frame: 0 when the last frame's map was kept (the same scene seen the same way).
  bool shadows = false;
  long shadowTriangles = 0;
};

//! Yarns narrower than this many pixels (the thinnest of a scene, at the camera's target) cast no
//! shadows: the shadow pass is skipped.
inline constexpr double kShadowMinPixels = 1.5;

//! Toward the key light, in eye coordinates: upper left, in front. The lights are fixed to the
//! camera, so the back is lit like the front.
[[nodiscard]] Vec3 keyLightEye();
//! The same in world coordinates for `camera`: the direction the key light's shadows fall against.
[[nodiscard]] Vec3 keyLightDirection(const Camera& camera);

class Renderer {
 public:
  //! Compiles the shaders in the current context. Throws RenderError if no OpenGL 3.3 core
  //! context is current or a shader fails.
  Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  //! Frees the GL objects: the context they were made in must be current.
  ~Renderer();

  //! Uploads the scene, replacing the previous one.
  void setScene(const Scene& scene);
  [[nodiscard]] const Bounds& bounds() const;

  //! Draws the scene into the bound framebuffer's width × height viewport, cleared to background.
  void draw(const Camera& camera, int width, int height, const Rgb& background);
  //! Draws course + 1 per pixel (0: background) into a bound framebuffer with an unsigned
  //! integer colour attachment.
  void drawCourseIds(const Camera& camera, int width, int height);

  //! Renders into framebuffer objects of its own (multisampled, then resolved) and reads back.
  //! Throws RenderError if the framebuffer cannot be made, InvalidParameterError for bad options.
  [[nodiscard]] Image renderImage(const Camera& camera, const ImageOptions& options);

  [[nodiscard]] const DrawStatistics& statistics() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace knitsim::render
