#include "knitsim/render/ambient_occlusion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "knitsim/errors.hpp"

namespace knitsim::render {

namespace {

struct Sphere {
  Vec3 center;
  double radiusSquared;
};

// Van der Corput radical inverse in base 2: the second Hammersley coordinate.
double radicalInverse(unsigned k) {
  double result = 0.0;
  double digit = 0.5;
  for (; k != 0; k >>= 1, digit *= 0.5)
    if (k & 1U) result += digit;
  return result;
}

// Any unit vector perpendicular to n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 axis = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(axis).normalized();
}

// Centreline spheres of one cell's stretch of yarn (repeat course `row`, any wale), at most a
// quarter diameter apart, in the course coordinates of `row` moved by `shift`.
void addCellSpheres(std::vector<Vec3>& out, const CoursePath& path, int wale, const Vec3& shift,
                    double diameter) {
  const double columns = path.columns();
  const auto at = [&](double t) -> Vec3 { return path.curve.point((wale + t) / columns) + shift; };
  constexpr int kProbe = 256;
  double length = 0.0;
  for (int k = 0; k < kProbe; ++k) length += (at((k + 1.0) / kProbe) - at(k / double{kProbe})).norm();
  const int count = std::max(16, static_cast<int>(std::ceil(length / (0.25 * diameter))));
  for (int k = 0; k < count; ++k) out.push_back(at(static_cast<double>(k) / count));
}

// Cosine-weighted hemisphere directions in a local frame (x, y tangent, z normal).
std::vector<Vec3> hemisphereDirections(int rays) {
  std::vector<Vec3> local;
  const auto count = static_cast<unsigned>(rays);
  for (unsigned k = 0; k < count; ++k) {
    const double u1 = (k + 0.5) / count;
    const double phi = 2.0 * std::numbers::pi * radicalInverse(k);
    const double r = std::sqrt(u1);
    local.emplace_back(r * std::cos(phi), r * std::sin(phi), std::sqrt(1.0 - u1));
  }
  return local;
}

// Spheres the ray starts in are the yarn's own surface; far ones cannot be reached.
bool mayOcclude(const Sphere& s, const Vec3& origin, double reach, double radius) {
  const double dist = (s.center - origin).norm();
  return dist * dist > 1.0201 * s.radiusSquared && dist < reach + radius;
}

// The fraction of the rays from `origin` about `n` that hit one of `nearby` within `reach`;
// `v` turns the pattern, so neighbouring vertices do not share ray directions.
float occludedFraction(const Vec3& origin, const Vec3& n, size_t v, const std::vector<Vec3>& local,
                       const std::vector<const Sphere*>& nearby, double reach) {
  if (nearby.empty()) return 0.0F;
  const Vec3 t0 = perpendicular(n);
  const Vec3 b0 = n.cross(t0);
  const double turn = 2.0 * std::numbers::pi * radicalInverse(static_cast<unsigned>(v) * 7919U + 1U);
  const Vec3 t = std::cos(turn) * t0 + std::sin(turn) * b0;
  const Vec3 b = n.cross(t);
  int hits = 0;
  for (const Vec3& d : local) {
    const Vec3 dir = d.x() * t + d.y() * b + d.z() * n;
    for (const Sphere* s : nearby) {
      const Vec3 oc = s->center - origin;
      const double along = oc.dot(dir);
      if (along <= 0.0) continue;
      const double disc = along * along - (oc.squaredNorm() - s->radiusSquared);
      if (disc < 0.0) continue;
      if (along - std::sqrt(disc) < reach) {
        ++hits;
        break;
      }
    }
  }
  return static_cast<float>(hits) / static_cast<float>(local.size());
}

void validate(double diameter, const OcclusionOptions& options) {
  if (options.rays < 1) throw InvalidParameterError("rays", "must be at least 1");
  if (!std::isfinite(diameter) || diameter <= 0.0)
    throw InvalidParameterError("yarn_diameter", "must be a finite length in mm greater than 0");
}

}  // namespace

std::vector<float> bakeLoopOcclusion(const Fabric& fabric, const TriangleMesh& loopMesh,
                                     double diameter, const OcclusionOptions& options) {
  return bakeCellOcclusion(fabric, loopMesh, diameter, 0, 0, options);
}

