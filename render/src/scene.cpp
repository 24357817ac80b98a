#include "knitsim/render/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <numbers>
#include <sstream>

#include "knitsim/errors.hpp"
#include "knitsim/render/ambient_occlusion.hpp"
#include "fibre_pass.hpp"

namespace knitsim::render {

namespace {

float luminance(const Rgb& c) { return 0.2126F * c.r + 0.7152F * c.g + 0.0722F * c.b; }

Vec3f toFloat(const Vec3& v) { return v.cast<float>(); }

Bounds meshBounds(const TriangleMesh& mesh) {
  Bounds b;
  for (const Vec3f& p : mesh.positions) b.add(p.cast<double>());
  return b;
}

// Cell meshes, one per distinct cell shape (repeat course, yarn slot, repeat column, diameter),
// each with one instance per cell of the fabric that has that shape: jersey draws one mesh, a rib
// a handful.
void addLoopMeshes(Scene& scene, const Fabric& fabric, const SceneOptions& options, int courses,
                   int wales) {
  struct Shape {
    int row, slot, column;
    double diameter;
    bool operator==(const Shape&) const = default;
  };
  std::vector<Shape> shapes;
  const int columns = fabric.repeatWales();
  for (int i = 0; i < courses; ++i) {
    const Vec3 courseOrigin = fabric.courseOrigin(i);
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) {
      const Yarn& yarn = fabric.courseYarn(i, slot);
      for (int j = 0; j < wales; ++j) {
        const Shape shape{i % fabric.repeatCourses(), slot, j % columns, yarn.diameter};
        auto it = std::find(shapes.begin(), shapes.end(), shape);
        if (it == shapes.end()) {
          shapes.push_back(shape);
          MeshBatch batch;
          batch.diameter = yarn.diameter;
          scene.meshes.push_back(std::move(batch));
          it = shapes.end() - 1;
        }
        const Vec3 offset = courseOrigin + fabric.loopOffset(0, j - shape.column);
        scene.meshes[static_cast<size_t>(it - shapes.begin())].instances.push_back(
            {toFloat(offset), yarn.color, static_cast<std::uint32_t>(i)});
      }
    }
  }
  for (size_t k = 0; k < shapes.size(); ++k) {
    MeshBatch& batch = scene.meshes[k];
    const Shape& shape = shapes[k];
    batch.mesh = sweepCell(fabric, shape.row, shape.slot, shape.column, batch.diameter, options.sweep);
    if (options.ambientOcclusion) {
      OcclusionOptions ao;
      if (options.view == View::Loop) ao.courseReach = ao.waleReach = 0;  // drawn alone
      batch.occlusion =
          bakeCellOcclusion(fabric, batch.mesh, batch.diameter, shape.row, shape.column, ao);
    }
    // Bounds: the mesh moved by the smallest and the largest offset.
    Bounds offsets;
    for (const LoopInstance& inst : batch.instances) offsets.add(inst.offset.cast<double>());
    const Bounds mesh = meshBounds(batch.mesh);
    scene.bounds.add(Bounds{mesh.min + offsets.min, mesh.max + offsets.max});
  }
}

// The ring layout of a sweepAlongFrames mesh: u is constant over a ring's sides + 1 vertices
// (the seam vertex repeats the first), and the two caps follow the last ring.
struct RingLayout {
  size_t stride = 1;  // vertices a ring
  size_t sides = 1;   // distinct vertices a ring
  size_t rings = 0;
};

RingLayout ringLayout(const TriangleMesh& m) {
  RingLayout r;
  while (r.stride < m.uvs.size() && m.uvs[r.stride].x() == m.uvs[0].x()) ++r.stride;
  r.sides = r.stride > 1 ? r.stride - 1 : 1;
  r.rings = m.positions.size() >= 2 * r.stride ? (m.positions.size() - 2 * r.stride) / r.stride : 0;
  return r;
}

// The yarn's axis at each ring: the mean of the plies' ring centres (plies of one yarn share
// their rings).
std::vector<Vec3f> plyAxis(const std::vector<TriangleMesh>& plies, const RingLayout& r) {
  std::vector<Vec3f> axis(r.rings, Vec3f::Zero());
  for (const TriangleMesh& m : plies)
    for (size_t k = 0; k < r.rings; ++k) {
      Vec3f c = Vec3f::Zero();
      for (size_t i = 0; i < r.sides; ++i) c += m.positions[k * r.stride + i];
      axis[k] += c / static_cast<float>(r.sides * plies.size());
    }
  return axis;
}

// Plies of one yarn share their rings (same frames, same sides): the yarn's axis at ring k is the
// mean of the plies' ring centres. A vertex facing that axis faces the other plies, in the crevice
// where they press together; it is darkened by how squarely it faces it. The baked occlusion,
// whose occluders are whole yarns, cannot see this (plyYarnOcclusion adds that one).
std::vector<float> plyCreviceOcclusion(const std::vector<TriangleMesh>& plies) {
  std::vector<float> out;
  if (plies.empty()) return out;
  size_t total = 0;
  for (const TriangleMesh& m : plies) total += m.positions.size();
  out.assign(total, 0.0F);
  if (plies.size() < 2) return out;
  const RingLayout layout = ringLayout(plies.front());
  const auto [stride, sides, rings] = layout;
  const std::vector<Vec3f> axis = plyAxis(plies, layout);
  size_t at = 0;
  for (const TriangleMesh& m : plies) {
    for (size_t k = 0; k < rings; ++k) {
      Vec3f centre = Vec3f::Zero();
      for (size_t i = 0; i < sides; ++i) centre += m.positions[k * stride + i];
      centre /= static_cast<float>(sides);
      const Vec3f radial = (centre - axis[k]).normalized();
      for (size_t i = 0; i < stride; ++i) {
        const float facing = -m.normals[k * stride + i].dot(radial);
        out[at + k * stride + i] = 0.6F * std::clamp(facing, 0.0F, 1.0F);
      }
    }
    at += m.positions.size();
  }
  return out;
}

// Along-the-ply directions of a sweepAlongFrames mesh: ring to ring (central differences, one-sided
// at the ends); zero on the caps, which keep the plain highlight.
std::vector<Vec3f> alongTangents(const TriangleMesh& m) {
  std::vector<Vec3f> out(m.positions.size(), Vec3f::Zero());
  const auto [stride, sides, rings] = ringLayout(m);
  if (rings < 2) return out;
  for (size_t k = 0; k < rings; ++k)
    for (size_t i = 0; i < stride; ++i) {
      const Vec3f d = m.positions[std::min(k + 1, rings - 1) * stride + i] -
                      m.positions[(k == 0 ? 0 : k - 1) * stride + i];
      if (d.norm() > 0.0F) out[k * stride + i] = d.normalized();
    }
  return out;
}

// Ply detail's occlusion between yarns, from the bake the tube's cells get: each ply vertex gets
// the occlusion of the tube vertex in the same direction from the yarn's axis (the plies' mean
// ring centre), on the yarn's surface with its normal straight out, so the plies darken where
// another yarn passes close as the tube does. The plies share their rings, so each ring is baked
// once in kDirections directions and a vertex interpolates between the two about its own, which
// costs at most rings x kDirections bakes whatever the plies and their sides. The caps are baked at their
// own position and normal.
std::vector<float> plyYarnOcclusion(const Fabric& fabric, int course, int slot,
                                    const std::vector<TriangleMesh>& plies, double diameter,
                                    const OcclusionOptions& ao) {
  constexpr size_t kDirections = 12;
  if (plies.empty()) return {};
  const TriangleMesh& first = plies.front();
  const RingLayout layout = ringLayout(first);
  const auto [stride, sides, rings] = layout;
  for (const TriangleMesh& m : plies)
    if (m.positions.size() != first.positions.size())
      throw NumericalError("the plies of one yarn should share their rings");
  const std::vector<Vec3f> axis = plyAxis(plies, layout);
  // Each ring's frame: the tangent and two directions across it.
  std::vector<Vec3f> tangent(rings), across(rings), across2(rings);
  for (size_t k = 0; k < rings; ++k) {
    const Vec3f along = axis[std::min(k + 1, rings - 1)] - axis[k == 0 ? 0 : k - 1];
    tangent[k] = along.norm() > 0.0F ? along.normalized() : Vec3f::UnitX();
    const Vec3f helper = std::abs(tangent[k].x()) < 0.9F ? Vec3f::UnitX() : Vec3f::UnitY();
    across[k] = tangent[k].cross(helper).normalized();
    across2[k] = tangent[k].cross(across[k]);
  }
  // The yarn's axis repeats with the fabric's wale repeat, and so do its neighbours away from the
  // fabric's sides: only loop 0, one repeat after it and the last loop are baked, the loops
  // between take the ring at the same place in that repeat (whole repeats earlier). Not so for a
  // two-layer fabric, whose courses close round a tube.
  const auto wales = static_cast<size_t>(fabric.wales());
  const auto period = static_cast<size_t>(fabric.repeatWales());
  const size_t perLoop = rings > 1 ? (rings - 1) / wales : 0;
  const bool repeats = !fabric.isTwoLayer() && perLoop > 0 && (rings - 1) == wales * perLoop &&
                       wales >= period + 3 &&
                       period % static_cast<size_t>(fabric.coursePath(course, slot).columns()) == 0;
  std::vector<size_t> source(rings);  // ring k's values are those baked for ring source[k]
  std::vector<size_t> bakedRings;
  std::vector<size_t> slotOf(rings, 0);
  for (size_t k = 0; k < rings; ++k) {
    const size_t loop = std::min(k / std::max<size_t>(perLoop, 1), wales - 1);
    if (repeats && loop > period && loop + 1 < wales) {
      source[k] = k - ((loop - 1) / period) * period * perLoop;
      continue;
    }
    source[k] = k;
    slotOf[k] = bakedRings.size();
    bakedRings.push_back(k);
  }
  const float radius = static_cast<float>(0.5 * diameter);
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
  for (const size_t k : bakedRings)
    for (size_t d = 0; d < kDirections; ++d) {
      const float angle = 2.0F * std::numbers::pi_v<float> * static_cast<float>(d) / kDirections;
      const Vec3f out = std::cos(angle) * across[k] + std::sin(angle) * across2[k];
      positions.push_back(axis[k] + radius * out);
      normals.push_back(out);
    }
  for (const TriangleMesh& m : plies)
    for (size_t v = rings * stride; v < m.positions.size(); ++v) {
      positions.push_back(m.positions[v]);
      normals.push_back(m.normals[v]);
    }
  const std::vector<float> baked = bakeCourseOcclusion(fabric, course, positions, normals, diameter, ao);

  std::vector<float> result;
  size_t cap = bakedRings.size() * kDirections;
  for (const TriangleMesh& m : plies)
    for (size_t v = 0; v < m.positions.size(); ++v) {
      const size_t k = v / stride;
      if (k >= rings) {
        result.push_back(baked[cap++]);
        continue;
      }
      Vec3f out = m.positions[v] - axis[k];
      // A vertex on the axis (where the plies meet) looks the way its own normal does.
      if ((out - tangent[k] * out.dot(tangent[k])).norm() < 1e-3F * radius) out = m.normals[v];
      float turn = std::atan2(out.dot(across2[k]), out.dot(across[k])) /
                   (2.0F * std::numbers::pi_v<float>) * kDirections;
      if (turn < 0.0F) turn += kDirections;
      const auto below = static_cast<size_t>(turn) % kDirections;
      const float f = turn - std::floor(turn);
      const size_t at = slotOf[source[k]] * kDirections;
      result.push_back((1.0F - f) * baked[at + below] + f * baked[at + (below + 1) % kDirections]);
    }
  return result;
}

// One batch holding every ply of one yarn piece, in world coordinates (one instance at 0).
// `grooves`: the fibre grooves' phase per vertex, or none. `yarnOcclusion`: the occlusion between
// yarns per vertex (plyYarnOcclusion), or empty; the crevice between the plies darkens on top.
MeshBatch plyBatch(std::vector<TriangleMesh> plies, double diameter, const Rgb& color,
                   std::uint32_t course, bool occlusion, const std::optional<FibreGrooves>& grooves,
                   const std::vector<float>& yarnOcclusion = {}) {
  MeshBatch batch;
  batch.diameter = diameter;
  if (occlusion) {
    batch.occlusion = plyCreviceOcclusion(plies);
    if (yarnOcclusion.size() == batch.occlusion.size())
      for (size_t v = 0; v < yarnOcclusion.size(); ++v)
        batch.occlusion[v] = 1.0F - (1.0F - batch.occlusion[v]) * (1.0F - yarnOcclusion[v]);
  }
  for (const TriangleMesh& m : plies) {
    const std::vector<Vec3f> along = alongTangents(m);
    batch.tangents.insert(batch.tangents.end(), along.begin(), along.end());
    if (grooves) {
      const std::vector<float> phase = fibreGroovePhase(m, *grooves);
      batch.fibrePhase.insert(batch.fibrePhase.end(), phase.begin(), phase.end());
    }
    const auto base = static_cast<std::uint32_t>(batch.mesh.positions.size());
    batch.mesh.positions.insert(batch.mesh.positions.end(), m.positions.begin(), m.positions.end());
    batch.mesh.normals.insert(batch.mesh.normals.end(), m.normals.begin(), m.normals.end());
    batch.mesh.uvs.insert(batch.mesh.uvs.end(), m.uvs.begin(), m.uvs.end());
    for (std::uint32_t i : m.indices) batch.mesh.indices.push_back(base + i);
  }
  batch.instances.push_back({Vec3f::Zero(), color, course});
  return batch;
}

// Ply detail: every course's yarns swept ply by ply in fabric coordinates (the plies' phase
// differs from loop to loop, so loops are not instances of one mesh).
void addPlyMeshes(Scene& scene, const Fabric& fabric, const SceneOptions& options) {
  const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
  for (const auto& [course, slot] : courseYarnPieces(fabric)) {
    std::vector<CourseMesh> pieces = sweepCoursePlies(fabric, course, slot, options.sweep, yarn);
    std::vector<TriangleMesh> plies;
    for (CourseMesh& p : pieces) plies.push_back(std::move(p.mesh));
    const Yarn& y = fabric.courseYarn(course, slot);
    std::optional<FibreGrooves> grooves;
    if (options.fibreGrooves) grooves = fibreGrooves(fabric, y.diameter);
    std::vector<float> between;
    if (options.ambientOcclusion) {
      OcclusionOptions ao;
      if (options.view == View::Loop) ao.courseReach = 0;  // drawn alone
      between = plyYarnOcclusion(fabric, course, slot, plies, y.diameter, ao);
    }
    scene.meshes.push_back(plyBatch(std::move(plies), y.diameter, y.color,
                                    static_cast<std::uint32_t>(course), options.ambientOcclusion,
                                    grooves, between));
    scene.bounds.add(meshBounds(scene.meshes.back().mesh));
  }
}

// The yarn board: course 0's yarn straight along x from 0 to the yarn length.
void addStraightYarn(Scene& scene, const Fabric& fabric, const SceneOptions& options) {
  validateYarnLength(options.yarnLength);
  const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
  const Yarn& y = fabric.courseYarn(0);
  const double turns = yarn.twistPerMetre / 1000.0 * options.yarnLength;
  const int rings = std::clamp(
      std::max(options.yarnRings > 0 ? options.yarnRings : 430,
               static_cast<int>(std::ceil(kPlyRingsPerTurn * turns))),
      2, 1 << 16);
  const std::vector<Frame> frames = straightYarnFrames(options.yarnLength, rings);
  std::vector<TriangleMesh> meshes;
  if (options.detail != YarnDetail::Tube && yarn.plies > 1) {
    const PlyTwist twist{yarn.twistPerMetre / 1000.0, yarn.direction, 0.0};
    meshes = sweepPlies(frames, plyLayout(yarn.plies, y.diameter), twist, options.sweep);
  } else {
    meshes.push_back(sweepAlongFrames(frames, y.diameter, options.sweep));
  }
  // Grooves where the fibres show: on the plies, or on a single yarn's tube at its own twist.
  std::optional<FibreGrooves> grooves;
  if (options.fibreGrooves && (options.detail == YarnDetail::Ply || yarn.plies == 1))
    grooves = fibreGrooves(fabric, y.diameter);
  scene.meshes.push_back(
      plyBatch(std::move(meshes), y.diameter, y.color, 0, options.ambientOcclusion, grooves));
  scene.bounds.add(meshBounds(scene.meshes.back().mesh));
}

void addPath(Scene& scene, const Fabric& fabric, const SceneOptions& options,
             const Rgb& background) {
  const double width = fabric.loop().loopWidth;
  const int samples = std::max(options.sweep.samplesPerLoop, 32);
  const int columns = fabric.repeatWales();
  const Vec3 repeatDrift(columns * width, 0.0, 0.0);

  LineSet centerlines;
  centerlines.width = 0.012 * width;
  MarkerSet dataPoints;
  dataPoints.color = kDataPointColor;
  dataPoints.radius = 0.028 * width;
  LineSet polygons;
  polygons.width = 0.006 * width;
  MarkerSet controlPoints;
  controlPoints.color = kControlPolygonColor;
  controlPoints.radius = 0.016 * width;

  // Each yarn of each repeat course sampled once over its period; courses are translates.
  std::vector<std::vector<std::vector<Vec3>>> periods(static_cast<size_t>(fabric.repeatCourses()));
  for (int r = 0; r < fabric.repeatCourses(); ++r)
    for (const CoursePath& path : fabric.repeatCourse(r)) {
      std::vector<Vec3> period(static_cast<size_t>(samples * columns) + 1);
      for (int k = 0; k < samples * columns; ++k)
        period[static_cast<size_t>(k)] = path.curve.point(static_cast<double>(k) / (samples * columns));
      period.back() = period.front() + path.curve.drift();
      periods[static_cast<size_t>(r)].push_back(std::move(period));
    }

  for (int i = 0; i < fabric.courses(); ++i) {
    const auto course = static_cast<std::uint32_t>(i);
    const Vec3 courseShift = fabric.courseOrigin(i);
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) {
      const std::vector<Vec3>& period = periods[static_cast<size_t>(i % fabric.repeatCourses())][static_cast<size_t>(slot)];
      const Rgb color = pathLineColor(fabric.courseYarn(i, slot).color, background);
      centerlines.first.push_back(static_cast<int>(centerlines.vertices.size()));
      for (int j = 0; j < fabric.wales(); ++j) {
        const Vec3 shift = courseShift + static_cast<double>(j / columns) * repeatDrift;
        const int c = j % columns;
        const int last = (j + 1 == fabric.wales()) ? samples : samples - 1;
        for (int k = 0; k <= last; ++k)
          centerlines.vertices.push_back(
              {toFloat(period[static_cast<size_t>(c * samples + k)] + shift), color, course});
      }
      centerlines.count.push_back(static_cast<int>(centerlines.vertices.size()) - centerlines.first.back());
      for (const Vec3& p : fabric.courseDataPoints(i, slot)) {
        dataPoints.positions.push_back(toFloat(p));
        scene.bounds.add(p);
      }
      if (options.controlPolygon) {
        const NurbsCurve nurbs = fabric.courseCurve(i, slot);
        polygons.first.push_back(static_cast<int>(polygons.vertices.size()));
        for (const Vec3& p : nurbs.controlPoints()) {
          polygons.vertices.push_back({toFloat(p), kControlPolygonColor, course});
          controlPoints.positions.push_back(toFloat(p));
          scene.bounds.add(p);
        }
        polygons.count.push_back(static_cast<int>(polygons.vertices.size()) - polygons.first.back());
      }
    }
  }
  for (const auto& v : centerlines.vertices) scene.bounds.add(v.position.cast<double>());
  // Room for the dots at the edges.
  scene.bounds.min -= Vec3::Constant(dataPoints.radius);
  scene.bounds.max += Vec3::Constant(dataPoints.radius);
  if (options.controlPolygon) scene.lines.push_back(std::move(polygons));
  scene.lines.push_back(std::move(centerlines));
  if (options.controlPolygon) scene.markers.push_back(std::move(controlPoints));
  scene.markers.push_back(std::move(dataPoints));
}

