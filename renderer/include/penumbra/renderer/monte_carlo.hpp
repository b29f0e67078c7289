// Monte Carlo direct irradiance: stratified samples on each light σ, Embree shadow rays.
// The estimator a user would otherwise pick, and an independent check of the exact oracle.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>
#include "penumbra/renderer/light_sampler.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// A small, fast, seedable generator (PCG32, O'Neill 2014).
class Pcg32 {
 public:
  explicit Pcg32(uint64_t seed, uint64_t stream = 0x853c49e6748fea9bULL)
      : state_(0), inc_((stream << 1u) | 1u) { next(); state_ += seed; next(); }
  uint32_t next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t x = uint32_t(((old >> 18u) ^ old) >> 27u), r = uint32_t(old >> 59u);
    return (x >> r) | (x << ((-r) & 31));
  }
  double uniform() { return (next() >> 8) * 0x1.0p-24; }  // [0, 1)
 private:
  uint64_t state_, inc_;
};

/// A Monte Carlo estimate with its standard error (from the sample variance, which for
/// stratified samples overstates the true error: a conservative sigma).
struct Estimate {
  double value = 0;
  double sigma = 0;
  long long rays = 0;   ///< shadow rays traced (samples below the horizon need none)
};

struct RgbEstimate {
  Rgb value, sigma;
  long long rays = 0;
};

/// Adds one light's irradiance π·F·L to `e` (its σ in quadrature with the others').
inline void add_light(RgbEstimate& e, const Estimate& f, Rgb L) {
  e.value += (std::numbers::pi * f.value) * L;
  const double s = std::numbers::pi * f.sigma;
  e.sigma = {std::hypot(e.sigma.r, s * L.r), std::hypot(e.sigma.g, s * L.g), std::hypot(e.sigma.b, s * L.b)};
  e.rays += f.rays;
}

class MonteCarloDirect {
 public:
  MonteCarloDirect(const Scene& scene, const RayTracer& tracer);

  /// Form factor from p (normal n) to light k with `samples` stratified samples.
  Estimate form_factor(size_t k, Vec3 p, Vec3 n, int receiver, int samples, Pcg32& rng) const;
  /// Irradiance summed over the lights.
  RgbEstimate irradiance(Vec3 p, Vec3 n, int receiver, int samples, Pcg32& rng) const;

 private:
  const Scene& scene_;
  const RayTracer& tracer_;
  std::vector<LightSampler> samplers_;
  double offset_;              ///< shadow-ray origins move this far off the receiver
};

}  // namespace penumbra
