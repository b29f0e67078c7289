// Camera and shadow rays through Embree. The geometry is re-centred on its bounding box and
// measured in units of the scene's diagonal before it is handed to Embree (which works in
// float): scenes far from the origin keep their precision, and a scaled scene gives Embree
// the same numbers. In scene units Embree's answers depended on the scale: with the Cornell
// box ×1e-3, a 16-ray packet let through a shadow ray that a single ray found blocked at
// t = 0.155 (a grazing line along a block's side), which moved the radiosity by up to 1e-3
// per node. Ray parameters t are the same in both units.
#pragma once
#include <memory>
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct RayHit {
  bool hit = false;
  double t = 0;
  int face = -1;
  int triangle = -1;   ///< index into the face's triangles
  Vec3 point;
};

class RayTracer {
 public:
  explicit RayTracer(const Polyhedra& mesh);
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  /// Nearest hit along o + t·d, t in (tnear, tfar).
  RayHit intersect(Vec3 o, Vec3 d, double tnear = 0, double tfar = INFINITY) const;
  /// Whether anything lies on o + t·d for t in (0, tfar).
  bool occluded(Vec3 o, Vec3 d, double tfar) const;
  /// Whether anything blocks each of the `count` segments origin → targets[i]·(1−1e-5).
  /// Writes 1 (visible) or 0 into visible[i]; uses Embree's packets.
  void visible16(Vec3 origin, const Vec3* targets, int count, float* visible) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra
