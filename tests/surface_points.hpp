// Random test points on a scene's surfaces (renderer/surface_points.hpp), in the form the
// tests that compare estimators point by point use.
#pragma once
#include <cstdint>
#include <vector>
#include "penumbra/renderer/surface_points.hpp"

namespace penumbra::testing {

using penumbra::SurfacePoint;

/// Uniform random points on the surface (area-weighted) with barycentric coordinates ≥
/// margin; a double-sided face counts once per side (n = ± its normal).
inline std::vector<SurfacePoint> random_points(const Scene& scene, int count, uint64_t seed, bool skip_lights,
                                               double margin = 1e-3) {
  return random_surface_points(scene, count, seed, {.skip_lights = skip_lights, .back_sides = true, .margin = margin});
}

}  // namespace penumbra::testing
