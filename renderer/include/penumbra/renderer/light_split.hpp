// Many lights, modelled as the scene needs: the exact direct light costs one σ-aspect graph
// per light, so the most powerful lights are kept exact (through their graphs) and the
// rest are sampled by next-event estimation (stratified points on each σ, Embree shadow
// rays; monte_carlo.hpp), with the sampled part's standard error reported.
#pragma once
#include <vector>
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// Scenes with at most this many lights keep them all exact by default; above it the most
/// powerful this many are exact and the rest sampled (`--exact-lights` overrides).
constexpr int kDefaultExactLights = 64;

struct LightSplit {
  std::vector<int> exact;              ///< scene light indices, most powerful first
  std::vector<int> sampled;            ///< the others
  std::vector<AreaLight> exact_lights; ///< the exact ones, for their graphs
  double exact_power_fraction = 1;     ///< of the emitted power (luminance of π·A·L)
};

/// The split for `exact_count` exact lights (-1: the default rule above; clamped to the
/// light count).
LightSplit split_lights(const Scene& scene, int exact_count);

/// Direct irradiance from the sampled lights: `samples` stratified points on each.
class SampledLights {
 public:
  SampledLights(const Scene& scene, const RayTracer& tracer, std::vector<int> lights, int samples);
  bool empty() const { return lights_.empty(); }
  int samples() const { return samples_; }
  /// The estimate and its standard error (per channel).
  RgbEstimate irradiance(Vec3 p, Vec3 n, int receiver, Pcg32& rng) const;

 private:
  const Scene& scene_;
  MonteCarloDirect mc_;
  std::vector<int> lights_;
  int samples_;
};

}  // namespace penumbra