// Courses after which the fabric repeats: the stitch pattern and the colour and diameter cycles
// of stripes together.
int stripeCycle(const Fabric& fabric) {
  const FabricSpec& spec = fabric.spec();
  const auto length = [](size_t n) { return std::max<long>(1, static_cast<long>(n)); };
  const long stripes = fabric.pattern().isColorwork()
                           ? 1
                           : std::lcm(length(spec.courseColors.size()),
                                      length(spec.courseYarnDiameters.size()));
  return static_cast<int>(std::lcm(stripes, static_cast<long>(fabric.repeatCourses())));
}

// Margin of courses (or wales) around the tile, rounded up to whole cycles.
int marginCells(double reach, double spacing, int cycle) {
  const int cells = static_cast<int>(std::ceil(reach / spacing)) + 1;
  return (cells + cycle - 1) / cycle * cycle;
}

}  // namespace

// --- Fibre grooves: the normal map's coordinates ----------------------------------------------

FibreGrooves fibreGrooves(const Fabric& fabric, double yarnDiameter) {
  const FabricSpec& spec = fabric.spec();
  const ResolvedYarn yarn = resolveYarnStructure(spec);
  FibreGrooves out;
  // Fibres of diameter D fill kFibrePacking of the ply's section: n D² = φ dp², so the outer
  // layer holds π dp / D = π sqrt(n / φ) of them.
  out.grooves = static_cast<int>(std::clamp(
      std::round(std::numbers::pi * std::sqrt(yarn.fibresPerPly / kFibrePacking)), 6.0, 400.0));
  const auto sign = [](TwistDirection d) { return d == TwistDirection::Z ? 1.0 : -1.0; };
  const double ply = sign(yarn.direction) * yarn.twistPerMetre / 1000.0;
  if (yarn.plies == 1) {
    out.turnsPerMm = ply;  // the single's own twist is the one that shows
    return out;
  }
  // The singles as spun (the preset's singles factor on the single's count), twisted the other
  // way from the ply twist. Plying carries each single round the yarn's axis with the same side
  // inwards: on the ply's rotation-minimising frames that adds the ply helix's torsion,
  // Tp·cos²αp turns per mm of ply in the ply's direction (Treloar's untwisting of the singles).
  const YarnPreset& preset = yarnPreset(spec.yarnStructure.preset.empty() ? "ring-cotton"
                                                                          : spec.yarnStructure.preset);
  const double singles = defaultTwistPerMetre(preset, 1, yarn.tex / yarn.plies) / 1000.0;
  const PlyLayout layout = plyLayout(yarn.plies, yarnDiameter);
  const double tanHelix = 2.0 * std::numbers::pi * layout.helixRadius * std::abs(ply);
  const double cos2 = 1.0 / (1.0 + tanHelix * tanHelix);
  out.turnsPerMm = -sign(yarn.direction) * singles + ply * cos2;
  return out;
}

std::vector<float> fibreGroovePhase(const TriangleMesh& m, const FibreGrooves& grooves) {
  std::vector<float> out(m.positions.size(), 0.0F);
  const auto [stride, sides, rings] = ringLayout(m);
  if (stride < 2 || m.positions.size() < 2 * stride) return out;
  double s = 0.0;
  Vec3 previous = Vec3::Zero();
  for (size_t k = 0; k < rings; ++k) {
    Vec3 centre = Vec3::Zero();
    for (size_t i = 0; i < sides; ++i) centre += m.positions[k * stride + i].cast<double>();
    centre /= static_cast<double>(sides);
    if (k > 0) s += (centre - previous).norm();
    previous = centre;
    // v runs counter-clockwise about the tangent, as the ply phase does: a fibre of a Z twist is
    // at v = v0 + T s, so the groove phase is constant along it.
    const double turns = -grooves.turnsPerMm * s;
    for (size_t i = 0; i < stride; ++i) {
      const double v = m.uvs[k * stride + i].y();
      out[k * stride + i] = static_cast<float>(2.0 * std::numbers::pi * grooves.grooves * (v + turns));
    }
  }
  return out;
}

bool impostorApplies(const Fabric& fabric, const Camera& camera, int height, double cellPixels) {
  const LoopParameters& loop = fabric.loop();
  const double perPixel = camera.worldPerPixel(height);
  if (!std::isfinite(perPixel) || perPixel <= 0.0) return false;
  if (std::max(loop.loopWidth, loop.courseSpacing) >= cellPixels * perPixel) return false;
  if (std::abs(camera.viewDirection().z()) < 0.5) return false;  // the tile's margins assume it
  // The tile is whole repeats: a fabric smaller than one is drawn as it is.
  if (fabric.courses() < stripeCycle(fabric) || fabric.wales() < fabric.repeatWales()) return false;
  if (fabric.isTwoLayer()) return false;  // its courses do not repeat across: a tube is closed
  if (fabric.hasFreeEdges()) return false;  // every loop its own shape: no tile stands for them
  return true;
}

