#include "penumbra/renderer/camera.hpp"

#include <cmath>

namespace penumbra {

PinholeCamera::PinholeCamera(const Camera& c, int width, int height)
    : position_(c.position), tan_half_(std::tan(0.5 * c.yfov)),
      aspect_(double(width) / double(height)), width_(width), height_(height) {
  forward_ = normalize(c.forward);
  right_ = normalize(cross(forward_, c.up));
  if (!(length(right_) > 0.5)) right_ = normalize(cross(forward_, Vec3{0, 0, 1}));
  up_ = cross(right_, forward_);
}

Vec3 PinholeCamera::direction(double x, double y) const {
  const double sx = (2 * x / width_ - 1) * tan_half_ * aspect_;
  const double sy = (1 - 2 * y / height_) * tan_half_;
  return normalize(forward_ + sx * right_ + sy * up_);
}

void PinholeCamera::project(Vec3 p, double& x, double& y) const {
  const Vec3 v = p - position_;
  const double z = dot(v, forward_);
  const double sx = dot(v, right_) / z, sy = dot(v, up_) / z;
  x = 0.5 * width_ * (sx / (tan_half_ * aspect_) + 1);
  y = 0.5 * height_ * (1 - sy / tan_half_);
}

}  // namespace penumbra
