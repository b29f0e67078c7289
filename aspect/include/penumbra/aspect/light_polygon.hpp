// A planar polygonal light σ: its loops in 3D and in its own plane's 2D frame, the convex
// hull used to bound the shaft from a point to σ, and its triangles for area sampling.
#pragma once
#include <vector>
#include <array>
#include "penumbra/aspect/plane_frame.hpp"
#include "penumbra/aspect/polyhedra.hpp"
#include "penumbra/aspect/vec2.hpp"
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// σ's plane frame is the PlaneFrame it derives from: x = origin + a·u + b·v, n = N.
struct LightPolygon : PlaneFrame {
  int face = -1;                                ///< the face of the polyhedra it came from
  Vec3 normal;                                  ///< N: unit, towards the side σ lights
  std::vector<std::vector<Vec3>> loops;         ///< outer CCW about N, holes CW
  std::vector<std::vector<Vec2>> loops_2d;      ///< the same in the frame
  std::vector<Vec2> hull_2d;                    ///< convex hull, CCW about N
  std::vector<Vec3> hull;                       ///< the hull in 3D
  std::vector<std::array<Vec3, 3>> triangles;   ///< for sampling, CCW about N
  double area = 0;
  Box3 bounds;

  /// Signed height above σ's plane (positive on the lit side).
  double height(Vec3 x) const { return dot(normal, x - origin); }
  Vec2 to_2d(Vec3 x) const { return to2(x); }
  Vec3 to_3d(Vec2 q) const { return to3(q); }
  /// Whether a point of σ's plane frame lies inside σ (non-zero winding over all loops:
  /// the outer loop runs counter-clockwise and holes clockwise, so holes are outside).
  bool contains(Vec2 q) const;
};

/// σ from face `face` of `mesh`.
LightPolygon make_light_polygon(const Polyhedra& mesh, int face);

}  // namespace penumbra
