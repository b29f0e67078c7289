// Uniform area sampling of a light σ: its triangles picked through the cumulative area,
// the remainder of the first coordinate reused inside the triangle (so a stratified u1
// stays stratified over σ). Shared by the direct-light Monte Carlo and the path tracer.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>
#include "penumbra/radiosity/direct_irradiance.hpp"

namespace penumbra {

struct LightSampler {
  std::vector<std::array<Vec3, 3>> triangles;
  std::vector<double> cdf;   ///< cumulative area fractions
  double area = 0;           ///< 0: degenerate (no area or no normal), emits nothing
  Vec3 normal;
  Rgb radiance;
  int face = -1;

  explicit LightSampler(const AreaLight& light)
      : triangles(light.polygon.triangles), normal(light.polygon.normal), radiance(light.radiance),
        face(light.polygon.face) {
    for (const auto& t : triangles) {
      area += 0.5 * length(cross(t[1] - t[0], t[2] - t[0]));
      cdf.push_back(area);
    }
    if (area > 0 && length(normal) > 0.5)
      for (double& c : cdf) c /= area;
    else
      area = 0;
  }

  /// The point of σ for (u1, u2) in [0, 1)², uniform in area.
  Vec3 point(double u1, double u2) const {
    const size_t t = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), u1) - cdf.begin()), cdf.size() - 1);
    const double lo = t == 0 ? 0 : cdf[t - 1];
    const double u = std::clamp((u1 - lo) / std::max(cdf[t] - lo, 1e-300), 0.0, 1.0);
    const double su = std::sqrt(u);
    const auto& tri = triangles[t];
    return (1 - su) * tri[0] + (su * (1 - u2)) * tri[1] + (su * u2) * tri[2];
  }
};

}  // namespace penumbra
