// An orthonormal frame of a plane: x = origin + a·u + b·v, n = u × v its unit normal.
#pragma once
#include "penumbra/aspect/vec2.hpp"
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

struct PlaneFrame {
  Vec3 origin, u, v, n;

  Vec2 to2(Vec3 x) const { const Vec3 d = x - origin; return {dot(d, u), dot(d, v)}; }
  Vec3 to3(Vec2 q) const { return origin + q.x * u + q.y * v; }

  /// The frame at `origin` of the plane with normal `normal` (any length), u along the part
  /// of `along` in the plane.
  static PlaneFrame through(Vec3 origin, Vec3 normal, Vec3 along) {
    PlaneFrame f;
    f.origin = origin;
    f.n = normalize(normal);
    f.u = normalize(along - dot(along, f.n) * f.n);
    f.v = cross(f.n, f.u);
    return f;
  }
};

}  // namespace penumbra
