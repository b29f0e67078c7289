// Uniform random points on a scene's surfaces (area-weighted): what the tests, the bench
// tools and `penumbra irradiance --random` compare estimators at.
#pragma once
#include <cstdint>
#include <vector>

#include "penumbra/renderer/scene.hpp"

namespace penumbra {

struct SurfacePoint {
  Vec3 p, n;  ///< n: the face's normal, or its opposite on a double-sided face's back
  int face;
};

struct SurfaceSampling {
  bool skip_lights = true;  ///< leave out the lights' faces
  bool back_sides = true;   ///< a double-sided face counts once per side (n = ± its normal)
  double margin = 0;        ///< barycentric coordinates kept ≥ margin (off the edges)
};

/// `count` points from the same seed are the same points; none when no face qualifies.
std::vector<SurfacePoint> random_surface_points(const Scene& scene, int count, uint64_t seed,
                                                const SurfaceSampling& sampling = {});

}  // namespace penumbra