Scene buildImpostorScene(const Fabric& fabric, const SceneOptions& options) {
  options.sweep.validate();
  const LoopParameters& loop = fabric.loop();
  const double w = loop.loopWidth;
  const double c = loop.courseSpacing;
  const int cycle = stripeCycle(fabric);
  const int repeatWales = fabric.repeatWales();
  double thickest = 0.0;
  for (const Yarn& y : fabric.yarns()) thickest = std::max(thickest, y.diameter);
  // The tile: whole repeats, at least two wales and four courses.
  const int tileWales = (2 + repeatWales - 1) / repeatWales * repeatWales;
  const int tileCourses = (4 + cycle - 1) / cycle * cycle;
  // Around it, every loop that reaches into it, also seen up to 60° off the normal (a shift of
  // T·tan 60° in the plane).
  const double shift = 1.8 * loop.thickness + thickest;
  const int courseMargin = marginCells(loop.loopHeight + shift, c, cycle);
  const int waleMargin = marginCells(shift, w, repeatWales);
  FabricSpec spec = fabric.spec();
  spec.courses = tileCourses + 2 * courseMargin;
  spec.wales = tileWales + 2 * waleMargin;
  // The tile's loops are the fabric's: through the points the fabric's relaxation already moved,
  // so the tile does not relax them a second time (seconds, for the same centreline).
  if (const auto& relaxation = fabric.relaxation()) {
    spec.relax = false;
    spec.dataPointDisplacements = relaxation->displacements;
  }
  const Fabric tile(spec);

  Scene scene;
  const Vec3 first = fabric.spec().origin;
  if (options.detail == YarnDetail::Ply) {
    // The tile's courses as plies, in the tile fabric's coordinates (its origin is the fabric's):
    // the whole fabric reaches from the tile's lowest corner to its highest moved by the courses
    // and wales the fabric has beyond the tile.
    addPlyMeshes(scene, tile, options);
    const Bounds all = scene.bounds;
    const Vec3 beyond = fabric.loopOffset(fabric.courses() - tile.courses(), fabric.wales() - tile.wales());
    scene.bounds = Bounds{all.min, all.max + beyond};
  } else {
    addLoopMeshes(scene, tile, options, tile.courses(), tile.wales());
    // Bounds of the whole fabric: each mesh moved by loop (0, 0)'s and loop (m-1, n-1)'s offsets.
    const Vec3 last = first + fabric.loopOffset(fabric.courses() - 1, fabric.wales() - 1);
    scene.bounds = {};
    for (const MeshBatch& batch : scene.meshes) {
      const Bounds mesh = meshBounds(batch.mesh);
      scene.bounds.add(Bounds{mesh.min + first, mesh.max + last});
    }
  }
  Impostor impostor;
  impostor.tileOrigin = (first + fabric.loopOffset(courseMargin, waleMargin)).head<2>();
  impostor.period = Vec2(tileWales * w, tileCourses * c);
  impostor.planeZ = first.z() + 0.5 * loop.thickness;
  impostor.min = scene.bounds.min.head<2>();
  impostor.max = scene.bounds.max.head<2>();
  scene.impostor = impostor;
  scene.shadows = options.shadows;
  return scene;
}

