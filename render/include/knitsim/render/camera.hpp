#pragma once
// The camera: a perspective view that frames a bounding box from a direction given by azimuth
// and elevation. Pure geometry with no GL, so tests can project model points to pixels.
//
// The fabric lies in the xy plane with courses going up +y; its technical face looks toward +z
// (the legs of each new loop lie over the head of the old one), its back toward -z.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>

#include "knitsim/types.hpp"

namespace knitsim::render {

//! An axis-aligned box; empty until a point is added.
struct Bounds {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  void add(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void add(const Bounds& b) {
    if (b.empty()) return;
    add(b.min);
    add(b.max);
  }
  [[nodiscard]] bool empty() const { return !(min.array() <= max.array()).all(); }
  [[nodiscard]] Vec3 center() const { return 0.5 * (min + max); }
  [[nodiscard]] Vec3 corner(int k) const {
    return {(k & 1) ? max.x() : min.x(), (k & 2) ? max.y() : min.y(), (k & 4) ? max.z() : min.z()};
  }
};

enum class CameraPreset {
  Front,    //!< from +z: the technical face
  Back,     //!< from -z: the technical back, heads and sinker loops
  Oblique,  //!< from the front, 35° to the right and 30° up
};

//! "front", "back", "oblique" -> preset. Throws InvalidParameterError("camera", ...).
[[nodiscard]] CameraPreset parseCameraPreset(const std::string& text);

struct CameraOptions {
  CameraPreset preset = CameraPreset::Front;
  double azimuthDegrees = 0.0;    //!< about +y, from +z toward +x; added to the preset's
  double elevationDegrees = 0.0;  //!< above the xz plane; added to the preset's
  double zoom = 1.0;              //!< > 1 narrows the field of view around the centre
  double verticalFovDegrees = 30.0;

  //! Throws InvalidParameterError (zoom, elevation, azimuth) for values that give no view.
  void validate() const;
};

//! A placed camera for an image of width × height pixels.
struct Camera {
  Vec3 eye = Vec3::Zero();
  Vec3 target = Vec3::Zero();
  Vec3 up = Vec3::UnitY();
  double verticalFov = 0.5;  //!< radians, zoom applied
  double aspect = 1.0;       //!< width / height
  double nearPlane = 0.1;
  double farPlane = 100.0;

  //! World to eye coordinates (OpenGL convention: the camera looks down -z).
  [[nodiscard]] Eigen::Matrix4d viewMatrix() const;
  //! Eye to clip coordinates.
  [[nodiscard]] Eigen::Matrix4d projectionMatrix() const;
  [[nodiscard]] Eigen::Matrix4d viewProjection() const { return projectionMatrix() * viewMatrix(); }
  //! Unit vector from the target toward the eye.
  [[nodiscard]] Vec3 viewDirection() const { return (eye - target).normalized(); }

  //! Pixel coordinates of a world point in a width × height image: x to the right, y down, pixel
  //! (i, j) covering [i, i+1) × [j, j+1); z is the eye distance along the view axis.
  [[nodiscard]] Vec3 project(const Vec3& world, int width, int height) const;
  //! World-space length that covers one pixel at the target's distance.
  [[nodiscard]] double worldPerPixel(int height) const;
};

//! A camera that looks at the box's centre from the options' direction, at the distance where all
//! eight corners fit the image with a small margin, then zooms.
[[nodiscard]] Camera frameBounds(const Bounds& bounds, const CameraOptions& options, int width,
                                 int height);

}  // namespace knitsim::render
