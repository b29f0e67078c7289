#include "penumbra/viewer/orbit_camera.hpp"

#include <algorithm>
#include <cmath>

namespace penumbra {
namespace {

// Rodrigues: v rotated by `angle` about the unit axis k.
Vec3 rotate(Vec3 v, Vec3 k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return c * v + s * cross(k, v) + ((1 - c) * dot(k, v)) * k;
}

// glTF is +Y up (glTF 2.0, "Coordinate system and units"), so the turntable turns about Y
// whatever the tilt of the starting camera.
constexpr Vec3 kWorldUp{0, 1, 0};
constexpr double kRadiansPerPixel = 0.005;

}  // namespace

CameraFrame camera_frame(const Camera& c) {
  // Must stay the construction of PinholeCamera (renderer/src/camera.cpp).
  CameraFrame f;
  f.eye = c.position;
  f.forward = normalize(c.forward);
  f.right = normalize(cross(f.forward, c.up));
  if (!(length(f.right) > 0.5)) f.right = normalize(cross(f.forward, Vec3{0, 0, 1}));
  f.up = cross(f.right, f.forward);
  return f;
}

Mat4 operator*(const Mat4& a, const Mat4& b) { return multiply(a, b); }

std::array<float, 16> to_float(const Mat4& m) {
  std::array<float, 16> f;
  for (int i = 0; i < 16; ++i) f[i] = float(m[i]);
  return f;
}

Mat4 view_matrix(const CameraFrame& f, Vec3 origin) {
  const Vec3 e = f.eye - origin;
  const Vec3 r = f.right, u = f.up, b = -f.forward;   // the eye looks down −z
  return {r.x, u.x, b.x, 0,
          r.y, u.y, b.y, 0,
          r.z, u.z, b.z, 0,
          -dot(r, e), -dot(u, e), -dot(b, e), 1};
}

Mat4 perspective_matrix(double yfov, double aspect, double near, double far) {
  // Maps eye-space x/(−z) = tan(yfov/2)·aspect to NDC x = 1, as PinholeCamera maps image
  // x = width to the same ray: pixel centres (x + ½, y + ½) agree.
  const double t = 1.0 / std::tan(0.5 * yfov);
  Mat4 m{};
  m[0] = t / aspect;
  m[5] = t;
  m[10] = (far + near) / (near - far);
  m[11] = -1;
  m[14] = 2 * far * near / (near - far);
  return m;
}

void clip_planes(const CameraFrame& f, const Box3& b, double& near, double& far) {
  double zmin = INFINITY, zmax = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner{(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z};
    const double z = dot(corner - f.eye, f.forward);
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  if (!(zmax > 0)) { near = 1e-3; far = 1; return; }   // everything behind: nothing to see
  far = zmax * 1.01;
  // From outside the box the near plane hugs it, with 10% of room for overlay lines that
  // are drawn slightly toward the eye (renderer_gl.cpp); inside a room a near/far ratio of
  // 1e-3 keeps 24-bit depth fine enough.
  near = std::max(zmin * 0.9, far * 1e-3);
}

OrbitCamera::OrbitCamera(const Camera& start, const Box3& bounds)
    : start_(start), radius_(0.5 * length(bounds.diagonal())), world_up_(kWorldUp) {
  if (!(radius_ > 0)) radius_ = 1;
  // The target: the point in front of the camera nearest the scene's centre.
  const Vec3 center = 0.5 * (bounds.lo + bounds.hi);
  const double d = dot(center - start.position, normalize(start.forward));
  start_distance_ = d > 0.05 * radius_ ? d : radius_;
  reset();
}

void OrbitCamera::reset() {
  // The start camera's values untouched (not re-normalised), so the first frame is the
  // offline renderer's camera bit for bit.
  eye_ = start_.position;
  forward_ = start_.forward;
  up_ = start_.up;
  distance_ = start_distance_;
}

void OrbitCamera::orbit(double dx, double dy) {
  CameraFrame f = frame();
  const Vec3 target = f.eye + distance_ * f.forward;
  // Yaw: dragging right turns the scene right (the eye goes left around the target).
  f.forward = rotate(f.forward, world_up_, -dx * kRadiansPerPixel);
  f.up = rotate(f.up, world_up_, -dx * kRadiansPerPixel);
  f.right = normalize(cross(f.forward, f.up));
  // Pitch, stopped short of the poles (where the turntable's yaw axis would be the view
  // axis) unless it moves away from them.
  const Vec3 pf = rotate(f.forward, f.right, -dy * kRadiansPerPixel);
  const Vec3 pu = rotate(f.up, f.right, -dy * kRadiansPerPixel);
  if (std::fabs(dot(pf, world_up_)) < 0.995 || std::fabs(dot(pf, world_up_)) < std::fabs(dot(f.forward, world_up_))) {
    f.forward = pf;
    f.up = pu;
  }
  forward_ = normalize(f.forward);
  up_ = normalize(cross(cross(forward_, f.up), forward_));
  eye_ = target - distance_ * forward_;
}

void OrbitCamera::pan(double dx, double dy, int viewport_height) {
  const CameraFrame f = frame();
  const double world_per_pixel = 2 * distance_ * std::tan(0.5 * start_.yfov) / std::max(1, viewport_height);
  eye_ += world_per_pixel * (-dx * f.right + dy * f.up);
}

void OrbitCamera::zoom(double steps) {
  const CameraFrame f = frame();
  const Vec3 target = f.eye + distance_ * f.forward;
  distance_ = std::max(distance_ * std::pow(0.85, steps), 1e-4 * radius_);
  eye_ = target - distance_ * f.forward;
}

Camera OrbitCamera::camera() const {
  Camera c = start_;
  c.position = eye_;
  c.forward = forward_;
  c.up = up_;
  return c;
}

CameraFrame OrbitCamera::frame() const { return camera_frame(camera()); }

}  // namespace penumbra