// --- Level of detail across detail levels ------------------------------------------------------

YarnDetail detailForPixels(const Fabric& fabric, YarnDetail asked, double worldPerPixel) {
  if (!std::isfinite(worldPerPixel) || worldPerPixel <= 0.0) return asked;
  double thinnest = fabric.loop().yarnDiameter;
  for (const Yarn& y : fabric.yarns()) thinnest = std::min(thinnest, y.diameter);
  // From the detail asked down to the tube, the first whose parts are wide enough.
  // Fibres are drawn over the plies, so they need what plies need (a ribbon is widened to a pixel).
  if (asked == YarnDetail::Ply || asked == YarnDetail::Fibre) {
    const ResolvedYarn yarn = resolveYarnStructure(fabric.spec());
    if (plyLayout(yarn.plies, thinnest).plyDiameter >= kPlyMinPixels * worldPerPixel)
      return asked;
  }
  return YarnDetail::Tube;
}

DetailLevel chooseDetailLevel(const Fabric& fabric, const SceneOptions& options,
                              const Camera& camera, int height, double cellPixels) {
  DetailLevel level{options.detail, false, options.sweep};
  if (options.view == View::Path) return {YarnDetail::Tube, false, options.sweep};
  if (options.view == View::Yarn || !options.adaptiveDetail) return level;
  if (options.impostor && options.view == View::Fabric &&
      impostorApplies(fabric, camera, height, cellPixels)) {
    level.impostor = true;  // the tile at the detail and sweep asked: it keeps the yarn's look
    // Fibres a few hundredths of a pixel wide add nothing to a tile: its loops keep their plies.
    if (level.detail == YarnDetail::Fibre) level.detail = YarnDetail::Ply;
    return level;
  }
  const double perPixel = camera.worldPerPixel(height);
  level.detail = detailForPixels(fabric, options.detail, perPixel);
  level.sweep = levelOfDetail(fabric, options.sweep, perPixel);
  return level;
}