std::vector<float> bakeCellOcclusion(const Fabric& fabric, const TriangleMesh& loopMesh,
                                     double diameter, int row, int column,
                                     const OcclusionOptions& options) {
  validate(diameter, options);
  const double radius = 0.5 * diameter;
  const double reach = options.reachDiameters * diameter;

  // The occluders: this loop and its neighbours that exist in a fabric of this size.
  const int courseReach = std::min(options.courseReach, fabric.courses() - 1);
  const int waleReach = std::min(options.waleReach, fabric.wales() - 1);
  // Every yarn of the courses and wales around the cell, in the cell's course coordinates.
  std::vector<Vec3> centers;
  const int rows = fabric.repeatCourses();
  const int columns = fabric.repeatWales();
  for (int di = -courseReach; di <= courseReach; ++di) {
    const int r = ((row + di) % rows + rows) % rows;
    for (const CoursePath& path : fabric.repeatCourse(r))
      for (int dj = -waleReach; dj <= waleReach; ++dj) {
        const int wale = column + dj;
        const int c = ((wale % columns) + columns) % columns;
        addCellSpheres(centers, path, c, fabric.loopOffset(di, wale - c), diameter);
      }
  }
  std::vector<Sphere> spheres;
  // Slightly shrunk, so that rays grazing the yarn's own surface do not count as occluded.
  const double occluderRadius = 0.97 * radius;
  for (const Vec3& c : centers) spheres.push_back({c, occluderRadius * occluderRadius});

  const std::vector<Vec3> local = hemisphereDirections(options.rays);
  std::vector<float> occlusion(loopMesh.vertexCount(), 0.0F);
  std::vector<const Sphere*> nearby;
  for (size_t v = 0; v < loopMesh.vertexCount(); ++v) {
    const Vec3 n = loopMesh.normals[v].cast<double>().normalized();
    const Vec3 origin = loopMesh.positions[v].cast<double>() + 0.02 * diameter * n;
    nearby.clear();
    for (const Sphere& s : spheres)
      if (mayOcclude(s, origin, reach, radius)) nearby.push_back(&s);
    occlusion[v] = occludedFraction(origin, n, v, local, nearby, reach);
  }
  return occlusion;
}

std::vector<float> bakeCourseOcclusion(const Fabric& fabric, int course,
                                       std::span<const Vec3f> positions,
                                       std::span<const Vec3f> normals, double diameter,
                                       const OcclusionOptions& options) {
  validate(diameter, options);
  if (course < 0 || course >= fabric.courses())
    throw InvalidParameterError("course", "must be a course of the fabric, got " + std::to_string(course));
  if (normals.size() != positions.size())
    throw InvalidParameterError("normals", "must be one a position");
  const double radius = 0.5 * diameter;
  const double reach = options.reachDiameters * diameter;
  const double occluderRadius = 0.97 * radius;  // as for the cells: grazing rays stay open

  // Every yarn of the courses around, over all wales, in fabric coordinates (as the course
  // sweeps lay them: period p of a course's path moved by p drifts).
  std::vector<Vec3> centers;
  const int reachCourses = std::min(options.courseReach, fabric.courses() - 1);
  for (int i = std::max(0, course - reachCourses);
       i <= std::min(fabric.courses() - 1, course + reachCourses); ++i)
    for (int slot = 0; slot < fabric.courseYarnCount(i); ++slot) {
      const CoursePath& path = fabric.coursePath(i, slot);
      const int columns = path.columns();
      for (int j = 0; j < fabric.wales(); ++j)
        addCellSpheres(centers, path, j % columns,
                       fabric.courseOrigin(i) + static_cast<double>(j / columns) * path.curve.drift(),
                       diameter);
    }
  std::vector<Sphere> spheres;
  for (const Vec3& c : centers) spheres.push_back({c, occluderRadius * occluderRadius});

  // A grid of cells as wide as a sphere's reach: a point's occluders are in the 27 around it.
  const double cell = reach + radius;
  const auto index = [&](double x) { return static_cast<long long>(std::floor(x / cell)); };
  const auto key = [](long long x, long long y, long long z) {
    return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
  };
  std::unordered_map<long long, std::vector<const Sphere*>> grid;
  for (const Sphere& s : spheres)
    grid[key(index(s.center.x()), index(s.center.y()), index(s.center.z()))].push_back(&s);

  const std::vector<Vec3> local = hemisphereDirections(options.rays);
  std::vector<float> occlusion(positions.size(), 0.0F);
  std::vector<const Sphere*> nearby;
  for (size_t v = 0; v < positions.size(); ++v) {
    const Vec3 n = normals[v].cast<double>().normalized();
    const Vec3 origin = positions[v].cast<double>() + 0.02 * diameter * n;
    nearby.clear();
    const long long x = index(origin.x()), y = index(origin.y()), z = index(origin.z());
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(x + dx, y + dy, z + dz));
          if (it == grid.end()) continue;
          for (const Sphere* s : it->second)
            if (mayOcclude(*s, origin, reach, radius)) nearby.push_back(s);
        }
    occlusion[v] = occludedFraction(origin, n, v, local, nearby, reach);
  }
  return occlusion;
}

}  // namespace knitsim::render
