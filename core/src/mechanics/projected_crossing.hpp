#pragma once
// Where two chords of yarn cross in the xy projection (the fabric seen from the front), for the
// crossing counts that check a relaxation kept its interlacing (physical.cpp, two_layer_relax.cpp).

#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace knitsim::mechanics {

struct ProjectedCrossing {
  double t = 0.0, w = 0.0;  // the crossing's place along a0→a1 and b0→b1, in (0, 1)
  int front = 0;            // +1: chord a is in front (larger z) there; -1: chord b
  int hand = 0;             // the sign of the crossing: front times the turn from a to b
};

// The crossing of chord a0→a1 with chord b0→b1 in the xy projection, if they cross strictly
// inside both (parallel chords never do).
inline std::optional<ProjectedCrossing> projectedCrossing(const Eigen::Vector3d& a0,
                                                          const Eigen::Vector3d& a1,
                                                          const Eigen::Vector3d& b0,
                                                          const Eigen::Vector3d& b1) {
  const Eigen::Vector2d r = (a1 - a0).head<2>(), s = (b1 - b0).head<2>();
  const double den = r.x() * s.y() - r.y() * s.x();
  if (std::abs(den) < 1e-300) return std::nullopt;
  const Eigen::Vector2d q = (b0 - a0).head<2>();
  const double t = (q.x() * s.y() - q.y() * s.x()) / den;
  const double w = (q.x() * r.y() - q.y() * r.x()) / den;
  if (!(t > 0.0 && t < 1.0 && w > 0.0 && w < 1.0)) return std::nullopt;
  const double za = a0.z() + t * (a1.z() - a0.z());
  const double zb = b0.z() + w * (b1.z() - b0.z());
  const int front = za > zb ? 1 : -1;
  return ProjectedCrossing{t, w, front, front * (den > 0.0 ? 1 : -1)};
}

}  // namespace knitsim::mechanics