Scene buildDetailScene(const Fabric& fabric, const SceneOptions& options, const DetailLevel& level,
                       const Rgb& background) {
  SceneOptions chosen = options;
  chosen.detail = level.detail;
  chosen.sweep = level.sweep;
  return level.impostor ? buildImpostorScene(fabric, chosen) : buildScene(fabric, chosen, background);
}

View parseView(const std::string& text) {
  if (text == "fabric") return View::Fabric;
  if (text == "loop") return View::Loop;
  if (text == "path") return View::Path;
  if (text == "yarn") return View::Yarn;
  throw InvalidParameterError("view", "must be fabric, loop, path or yarn, got '" + text + "'");
}

bool parseOnOff(const std::string& field, const std::string& text) {
  if (text == "on") return true;
  if (text == "off") return false;
  throw InvalidParameterError(field, "must be on or off, got '" + text + "'");
}

void validateYarnLength(double lengthMm) {
  if (!std::isfinite(lengthMm) || lengthMm <= 0.0 || lengthMm > kMaxYarnLengthMm)
    throw InvalidParameterError("yarn_length", "must be a length in mm greater than 0 and at most " +
                                                   std::to_string(static_cast<int>(kMaxYarnLengthMm)) +
                                                   ", got " + [&] {
                                                     std::ostringstream t;
                                                     t << lengthMm;
                                                     return t.str();
                                                   }());
}

