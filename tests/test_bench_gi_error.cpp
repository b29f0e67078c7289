// The noise-corrected error of bench_gi --compare (tools/bench_gi_error.hpp) on synthetic
// images with a known truth t, a render a = t·(1 + x) with known relative errors x, and two
// reference halves t + noise: the corrected numbers must find x's RMS, mean and mean |x|
// under noise ten times larger than the error, within their stated standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "../tools/bench_gi_error.hpp"

using namespace penumbra;

namespace {

constexpr int kSide = 200;  // 40,000 pixels

void set_grey(Image& img, size_t i, double v) { img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = float(v); }

struct Case {
  Image a{kSide, kSide}, r1{kSide, kSide}, r2{kSide, kSide};
  double rms = 0, mean = 0, mean_abs = 0;  // of x = (a − t)/a, the known answer
};

// Truth varying over the image, render errors x Gaussian (mean `bias`, sd `spread`) in
// relative terms, reference halves with relative noise `noise`: Gaussian, or (heavy) a
// skewed gamma of shape 2 — a few bright samples, as path tracing gives.
Case make_case(unsigned seed, double bias, double spread, double noise, bool heavy) {
  Case c;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  std::gamma_distribution<double> gamma(2.0, 0.5);  // mean 1, sd 1/√2
  double sum2 = 0, sum = 0, sum_abs = 0;
  const size_t n = size_t(kSide) * kSide;
  for (size_t i = 0; i < n; ++i) {
    const double t = 0.05 + 0.9 * double(i % kSide) / kSide;
    // a = t·(1 + y) has (a − t)/a = y/(1 + y); the known answer is that x.
    const double y = bias + spread * gauss(rng), a = t * (1 + y), x = (a - t) / a;
    sum2 += x * x;
    sum += x;
    sum_abs += std::fabs(x);
    auto sample = [&] {
      return heavy ? t * (1 + noise * std::sqrt(2.0) * (gamma(rng) - 1)) : t * (1 + noise * gauss(rng));
    };
    set_grey(c.a, i, a);
    set_grey(c.r1, i, sample());
    set_grey(c.r2, i, sample());
  }
  c.rms = std::sqrt(sum2 / n);
  c.mean = sum / n;
  c.mean_abs = sum_abs / n;
  return c;
}

const std::vector<char> kAll(size_t(kSide) * kSide, 1);

}  // namespace

// Errors of 0.3% RMS under reference noise of 3% per half: the raw RMS is ~7× the answer.
TEST(BenchGiError, FindsTheErrorUnderTenfoldNoise) {
  for (bool heavy : {false, true}) {
    const Case c = make_case(heavy ? 7 : 3, 0.001, 0.003, 0.03, heavy);
    const NoiseCorrectedError e = noise_corrected_error(c.a, c.r1, c.r2, kAll);
    EXPECT_EQ(e.pixels, kSide * kSide);
    EXPECT_GT(e.raw_relative_rms, 5 * c.rms) << heavy;
    EXPECT_NEAR(e.relative_mse, c.rms * c.rms, 3 * e.relative_mse_se) << heavy;
    EXPECT_NEAR(e.relative_rms, c.rms, 3 * e.relative_rms_se) << heavy;
    EXPECT_LT(e.relative_rms_se, 0.5 * c.rms) << heavy;  // resolved, not only consistent
    EXPECT_NEAR(e.bias, c.mean, 3 * e.bias_se) << heavy;
    EXPECT_NEAR(e.reference_noise, 0.03 / std::sqrt(2.0), 0.002) << heavy;
    // The errors are Gaussian here, so the model's mean |x| is the answer.
    EXPECT_NEAR(e.mean_relative_gaussian, c.mean_abs, 3 * e.mean_relative_gaussian_se) << heavy;
    EXPECT_LE(c.mean_abs, c.rms);  // the bound the README relies on
  }
}

// The standard errors are honest: over 40 independent references the corrected MSE lands
// within 2 standard errors of the answer in at least 85% (95% expected, more as the
// estimate over-states), and within 3 in all but one.
TEST(BenchGiError, StandardErrorsCover) {
  int within2 = 0, within3 = 0, bias_within2 = 0;
  const int runs = 40;
  for (int k = 0; k < runs; ++k) {
    const Case c = make_case(100 + k, 0, 0.004, 0.04, k % 2 == 1);
    const NoiseCorrectedError e = noise_corrected_error(c.a, c.r1, c.r2, kAll);
    const double z = std::fabs(e.relative_mse - c.rms * c.rms) / e.relative_mse_se;
    within2 += z <= 2;
    within3 += z <= 3;
    bias_within2 += std::fabs(e.bias - c.mean) <= 2 * e.bias_se;
  }
  EXPECT_GE(within2, int(0.85 * runs));
  EXPECT_GE(within3, runs - 1);
  EXPECT_GE(bias_within2, int(0.85 * runs));
}

// A render equal to the truth: the corrected MSE is zero within its error, and the reference
// against itself (both halves the same image) leaves exactly the raw error.
TEST(BenchGiError, ExactRenderAndDegenerateHalves) {
  const Case c = make_case(11, 0, 0, 0.05, false);
  const NoiseCorrectedError e = noise_corrected_error(c.a, c.r1, c.r2, kAll);
  EXPECT_DOUBLE_EQ(c.rms, 0);
  EXPECT_NEAR(e.relative_mse, 0, 3 * e.relative_mse_se);
  EXPECT_GT(e.raw_relative_rms, 0.03);
  const NoiseCorrectedError same = noise_corrected_error(c.a, c.r1, c.r1, kAll);
  EXPECT_DOUBLE_EQ(same.reference_noise, 0);
  EXPECT_NEAR(same.relative_mse, same.raw_relative_rms * same.raw_relative_rms, 1e-12);
  // No pixels: all zeros, no NaN.
  const NoiseCorrectedError none = noise_corrected_error(c.a, c.r1, c.r2, std::vector<char>(kAll.size(), 0));
  EXPECT_EQ(none.pixels, 0);
  EXPECT_EQ(none.relative_rms, 0);
}
