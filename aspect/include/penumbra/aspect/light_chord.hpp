// σ's chord in a plane: where a plane through the scene meets the convex hull of the light.
#pragma once
#include <cmath>

#include "penumbra/aspect/light_polygon.hpp"

namespace penumbra {

/// The chord in which the plane {x : normal·x = offset} meets σ's convex hull: its ends y0,
/// y1, the extremes along the plane's trace on σ's plane (normal × σ's normal; every point of
/// the chord lies on that line). A hull vertex within eps of the plane counts as lying in it
/// (eps = 0: exactly on it); false where the plane misses the hull, every vertex more than
/// eps to one side. Where the plane only touches a vertex, y0 = y1.
inline bool light_chord(const LightPolygon& L, Vec3 normal, double offset, double eps, Vec3& y0, Vec3& y1) {
  bool any = false;
  const Vec3 trace = cross(normal, L.normal);
  auto take = [&](Vec3 y) {
    if (!any) { y0 = y1 = y; any = true; return; }
    if (dot(y - y0, trace) < 0) y0 = y;
    if (dot(y - y1, trace) > 0) y1 = y;
  };
  const size_t nh = L.hull.size();
  for (size_t k = 0; k < nh; ++k) {
    const Vec3 h0 = L.hull[k], h1 = L.hull[(k + 1) % nh];
    const double d0 = dot(normal, h0) - offset, d1 = dot(normal, h1) - offset;
    if (std::fabs(d0) <= eps) take(h0);
    else if (std::fabs(d1) > eps && (d0 < 0) != (d1 < 0)) take(h0 + (d0 / (d0 - d1)) * (h1 - h0));
  }
  return any;
}

}  // namespace penumbra
