// The shaft from a point q to σ — the convex hull of q and σ's hull — by its side planes
// (each through q and one edge of σ's hull, σ inside), to tell which occluders a
// validation at q must look at. Private to radiosity/src.
//
// Every segment the validator tests runs from q to a point of σ's hull (probes, candidate
// vertices on σ's edges or inside σ, points inside candidate rings): it lies inside every
// side plane, up to the rounding of its end point. A face whose bounding box lies outside
// one plane by more than `margin` (1e-6 × the scene's diagonal: far above that rounding and
// above the 1e-12 × diagonal by which block_state widens a face's box) is missed by every
// such segment, so leaving it out changes no verdict. The AABB of the shaft alone keeps
// about half of a box stack's faces for a point on the floor, the planes a few percent.
#pragma once
#include <cmath>
#include <vector>

#include "traversal_context.hpp"

namespace penumbra::traversal {

class ShaftPlanes {
 public:
  ShaftPlanes() = default;
  ShaftPlanes(const Context& C, Vec3 q) : L_(&C.L), margin_(1e-6 * C.diag) {
    const auto& hull = C.L.hull;
    Vec3 centroid;
    for (const Vec3& h : hull) centroid += h;
    centroid = centroid / double(std::max<size_t>(1, hull.size()));
    for (size_t i = 0; i < hull.size(); ++i) {
      Vec3 n = cross(hull[i] - q, hull[(i + 1) % hull.size()] - q);
      const double len = length(n);
      if (!(len > 0)) continue;  // q on the line of a hull edge: that plane bounds nothing
      n = n / len;
      if (dot(n, centroid - q) < 0) n = -n;
      planes_.push_back({n, dot(n, q)});
    }
  }

  /// Whether the box lies outside some side plane by more than the margin.
  bool misses(const Box3& b) const {
    for (const Plane& p : planes_) {
      // The box's corner farthest along the normal.
      const Vec3 far{p.n.x >= 0 ? b.hi.x : b.lo.x, p.n.y >= 0 ? b.hi.y : b.lo.y, p.n.z >= 0 ? b.hi.z : b.lo.z};
      if (dot(p.n, far) - p.d < -margin_) return true;
    }
    return false;
  }

  /// Whether the point x of σ's plane lies inside every side plane up to half the margin
  /// (then every point of the segment q → x does too, and misses() was conservative).
  bool holds(Vec2 x) const {
    if (!L_) return false;
    const Vec3 x3 = L_->to_3d(x);
    for (const Plane& p : planes_)
      if (dot(p.n, x3) - p.d < -0.5 * margin_) return false;
    return true;
  }

 private:
  struct Plane {
    Vec3 n;
    double d;
  };
  const LightPolygon* L_ = nullptr;
  double margin_ = 0;
  std::vector<Plane> planes_;
};

}  // namespace penumbra::traversal
