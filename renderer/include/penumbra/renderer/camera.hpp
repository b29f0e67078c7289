// Pinhole camera rays.
#pragma once
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

class PinholeCamera {
 public:
  PinholeCamera(const Camera& camera, int width, int height);
  /// Direction (unit) of the ray through image coordinates (x, y) in pixels, y down.
  Vec3 direction(double x, double y) const;
  Vec3 position() const { return position_; }
  /// Depth of p along the viewing direction (negative behind the camera).
  double depth(Vec3 p) const { return dot(p - position_, forward_); }
  /// Image coordinates (x, y) in pixels of a point in front of the camera (depth > 0):
  /// the inverse of direction().
  void project(Vec3 p, double& x, double& y) const;

 private:
  Vec3 position_, forward_, right_, up_;
  double tan_half_, aspect_;
  int width_, height_;
};

}  // namespace penumbra
