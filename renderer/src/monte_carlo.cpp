#include "penumbra/renderer/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace penumbra {

MonteCarloDirect::MonteCarloDirect(const Scene& scene, const RayTracer& tracer)
    : scene_(scene), tracer_(tracer), offset_(1e-6 * scene.mesh.diagonal()) {
  for (const AreaLight& light : scene.lights) samplers_.emplace_back(light);
}

Estimate MonteCarloDirect::form_factor(size_t k, Vec3 p, Vec3 n, int receiver, int samples,
                                       Pcg32& rng) const {
  const LightSampler& s = samplers_[k];
  if (receiver == s.face || samples <= 0 || !(s.area > 0)) return {};
  // Stratify the unit square (a jittered √N × √N grid, or N × 1 strata when N is not a
  // square), pick the triangle by the first coordinate through the area CDF and reuse the
  // remainder, then warp to the triangle.
  const int side = int(std::lround(std::sqrt(double(samples))));
  const bool square = side * side == samples;
  const Vec3 origin = p + offset_ * n;
  double sum = 0, sum2 = 0;
  Vec3 targets[16];
  double weights[16];
  float visible[16];
  int batch = 0;
  long long rays = 0;
  auto flush = [&]() {
    rays += batch;
    tracer_.visible16(origin, targets, batch, visible);
    for (int i = 0; i < batch; ++i) {
      const double w = weights[i] * visible[i];
      sum += w;
      sum2 += w * w;
    }
    batch = 0;
  };
  for (int i = 0; i < samples; ++i) {
    double u1, u2;
    if (square) {
      u1 = ((i % side) + rng.uniform()) / side;
      u2 = ((i / side) + rng.uniform()) / side;
    } else {
      u1 = (i + rng.uniform()) / samples;
      u2 = rng.uniform();
    }
    const Vec3 x = s.point(u1, u2);
    const Vec3 d = x - p;
    const double d2 = dot(d, d);
    const double cos_p = dot(n, d), cos_s = -dot(s.normal, d);
    double w = 0;
    if (cos_p > 0 && cos_s > 0 && d2 > 0) w = cos_p * cos_s / (std::numbers::pi * d2 * d2) * s.area;
    if (w == 0) continue;  // below the horizon or behind σ: a zero sample, no ray needed
    // The ray ends a fixed distance in front of σ, not a fraction of its length short of x:
    // from a point near σ's plane the fraction is below Embree's float error and the ray
    // grazing σ would hit σ itself (measured: half of a wall light lost 1e-3 from it).
    targets[batch] = x + offset_ * s.normal;
    weights[batch] = w;
    if (++batch == 16) flush();
  }
  if (batch) flush();
  const double mean = sum / samples;
  const double var = std::max(sum2 / samples - mean * mean, 0.0);
  return {mean, std::sqrt(var / samples), rays};
}

RgbEstimate MonteCarloDirect::irradiance(Vec3 p, Vec3 n, int receiver, int samples, Pcg32& rng) const {
  RgbEstimate e;
  for (size_t k = 0; k < samplers_.size(); ++k) {
    add_light(e, form_factor(k, p, n, receiver, samples, rng), scene_.lights[k].radiance);
  }
  return e;
}

}  // namespace penumbra
