#pragma once
// Vector types used throughout the library. Eigen is chosen for its fixed-size vectors and for the
// dense and sparse solvers that interpolation needs; it is header-only and a Debian package.

#include <Eigen/Core>

namespace knitsim {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;

}  // namespace knitsim
