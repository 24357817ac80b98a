#include "knitsim/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "knitsim/errors.hpp"

namespace knitsim::render {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kFrameMargin = 0.92;  // the box fills 92 % of the tighter image side

struct PresetDirection {
  double azimuth;
  double elevation;
};

PresetDirection presetDirection(CameraPreset preset) {
  switch (preset) {
    case CameraPreset::Front: return {0.0, 0.0};
    case CameraPreset::Back: return {180.0, 0.0};
    case CameraPreset::Oblique: return {35.0, 30.0};
  }
  return {0.0, 0.0};
}

}  // namespace

CameraPreset parseCameraPreset(const std::string& text) {
  if (text == "front") return CameraPreset::Front;
  if (text == "back") return CameraPreset::Back;
  if (text == "oblique") return CameraPreset::Oblique;
  throw InvalidParameterError("camera", "must be front, back or oblique, got '" + text + "'");
}

void CameraOptions::validate() const {
  if (!std::isfinite(zoom) || zoom <= 0.0)
    throw InvalidParameterError("zoom", "must be a finite number greater than 0");
  if (!std::isfinite(azimuthDegrees))
    throw InvalidParameterError("azimuth", "must be a finite angle in degrees");
  const double elevation = elevationDegrees + presetDirection(preset).elevation;
  // Straight up or down the view direction is parallel to +y and the image has no "up".
  if (!std::isfinite(elevationDegrees) || std::abs(elevation) > 89.0)
    throw InvalidParameterError("elevation",
                                "the camera's elevation (preset plus --elevation) must lie within "
                                "±89 degrees");
  if (!std::isfinite(verticalFovDegrees) || verticalFovDegrees <= 1.0 || verticalFovDegrees >= 120.0)
    throw InvalidParameterError("vertical_fov", "must lie between 1 and 120 degrees");
}

Eigen::Matrix4d Camera::viewMatrix() const {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d Camera::projectionMatrix() const {
  const double t = 1.0 / std::tan(0.5 * verticalFov);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (farPlane + nearPlane) / (nearPlane - farPlane);
  m(2, 3) = 2.0 * farPlane * nearPlane / (nearPlane - farPlane);
  m(3, 2) = -1.0;
  return m;
}

Vec3 Camera::project(const Vec3& world, int width, int height) const {
  const Eigen::Vector4d clip = viewProjection() * world.homogeneous();
  const double x = clip.x() / clip.w();
  const double y = clip.y() / clip.w();
  return {(x + 1.0) * 0.5 * width, (1.0 - y) * 0.5 * height, clip.w()};
}

double Camera::worldPerPixel(int height) const {
  return 2.0 * (eye - target).norm() * std::tan(0.5 * verticalFov) / height;
}

Camera frameBounds(const Bounds& bounds, const CameraOptions& options, int width, int height) {
  options.validate();
  if (bounds.empty()) throw InvalidInputError("nothing to frame: the scene is empty");
  const PresetDirection preset = presetDirection(options.preset);
  const double azimuth = (preset.azimuth + options.azimuthDegrees) * kDegree;
  const double elevation = (preset.elevation + options.elevationDegrees) * kDegree;
  const Vec3 toEye(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                   std::cos(azimuth) * std::cos(elevation));

  Camera cam;
  cam.target = bounds.center();
  cam.up = Vec3::UnitY();
  cam.aspect = static_cast<double>(width) / height;
  const double baseFov = options.verticalFovDegrees * kDegree;
  const double tanY = std::tan(0.5 * baseFov) * kFrameMargin;
  const double tanX = tanY * cam.aspect;

  // Eye at target + D·toEye; a corner at (x, y) across the view and zf beyond the target is in
  // the frame when |x| <= (D + zf)·tanX and |y| <= (D + zf)·tanY.
  const Vec3 forward = -toEye;
  const Vec3 right = forward.cross(cam.up).normalized();
  const Vec3 up = right.cross(forward);
  const double radius = std::max(0.5 * (bounds.max - bounds.min).norm(), 1e-9);
  double distance = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Vec3 c = bounds.corner(k) - cam.target;
    const double zf = c.dot(forward);
    distance = std::max({distance, std::abs(c.dot(right)) / tanX - zf, std::abs(c.dot(up)) / tanY - zf});
  }
  distance = std::max(distance, 1e-3 * radius);
  cam.eye = cam.target + distance * toEye;
  cam.verticalFov = 2.0 * std::atan(std::tan(0.5 * baseFov) / options.zoom);
  cam.nearPlane = std::max(0.9 * (distance - radius), 1e-3 * distance);
  cam.farPlane = distance + 1.1 * radius;
  return cam;
}

}  // namespace knitsim::render