Rgb pathLineColor(const Rgb& yarn, const Rgb& background) {
  const float distance = std::abs(yarn.r - background.r) + std::abs(yarn.g - background.g) +
                         std::abs(yarn.b - background.b);
  if (distance >= 0.5F) return yarn;
  return luminance(background) > 0.5F ? Rgb{0.08F, 0.08F, 0.08F} : Rgb{0.95F, 0.95F, 0.95F};
}

SweepOptions levelOfDetail(const Fabric& fabric, const SweepOptions& requested,
                           double worldPerPixel) {
  requested.validate();
  if (!std::isfinite(worldPerPixel) || worldPerPixel <= 0.0) return requested;
  constexpr double kPixelsPerStep = 3.0;
  // Length of one loop's centreline, from a coarse polyline: about 3.4 W for the paper's loop; for a
  // pattern the longest mean over a course's yarn.
  double length = 0.0;
  for (int r = 0; r < fabric.repeatCourses(); ++r)
    for (const CoursePath& path : fabric.repeatCourse(r)) {
      const int n = 64 * path.columns();
      double l = 0.0;
      for (int k = 0; k < n; ++k)
        l += (path.curve.point((k + 1.0) / n) - path.curve.point(static_cast<double>(k) / n)).norm();
      length = std::max(length, l / path.columns());
    }
  double thickest = 0.0;
  for (const Yarn& y : fabric.yarns()) thickest = std::max(thickest, y.diameter);
  const Vec2 extent = requested.section.extent(thickest);
  const double perimeter = std::numbers::pi * 0.5 * (extent.x() + extent.y());  // about
  const auto steps = [&](double mm, int lowest, int highest) {
    const double n = std::ceil(mm / (kPixelsPerStep * worldPerPixel));
    return static_cast<int>(std::clamp(n, static_cast<double>(std::min(lowest, highest)),
                                       static_cast<double>(highest)));
  };
  SweepOptions lod = requested;
  if (requested.style == YarnStyle::Tube)
    lod.samplesPerLoop = steps(length, 16, requested.samplesPerLoop);
  lod.sides = steps(perimeter, 6, requested.sides);
  if (lod.sides % 2 == 1 && lod.sides < requested.sides) ++lod.sides;  // symmetric outlines
  return lod;
}

