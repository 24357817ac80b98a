#pragma once
// What a view of the fabric draws, prepared on the CPU without GL: the paper's algorithm ends in
// "sweep, tile, draw", and this is the tile step. One loop mesh per distinct yarn (diameter and
// cross-section) with one instance per loop, not m·n copies; or, for the path view, the course
// centrelines as polylines with the data points (and control points) as markers.

#include <cstdint>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/mesh.hpp"
#include "knitsim/render/camera.hpp"
#include "knitsim/sweep.hpp"

namespace knitsim::render {

enum class View {
  Fabric,  //!< the knitted structure: every loop's yarn surface
  Loop,    //!< loop (0, 0)'s yarn alone
  Path,    //!< the centrelines as lines, the data points marked
};

//! "fabric", "loop", "path" -> view. Throws InvalidParameterError("view", ...).
[[nodiscard]] View parseView(const std::string& text);

struct SceneOptions {
  View view = View::Fabric;
  SweepOptions sweep;
  bool controlPolygon = false;  //!< path view: also draw each course's control polygon
  bool ambientOcclusion = true;  //!< bake occlusion into the loop meshes' vertices
  //! Sweep no finer than the image resolves (levelOfDetail); off: exactly `sweep`.
  bool adaptiveDetail = true;
};

//! One loop drawn many times: per instance an offset, a colour and the course it belongs to.
struct LoopInstance {
  Vec3f offset;
  Rgb color;
  std::uint32_t course = 0;
};

struct MeshBatch {
  double diameter = 0.0;
  TriangleMesh mesh;
  std::vector<float> occlusion;  //!< one per vertex, 0 open to 1 fully occluded; empty: none
  std::vector<LoopInstance> instances;
};

//! Polylines drawn as strips: vertices of strip k are vertices[first[k] .. first[k]+count[k]).
struct LineSet {
  struct Vertex {
    Vec3f position;
    Rgb color;
    std::uint32_t course;
  };
  std::vector<Vertex> vertices;
  std::vector<int> first;
  std::vector<int> count;
  //! mm; drawn at least 1 pixel and at most 3 pixels per 720 rows wide
  double width = 0.01;
};

//! Round dots of one colour.
struct MarkerSet {
  std::vector<Vec3f> positions;
  Rgb color;
  //! mm; drawn at least 1.5 pixels and at most 7 pixels per 720 rows
  double radius = 0.03;
};

struct Scene {
  std::vector<MeshBatch> meshes;
  std::vector<LineSet> lines;
  std::vector<MarkerSet> markers;
  Bounds bounds;  //!< of everything drawn, yarn surfaces included
};

//! Colours of the path view's extras.
inline const Rgb kDataPointColor{0.86F, 0.20F, 0.14F};
inline const Rgb kControlPolygonColor{0.20F, 0.45F, 0.85F};

//! The scene for a view; `background` picks line colours that stay visible on it. Throws
//! InvalidParameterError from the sweep options.
[[nodiscard]] Scene buildScene(const Fabric& fabric, const SceneOptions& options,
                               const Rgb& background);

//! The sweep resolution an image can show: rings about 3 pixels apart along the yarn and ring
//! points about 3 pixels apart around it, never finer than `requested` and never coarser than
//! 16 rings a loop and 6 sides. Sphere chains keep their spheres (the paper's interpolation
//! points) and lose only sides. `worldPerPixel` is mm per pixel at the fabric (Camera).
[[nodiscard]] SweepOptions levelOfDetail(const Fabric& fabric, const SweepOptions& requested,
                                         double worldPerPixel);

//! The colour a course's centreline gets in the path view: its yarn's colour, or black or white
//! when that is too close to the background to be seen.
[[nodiscard]] Rgb pathLineColor(const Rgb& yarn, const Rgb& background);

}  // namespace knitsim::render
