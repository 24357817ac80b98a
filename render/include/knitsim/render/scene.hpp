#pragma once
// What a view of the fabric draws, prepared on the CPU without GL: the paper's algorithm ends in
// "sweep, tile, draw", and this is the tile step. One loop mesh per distinct yarn (diameter and
// cross-section) with one instance per loop, not m·n copies; or, for the path view, the course
// centrelines as polylines with the data points (and control points) as markers.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "knitsim/fabric.hpp"
#include "knitsim/surface/mesh.hpp"
#include "knitsim/render/camera.hpp"
#include "knitsim/surface/fibre.hpp"
#include "knitsim/surface/ply.hpp"
#include "knitsim/surface/sweep.hpp"

namespace knitsim::render {

enum class View {
  Fabric,  //!< the knitted structure: every loop's yarn surface
  Loop,    //!< loop (0, 0)'s yarn alone
  Path,    //!< the centrelines as lines, the data points marked
  Yarn,    //!< a straight piece of the yarn along x, as on a yarn board
};

//! "fabric", "loop", "path", "yarn" -> view. Throws InvalidParameterError("view", ...).
[[nodiscard]] View parseView(const std::string& text);

//! "on" / "off" -> true / false, for switches such as --shadows. Throws
//! InvalidParameterError(field, ...) for anything else.
[[nodiscard]] bool parseOnOff(const std::string& field, const std::string& text);

struct SceneOptions {
  View view = View::Fabric;
  SweepOptions sweep;
  bool controlPolygon = false;  //!< path view: also draw each course's control polygon
  bool ambientOcclusion = true;  //!< bake occlusion into the loop meshes' vertices
  //! Sweep no finer than the image resolves (levelOfDetail); off: exactly `sweep`.
  bool adaptiveDetail = true;
  //! With adaptiveDetail, fabric views whose loops are under kImpostorCellPixels are drawn as an
  //! Impostor (impostorApplies); off: always the loop meshes.
  bool impostor = true;
  //! Ply: each ply its own tube (knitsim/surface/ply.hpp), where a ply is at least
  //! kPlyMinPixels wide (chooseDetailLevel decides; buildScene draws what it is asked). Fibre:
  //! the plies and, over them, their fibres and hairs (knitsim/surface/fibre.hpp, Scene::fibres).
  YarnDetail detail = YarnDetail::Tube;
  double yarnLength = 5.0;  //!< mm, the yarn view's piece of yarn
  //! Yarn view: rings along the piece (0: about 3 pixels apart for a 1280-pixel-wide picture).
  int yarnRings = 0;
  //! Yarns cast shadows from the key light on each other (a shadow map, Renderer).
  bool shadows = true;
  //! Ply detail and the yarn view: grooves between the fibres of each ply, a procedural normal
  //! map along the fibres' helix (fibreGrooves).
  bool fibreGrooves = true;
};

//! Plies narrower than this many pixels are drawn as one tube of the yarn's diameter.
inline constexpr double kPlyMinPixels = 2.0;
inline constexpr double kMaxYarnLengthMm = 1000.0;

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
  //! One per vertex: the unit direction along the yarn or ply, for the anisotropic (Kajiya-Kay)
  //! highlight of ply detail and the yarn view; empty, or zero at a vertex: the plain highlight.
  std::vector<Vec3f> tangents;
  //! One per vertex: the phase of the fibre grooves, 2π per groove, constant along a fibre
  //! (fibreGrooves); empty: no grooves.
  std::vector<float> fibrePhase;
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

//! The level of detail for loops a few pixels wide: the fabric repeats with period W in x and
//! (stripe cycle)·C in y, so one periodic tile of it is drawn from the loop meshes into a texture
//! and that texture is repeated over one quad in the mid-plane z = T/2, cut to the fabric's extent.
struct Impostor {
  Vec2 tileOrigin = Vec2::Zero();  //!< world x, y of the tile's lower left corner
  Vec2 period = Vec2::Ones();      //!< tileWales·W × tileCourses·C
  double planeZ = 0.0;             //!< T/2 above the origin
  Vec2 min = Vec2::Zero();         //!< the whole fabric's extent in x, y, yarn included
  Vec2 max = Vec2::Zero();
};

//! Fibre detail: one yarn piece's fibre and hair curves, drawn over its plies as ribbons at least a
//! pixel wide with their coverage (render/src/fibre_pass.cpp).
struct FibreSet {
  YarnFibres curves;
  Rgb color;
  std::uint32_t course = 0;
};

struct Scene {
  std::vector<MeshBatch> meshes;
  std::vector<FibreSet> fibres;  //!< fibre detail only
  std::vector<LineSet> lines;
  std::vector<MarkerSet> markers;
  Bounds bounds;  //!< of everything drawn, yarn surfaces included
  //! Set: `meshes` are the loops around one periodic tile, drawn into a texture and repeated.
  std::optional<Impostor> impostor;
  bool shadows = true;  //!< SceneOptions::shadows
};

//! Loops whose cell (W × C) is under this many pixels are drawn as an impostor.
inline constexpr double kImpostorCellPixels = 6.0;

//! Colours of the path view's extras.
inline const Rgb kDataPointColor{0.86F, 0.20F, 0.14F};
inline const Rgb kControlPolygonColor{0.20F, 0.45F, 0.85F};

//! Throws InvalidParameterError("yarn_length", ...) unless 0 < length <= kMaxYarnLengthMm.
void validateYarnLength(double lengthMm);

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

//! Whether `buildImpostorScene` may stand in for the fabric view seen by `camera` in an image
//! `height` pixels high: each loop cell is under `cellPixels` (kImpostorCellPixels for a still
//! render; the viewer allows more when the loops would cost more than a frame affords), the view
//! is within 60° of the fabric's normal, and every course is knitted from one yarn that cycles
//! with the stripes.
[[nodiscard]] bool impostorApplies(const Fabric& fabric, const Camera& camera, int height,
                                   double cellPixels = kImpostorCellPixels);

//! The fabric view as an Impostor: the loop meshes of a small fabric (the periodic tile and
//! enough courses and wales around it to cover it seen up to 60° off the normal) and the whole
//! fabric's bounds. At ply detail the tile's yarns are plies (their phase does not repeat with the
//! tile: a seam every tile, under a pixel at the sizes the impostor is drawn). Throws
//! InvalidParameterError from the sweep options.
[[nodiscard]] Scene buildImpostorScene(const Fabric& fabric, const SceneOptions& options);

//! The fibres of a ply as its surface shows them, for the groove normal map.
struct FibreGrooves {
  int grooves = 0;  //!< around the ply: π·sqrt(fibres per ply / kFibrePacking), at least 6
  //! Turns per mm of the fibres about the ply's own axis (on its rotation-minimising frames), signed:
  //! + right-handed (Z). A single yarn: its twist. Plied: the singles' twist less what plying the
  //! other way takes out, σs·Ts + σp·Tp·cos²αp per mm of ply.
  double turnsPerMm = 0.0;
};

//! Fraction of a ply's section that is fibre (0.5 to 0.6 for spun yarns).
inline constexpr double kFibrePacking = 0.6;

//! The grooves of `fabric`'s yarn (its resolved structure) on a ply of `yarnDiameter`'s layout.
[[nodiscard]] FibreGrooves fibreGrooves(const Fabric& fabric, double yarnDiameter);

//! Per vertex of a sweepAlongFrames tube (one ply): N·(2π v − 2π T s) with v its place around the
//! ring and s the arc length of its ring along the ply, 0 on the caps.
[[nodiscard]] std::vector<float> fibreGroovePhase(const TriangleMesh& ply, const FibreGrooves& grooves);

//! How a view is drawn at the camera's pixel size: the level of detail across the yarn's detail
//! levels, the sweep's resolution and the impostor together.
struct DetailLevel {
  //! What the loops are drawn with (or the impostor's tile): the detail asked, or coarser where
  //! its parts are too narrow (detailForPixels).
  YarnDetail detail = YarnDetail::Tube;
  bool impostor = false;  //!< one periodic tile, drawn at the detail and sweep asked
  SweepOptions sweep;     //!< the loops' sweep after levelOfDetail; the tile's: as asked
  friend bool operator==(const DetailLevel& a, const DetailLevel& b) {
    return a.detail == b.detail && a.impostor == b.impostor &&
           a.sweep.samplesPerLoop == b.sweep.samplesPerLoop && a.sweep.sides == b.sweep.sides;
  }
};

//! The finest detail, no finer than `asked`, whose parts are wide enough at `worldPerPixel` (mm a
//! pixel): plies at least kPlyMinPixels wide (the thinnest yarn's plies), else the tube.
[[nodiscard]] YarnDetail detailForPixels(const Fabric& fabric, YarnDetail asked,
                                         double worldPerPixel);

//! The choice `knitsim render` makes for `camera` in an image `height` pixels high. With
//! adaptiveDetail: the impostor where loops are under `cellPixels` (and options.impostor, the
//! fabric view), its tile built from the asked detail so that it keeps the yarn's look; else
//! detailForPixels at levelOfDetail's sweep. Without: exactly what is asked. The yarn and path
//! views draw what is asked.
[[nodiscard]] DetailLevel chooseDetailLevel(const Fabric& fabric, const SceneOptions& options,
                                            const Camera& camera, int height,
                                            double cellPixels = kImpostorCellPixels);

//! The scene for a chosen level: buildScene or buildImpostorScene with its detail and sweep.
[[nodiscard]] Scene buildDetailScene(const Fabric& fabric, const SceneOptions& options,
                                     const DetailLevel& level, const Rgb& background);

//! The colour a course's centreline gets in the path view: its yarn's colour, or black or white
//! when that is too close to the background to be seen.
[[nodiscard]] Rgb pathLineColor(const Rgb& yarn, const Rgb& background);

}  // namespace knitsim::render
