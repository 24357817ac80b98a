#pragma once
// Crossings of yarn stretches in the xy projection (the front view), shared by the tests that check
// the knit/purl/tuck conventions of charts and of relaxed fabrics, the heads of loops, and C² along courses.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "knitsim/fabric.hpp"

namespace knitsim::test {

// A yarn stretch sampled in the xy projection, with its parameters (wale units).
struct Stretch {
  std::vector<Vec3> points;
  std::vector<double> u;
};

inline Stretch sampleStretch(const Fabric& f, int course, int slot, double u0, double u1, int samples) {
  Stretch s;
  for (int k = 0; k <= samples; ++k) {
    const double u = u0 + (u1 - u0) * k / samples;
    s.points.push_back(f.coursePoint(course, u, slot));
    s.u.push_back(u);
  }
  return s;
}

struct Crossing {
  double ua, ub;  // parameters on a and b
  double za, zb;  // heights there
};

// Every crossing of two stretches seen from the front (segment intersections in xy).
inline std::vector<Crossing> crossings(const Stretch& a, const Stretch& b) {
  std::vector<Crossing> out;
  for (size_t i = 0; i + 1 < a.points.size(); ++i) {
    const Vec2 p = a.points[i].head<2>(), r = a.points[i + 1].head<2>() - p;
    for (size_t j = 0; j + 1 < b.points.size(); ++j) {
      const Vec2 q = b.points[j].head<2>(), s = b.points[j + 1].head<2>() - q;
      const double den = r.x() * s.y() - r.y() * s.x();
      if (std::abs(den) < 1e-15) continue;
      const Vec2 qp = q - p;
      const double t = (qp.x() * s.y() - qp.y() * s.x()) / den;
      const double v = (qp.x() * r.y() - qp.y() * r.x()) / den;
      if (t < 0.0 || t >= 1.0 || v < 0.0 || v >= 1.0) continue;
      out.push_back({a.u[i] + t * (a.u[i + 1] - a.u[i]), b.u[j] + v * (b.u[j + 1] - b.u[j]),
                     a.points[i].z() + t * (a.points[i + 1].z() - a.points[i].z()),
                     b.points[j].z() + v * (b.points[j + 1].z() - b.points[j].z())});
    }
  }
  return out;
}

// The face yarn's slot at cell (i, j).
inline int faceSlot(const Fabric& f, int i, int j) {
  return f.pattern().course(i).faceSlot[static_cast<size_t>(j % f.repeatWales())];
}

// The head of a loop: the part of its cell within 0.2126·H of its top (Table I's P3 .. P5 for a
// loop of ordinary height; the same top part of a loop held tall by tucks or misses).
// The highest y of a cell's yarn.
inline double headTop(const Fabric& f, int course, int slot, int wale) {
  constexpr int kSteps = 400;
  double top = -1e300;
  for (int k = 0; k <= kSteps; ++k) top = std::max(top, f.coursePoint(course, wale + double(k) / kSteps, slot).y());
  return top;
}

inline std::array<double, 2> headRange(const Fabric& f, int course, int slot, int wale) {
  constexpr int kSteps = 400;
  const double top = headTop(f, course, slot, wale);
  const double below = top - (1.0 - 0.7874) * f.loop().loopHeight;
  double first = wale + 1.0, last = wale;
  for (int k = 0; k <= kSteps; ++k) {
    const double u = wale + double(k) / kSteps;
    if (f.coursePoint(course, u, slot).y() >= below) first = std::min(first, u), last = std::max(last, u);
  }
  return {first, last};
}

//! Every yarn of every course is C² at each of its data parameters (left and right derivatives
//! agree to the second) and passes through every `stride`-th data point; with `closed` (the
//! rounds of a tube) each course is one turn of a helix: its drift is one course spacing up, it
//! turns with C² (u = 0 against u = wales) and the next round starts where it ends.
inline void checkCoursesC2(const Fabric& f, const std::string& what, bool closed = false,
                           std::size_t stride = 3) {
  for (int i = 0; i < f.courses(); ++i)
    for (int slot = 0; slot < f.courseYarnCount(i); ++slot) {
      const NurbsCurve c = f.courseCurve(i, slot);
      const auto params = f.courseDataParameters(i, slot);
      for (std::size_t k = 1; k + 1 < params.size(); ++k) {
        const auto l = c.derivatives(params[k], 2, KnotSide::Left);
        const auto r = c.derivatives(params[k], 2, KnotSide::Right);
        for (std::size_t order = 0; order <= 2; ++order)
          ASSERT_LT((l[order] - r[order]).norm(), 1e-9 * (1.0 + r[order].norm()))
              << what << ": course " << i << " yarn " << slot << " derivative " << order
              << " jumps at u " << params[k];
      }
      const auto points = f.courseDataPoints(i, slot);
      for (std::size_t k = 0; k < params.size(); k += stride)
        ASSERT_LT((c.point(params[k]) - points[k]).norm(), 1e-9 * (1.0 + f.loop().loopWidth))
            << what << ": course " << i << " yarn " << slot << " misses data point " << k;
      if (!closed) continue;
      // A round of a tube is one turn of a helix: it ends one course spacing above its start,
      // going on as it began (C2 across the turn), and the next round starts there.
      const Vec3 climb(0.0, f.loop().courseSpacing, 0.0);
      EXPECT_LT((f.coursePath(i, slot).curve.drift() - climb).norm(), 1e-12) << what << ": course " << i;
      const auto a = c.derivatives(0.0, 2, KnotSide::Right);
      const auto b = c.derivatives(static_cast<double>(f.wales()), 2, KnotSide::Left);
      EXPECT_LT((a[0] + climb - b[0]).norm(), 1e-9 * (1.0 + a[0].norm()))
          << what << ": course " << i << " does not end one course above its start";
      for (std::size_t order = 1; order <= 2; ++order)
        EXPECT_LT((a[order] - b[order]).norm(), 1e-9 * (1.0 + a[order].norm()))
            << what << ": course " << i << " does not turn with C2 (derivative " << order << ")";
      if (i + 1 < f.courses()) {
        EXPECT_LT((f.courseCurve(i + 1, slot).point(0.0) - b[0]).norm(), 1e-9 * (1.0 + b[0].norm()))
            << what << ": round " << i + 1 << " does not start where round " << i << " ends";
      }
    }
}

}  // namespace knitsim::test
