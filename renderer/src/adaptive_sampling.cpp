#include "penumbra/renderer/adaptive_sampling.hpp"

#include <cmath>
#include <numbers>
#include <numeric>

namespace penumbra {

bool is_square(int n) {
  if (n < 1) return false;
  const int k = int(std::lround(std::sqrt(double(n))));
  return k * k == n;
}

void stratified_pixel_samples(int spp, Pcg32& rng, std::vector<PixelSample>& out) {
  const int side = int(std::lround(std::sqrt(double(spp))));
  const bool square = side * side == spp;
  // Latin-hypercube strata when spp is not a square: shuffle the y strata.
  std::vector<int> perm(spp);
  std::iota(perm.begin(), perm.end(), 0);
  if (!square)
    for (int i = spp - 1; i > 0; --i) std::swap(perm[i], perm[rng.next() % uint32_t(i + 1)]);
  out.resize(spp);
  const double w = 1.0 / spp;
  for (int s = 0; s < spp; ++s) {
    double jx, jy;
    if (square) {
      jx = ((s % side) + rng.uniform()) / side;
      jy = ((s / side) + rng.uniform()) / side;
    } else {
      jx = (s + rng.uniform()) / spp;
      jy = (perm[s] + rng.uniform()) / spp;
    }
    out[s] = {jx, jy, w};
  }
}

void SamplingStats::add(const SamplingStats& o) {
  pixels_smooth += o.pixels_smooth;
  pixels_edge += o.pixels_edge;
  pixels_curve += o.pixels_curve;
  pixels_split += o.pixels_split;
  samples += o.samples;
  spot_checks += o.spot_checks;
  spot_squared_difference += o.spot_squared_difference;
  stratified_variance += o.stratified_variance;
  sum_squared_luminance += o.sum_squared_luminance;
}

double SamplingStats::estimated_relmse() const {
  if (!(sum_squared_luminance > 0)) return 0;
  // Spot-checked pixels carry the finer rule's value; the others the estimated error.
  const double smooth_error = spot_checks ? double(pixels_smooth + pixels_split - spot_checks) *
                                                spot_squared_difference / double(spot_checks)
                                          : 0;
  return (stratified_variance + smooth_error) / sum_squared_luminance;
}

namespace {

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

bool spot_check(int x, int y) {  // every 64th pixel, by a fixed hash of its position
  uint64_t h = (uint64_t(uint32_t(y)) << 32) | uint32_t(x);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return (h & 63) == 0;
}

}  // namespace

PixelSampler::PixelSampler(int spp, int min_spp, const PixelClassification* classes)
    : spp_(std::max(1, spp)), min_spp_(std::max(1, min_spp)), curve_spp_(std::max(min_spp_, spp_ / 4)),
      classes_(classes) {
  const int k = int(std::lround(std::sqrt(double(min_spp_))));
  smooth_ = gauss_legendre_pixel(k);
  check_ = gauss_legendre_pixel(2 * k);
}

void PixelSampler::plan(int x, int y, Pcg32& rng, PixelPlan& out) const {
  out.cls = classes_ ? classes_->at(x, y) : PixelClass::edge;
  if (!classes_ || out.cls == PixelClass::edge || out.cls == PixelClass::curve) {
    out.stratified = true;
    stratified_pixel_samples(out.cls == PixelClass::curve ? curve_spp_ : spp_, rng, out.samples);
    out.primary = out.samples.size();
    return;
  }
  out.stratified = false;
  if (out.cls == PixelClass::split) {
    const std::vector<PixelLine>& line = classes_->lines[classes_->line_of[size_t(y) * classes_->width + x]];
    out.samples.clear();
    split_pixel(line, 0, out.samples);
    out.primary = out.samples.size();
    if (spot_check(x, y)) split_pixel(line, 1, out.samples);
    return;
  }
  out.samples = smooth_;
  out.primary = smooth_.size();
  if (spot_check(x, y)) out.samples.insert(out.samples.end(), check_.begin(), check_.end());
}

Rgb PixelSampler::resolve(const PixelPlan& plan, const std::vector<Rgb>& values, SamplingStats& stats) const {
  stats.samples += (long long)values.size();
  if (classes_) {
    if (plan.cls == PixelClass::smooth) ++stats.pixels_smooth;
    else if (plan.cls == PixelClass::edge) ++stats.pixels_edge;
    else if (plan.cls == PixelClass::curve) ++stats.pixels_curve;
    else ++stats.pixels_split;
  }
  Rgb value;
  if (plan.stratified) {
    // Equal weights, summed in sample order (the uniform render's arithmetic).
    Rgb sum;
    for (const Rgb& v : values) sum += v;
    value = (1.0 / double(values.size())) * sum;
    const size_t n = values.size();
    double pairs = 0;
    for (size_t s = 0; s + 1 < n; s += 2) {
      const double d = luminance(values[s]) - luminance(values[s + 1]);
      pairs += d * d;
    }
    stats.stratified_variance += pairs / (double(n) * double(n));
  } else {
    Rgb coarse;
    for (size_t s = 0; s < plan.primary; ++s) coarse += plan.samples[s].weight * values[s];
    value = coarse;
    if (values.size() > plan.primary) {
      Rgb fine;
      for (size_t s = plan.primary; s < values.size(); ++s) fine += plan.samples[s].weight * values[s];
      const double d = luminance(coarse) - luminance(fine);
      stats.spot_squared_difference += d * d;
      ++stats.spot_checks;
      value = fine;
    }
  }
  const double l = luminance(value);
  stats.sum_squared_luminance += l * l;
  return value;
}

}  // namespace penumbra
