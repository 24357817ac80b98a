#pragma once
// Two relaxations that must agree to the bit (one thread against two, PhysicalRelaxOptions::threads):
// the iteration and stage counts, W, C, every energy term, the gradient, the clearance, the
// anchor stages and every relaxed data point and control point.

#include <gtest/gtest.h>

#include <cstddef>
#include <string>

#include "knitsim/mechanics/physical.hpp"

namespace knitsim::test {

inline void expectSameRelaxation(const PhysicalRelaxation& a, const PhysicalRelaxation& b, const std::string& what) {
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.stages, b.stages) << what;
  EXPECT_EQ(a.repeatWidth, b.repeatWidth) << what;
  EXPECT_EQ(a.courseSpacing, b.courseSpacing) << what;
  EXPECT_EQ(a.bendingEnergy, b.bendingEnergy) << what;
  EXPECT_EQ(a.contactEnergy, b.contactEnergy) << what;
  EXPECT_EQ(a.lengthEnergy, b.lengthEnergy) << what;
  EXPECT_EQ(a.gradientNorm, b.gradientNorm) << what;
  EXPECT_EQ(a.clearance, b.clearance) << what;
  EXPECT_EQ(a.anchorStages.size(), b.anchorStages.size()) << what;
  ASSERT_EQ(a.paths.size(), b.paths.size()) << what;
  std::size_t compared = 0;
  for (std::size_t r = 0; r < a.paths.size(); ++r) {
    ASSERT_EQ(a.paths[r].size(), b.paths[r].size()) << what;
    for (std::size_t s = 0; s < a.paths[r].size(); ++s) {
      const CoursePath& pa = a.paths[r][s];
      const CoursePath& pb = b.paths[r][s];
      ASSERT_EQ(pa.dataPoints.size(), pb.dataPoints.size()) << what;
      for (std::size_t k = 0; k < pa.dataPoints.size(); ++k)
        for (int c = 0; c < 3; ++c) {
          ASSERT_EQ(pa.dataPoints[k][c], pb.dataPoints[k][c]) << what << ", course " << r << " yarn " << s << " point " << k;
          ++compared;
        }
      const auto& ca = pa.curve.periodControlPoints();
      const auto& cb = pb.curve.periodControlPoints();
      ASSERT_EQ(ca.size(), cb.size()) << what;
      for (std::size_t k = 0; k < ca.size(); ++k)
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(ca[k][c], cb[k][c]) << what << ", course " << r << " yarn " << s << " control point " << k;
    }
  }
  EXPECT_GT(compared, 0u) << what;
}

}  // namespace knitsim::test