Scene buildScene(const Fabric& fabric, const SceneOptions& options, const Rgb& background) {
  options.sweep.validate();
  Scene scene;
  const bool plies = options.detail != YarnDetail::Tube;
  const bool fibres = options.detail == YarnDetail::Fibre;
  switch (options.view) {
    case View::Fabric:
      if (plies) addPlyMeshes(scene, fabric, options);
      else addLoopMeshes(scene, fabric, options, fabric.courses(), fabric.wales());
      if (fibres) detail::addFibreSets(scene, fabric, options);
      break;
    case View::Loop:
      if (plies) {
        // Loop (0, 0) alone: the plies of a one-loop fabric with the same centreline.
        FabricSpec spec = fabric.spec();
        spec.courses = spec.wales = 1;
        // A loop alone has no edges: a free fabric's is the interior's, the periodic repeat's.
        spec.relaxBoundary = RelaxBoundary::Periodic;
        if (const auto& relaxation = fabric.relaxation()) {
          spec.relax = false;
          spec.dataPointDisplacements = relaxation->displacements;
        }
        const Fabric one(spec);
        addPlyMeshes(scene, one, options);
        if (fibres) detail::addFibreSets(scene, one, options);
      } else {
        addLoopMeshes(scene, fabric, options, 1, 1);
      }
      break;
    case View::Path: addPath(scene, fabric, options, background); break;
    case View::Yarn:
      addStraightYarn(scene, fabric, options);
      if (fibres) detail::addFibreSets(scene, fabric, options);
      break;
  }
  scene.shadows = options.shadows;
  return scene;
}

}  // namespace knitsim::render
