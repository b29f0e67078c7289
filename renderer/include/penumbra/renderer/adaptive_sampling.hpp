// Where a render puts its camera samples, and how a pixel's samples become its value.
//
// Uniform: every pixel gets `spp` stratified samples (a jittered √spp × √spp grid, or
// Latin-hypercube strata when spp is not a square), equal weights.
//
// Adaptive (PixelClassification decides per pixel, pixel_classifier.hpp):
//  - smooth pixels: the k × k Gauss–Legendre product rule, min_spp = k² points at fixed
//    positions with their weights. Inside a smooth footprint the shaded value is a smooth
//    function of the image position (the irradiance is analytic inside a region of the
//    σ-aspect graph, the face's plane maps projectively onto the image), and the k-point
//    rule integrates polynomials of degree 2k − 1 in each coordinate exactly: k = 1 (the
//    pixel centre) is exact for linear variation, k = 2 (4 samples, the default) for bicubic,
//    with an error of order h⁴·∂⁴f for a footprint of size h.
//  - edge pixels (a jump of the value inside): `spp` stratified samples, exactly the
//    uniform render's. The error of N stratified samples of a jump falls as N^-3/4.
//  - curve pixels (a D1/D2 curve inside: the value is continuous, a derivative is not):
//    max(min_spp, spp / 4) stratified samples (a coarser stratification). Across a kink the stratified error falls as N^-5/4, so a quarter of the edge
//    count leaves these pixels' share of the error far below the edges' (floor_box_bar
//    at 64 spp: curve pixels 3.6e-8 of the relMSE, edge pixels 4.4e-5).
//  - split pixels (one straight edge or curve crosses, each side smooth): split_pixel's
//    rule, 6 points per triangle of each side's fan (18–24 points), its error that of a
//    smooth integrand on each side.
//  - every 64th smooth or split pixel (a fixed hash of its index) is a spot check: it also gets the
//    2k × 2k rule (split pixels: every triangle split in four), keeps that value, and the
//    squared difference of the two rules estimates the quadrature error of these pixels.
//
// Error estimate (SamplingStats::estimated_relmse), in the measure the benchmark reports,
// relMSE = Σ_pixels (L − L_ref)² / Σ_pixels L_ref² over the luminance L: stratified pixels
// add their variance, estimated from the differences of consecutive strata taken as pairs
// (Σ_pairs (L_a − L_b)² / N², conservative: it counts pairs of strata as one); smooth and
// split pixels add the spot checks' mean squared difference per pixel.
#pragma once
#include <vector>
#include "penumbra/aspect/vec3.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/pixel_classifier.hpp"
#include "penumbra/renderer/pixel_quadrature.hpp"

namespace penumbra {

/// The uniform render's stratified positions for `spp` samples (draws from rng in the
/// order the renderer always has: the Latin-hypercube shuffle, then two numbers per sample).
void stratified_pixel_samples(int spp, Pcg32& rng, std::vector<PixelSample>& out);

struct SamplingStats {
  long long pixels_smooth = 0, pixels_edge = 0, pixels_curve = 0, pixels_split = 0;
  long long samples = 0;            ///< camera samples spent (spot checks included)
  long long spot_checks = 0;
  double spot_squared_difference = 0;   ///< Σ over spot checks of (L_k − L_2k)²
  double stratified_variance = 0;       ///< Σ over stratified pixels of the variance estimate
  double sum_squared_luminance = 0;     ///< Σ over pixels of L²
  bool adaptive = false;
  double seconds_classify = 0;
  long long classify_rays = 0;

  void add(const SamplingStats& o);
  /// The estimated relMSE of the image against its converged integral (see above).
  double estimated_relmse() const;
};

/// A pixel's samples: positions and weights; `primary` of them form the value unless the
/// rest (a spot check) are present, which then form it.
struct PixelPlan {
  PixelClass cls = PixelClass::edge;
  bool stratified = true;
  size_t primary = 0;
  std::vector<PixelSample> samples;
};

class PixelSampler {
 public:
  /// classes null: uniform. min_spp must be a square k² (checked by the caller).
  PixelSampler(int spp, int min_spp, const PixelClassification* classes);

  bool adaptive() const { return classes_ != nullptr; }
  /// The samples of pixel (x, y); rng is the pixel's camera-jitter stream.
  void plan(int x, int y, Pcg32& rng, PixelPlan& out) const;
  /// The pixel value from one value per sample of `plan`; counts into stats.
  Rgb resolve(const PixelPlan& plan, const std::vector<Rgb>& values, SamplingStats& stats) const;

 private:
  int spp_, min_spp_, curve_spp_;
  const PixelClassification* classes_;
  std::vector<PixelSample> smooth_, check_;
};

/// Whether n is a perfect square k² (k ≥ 1).
bool is_square(int n);

}  // namespace penumbra
