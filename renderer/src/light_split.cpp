#include "penumbra/renderer/light_split.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "penumbra/renderer/scene_report.hpp"

namespace penumbra {

LightSplit split_lights(const Scene& scene, int exact_count) {
  LightSplit split;
  const std::vector<int> order = lights_by_power(scene);
  const int n = int(order.size());
  const int keep = exact_count < 0 ? std::min(n, kDefaultExactLights) : std::min(n, exact_count);
  double total = 0, exact = 0;
  for (int r = 0; r < n; ++r) {
    const double p = luminance(light_power(scene.lights[order[r]]));
    total += p;
    if (r < keep) {
      exact += p;
      split.exact.push_back(order[r]);
      split.exact_lights.push_back(scene.lights[order[r]]);
    } else {
      split.sampled.push_back(order[r]);
    }
  }
  split.exact_power_fraction = total > 0 ? exact / total : 1;
  return split;
}

SampledLights::SampledLights(const Scene& scene, const RayTracer& tracer, std::vector<int> lights, int samples)
    : scene_(scene), mc_(scene, tracer), lights_(std::move(lights)), samples_(std::max(1, samples)) {}

RgbEstimate SampledLights::irradiance(Vec3 p, Vec3 n, int receiver, Pcg32& rng) const {
  RgbEstimate e;
  for (int k : lights_) {
    add_light(e, mc_.form_factor(size_t(k), p, n, receiver, samples_, rng), scene_.lights[k].radiance);
  }
  return e;
}

}  // namespace penumbra
