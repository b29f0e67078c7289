// The error of a render against a noisy path-traced reference, with the reference's own noise
// removed (radiosity/README.md, "Error against a noisy reference").
//
// The reference comes as two independent halves r1, r2 (different seeds, same paths per
// pixel) and is r = (r1 + r2)/2. The path tracer seeds every pixel apart, so the reference's
// noise is independent from pixel to pixel and independent of the render a. Per pixel, with t
// the true value and σ² = Var(r):
//   E[(a − r)²] = (a − t)² + σ²,   E[(r1 − r2)²/4] = σ²,
// so e = ((a − r)² − (r1 − r2)²/4) / a² is an unbiased estimate of ((a − t)/a)². Dividing by
// the render a (not by the noisy r) keeps it unbiased: a does not depend on the reference. The
// mean of e over the pixels is the corrected relative MSE. Its standard error is the spread
// of e over the pixels / √n: the e are independent (the render is fixed, the reference's
// pixels are independent), and their spread holds each one's noise plus the variation of
// the true error from pixel to pixel, so this over-states the error of the mean a little,
// for any noise distribution (path-traced noise has heavy tails: no Gaussian formula). The
// bias's standard error is √(Σ v/a²)/n, v = (r1 − r2)²/4 (E v = σ² for any distribution).
// The mean relative error E|a − t|/a is not identified pixel by pixel
// (the noise is larger than the error), so two numbers stand for it: the bound
// mean |x| ≤ √(mean x²) (Cauchy–Schwarz, for any distribution of the errors), and the value
// for errors x = (a − t)/a Gaussian over the pixels with mean b and variance s² = MSE − b²:
//   E|x| = s√(2/π)·exp(−b²/2s²) + b·erf(b/(s√2)).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "penumbra/renderer/image_io.hpp"

namespace penumbra {

inline double pixel_luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

struct NoiseCorrectedError {
  long pixels = 0;
  double raw_relative_rms = 0;       // √mean((a − r)/a)², the reference's noise included
  double raw_mean_relative = 0;      // mean |a − r|/a, the noise included
  double reference_noise = 0;        // √mean(v/a²): the reference's per-pixel relative noise
  double relative_mse = 0, relative_mse_se = 0;  // mean e and its standard error
  double relative_rms = 0, relative_rms_se = 0;  // √max(MSE, 0), its standard error (first order)
  double bias = 0, bias_se = 0;                  // mean (a − r)/a: the mean relative error, signed
  double total_bias = 0, total_bias_se = 0;      // Σ(a − r)/Σr (the bench's bias column), se √(Σv)/Σr
  double mean_relative_gaussian = 0, mean_relative_gaussian_se = 0;  // the Gaussian-model E|x|
};

// Folded-normal mean of N(b, s²).
inline double folded_normal_mean(double b, double s) {
  if (s <= 0) return std::fabs(b);
  return s * std::sqrt(2 / M_PI) * std::exp(-b * b / (2 * s * s)) + b * std::erf(b / (s * std::sqrt(2.0)));
}

// Over the pixels where mask is set and the render's luminance is positive.
inline NoiseCorrectedError noise_corrected_error(const Image& a, const Image& r1, const Image& r2,
                                                 const std::vector<char>& mask) {
  NoiseCorrectedError out;
  double sum_e = 0, sum_e2 = 0, sum_x = 0, sum_v = 0, raw_se = 0, raw_abs = 0, sum_d = 0, sum_r = 0, sum_v_abs = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const double la = pixel_luminance(&a.rgb[3 * i]);
    if (!(la > 0)) continue;
    const double l1 = pixel_luminance(&r1.rgb[3 * i]), l2 = pixel_luminance(&r2.rgb[3 * i]);
    const double r = 0.5 * (l1 + l2), v = 0.25 * (l1 - l2) * (l1 - l2), d = la - r, a2 = la * la;
    const double e = (d * d - v) / a2;
    sum_e += e;
    sum_e2 += e * e;
    sum_x += d / la;
    sum_v += v / a2;
    raw_se += d * d / a2;
    raw_abs += std::fabs(d) / la;
    sum_d += d;
    sum_r += r;
    sum_v_abs += v;
    ++out.pixels;
  }
  if (out.pixels == 0) return out;
  const double n = double(out.pixels);
  out.raw_relative_rms = std::sqrt(raw_se / n);
  out.raw_mean_relative = raw_abs / n;
  out.reference_noise = std::sqrt(sum_v / n);
  out.relative_mse = sum_e / n;
  out.relative_mse_se = n > 1 ? std::sqrt(std::max(sum_e2 - sum_e * sum_e / n, 0.0) / (n - 1) / n) : 0;
  out.relative_rms = std::sqrt(std::max(out.relative_mse, 0.0));
  // First order: d√m = dm / (2√m); at m ≈ 0 the interval is [0, √(m + 2·se)] instead.
  out.relative_rms_se = out.relative_rms > 0 ? out.relative_mse_se / (2 * out.relative_rms)
                                             : std::sqrt(2 * out.relative_mse_se);
  out.bias = sum_x / n;
  out.bias_se = std::sqrt(sum_v) / n;
  if (sum_r > 0) {
    out.total_bias = sum_d / sum_r;
    out.total_bias_se = std::sqrt(sum_v_abs) / sum_r;
  }
  auto gaussian = [&](double mse) {
    return folded_normal_mean(out.bias, std::sqrt(std::max(mse - out.bias * out.bias, 0.0)));
  };
  out.mean_relative_gaussian = gaussian(out.relative_mse);
  out.mean_relative_gaussian_se =
      0.5 * std::fabs(gaussian(out.relative_mse + out.relative_mse_se) - gaussian(out.relative_mse - out.relative_mse_se));
  return out;
}

}  // namespace penumbra
