// Quadrature rules on a pixel's footprint, the unit square [0, 1]² of image coordinates
// relative to the pixel's corner. Weights sum to 1 (the box filter's mean).
//
// - gauss_legendre_pixel(k): the k × k Gauss–Legendre product rule, exact for polynomials of
//   degree 2k − 1 in each coordinate — the rule of a pixel whose value is smooth.
// - split_pixel(lines): a pixel cut by a few straight lines (the projected edges and curves
//   inside it, across which the value jumps or kinks, each extended across the pixel) into
//   convex cells, each smooth: every cell is fan-triangulated and every triangle integrated
//   by the 6-point degree-4 rule with positive weights (Dunavant 1985), its weight the
//   triangle's area. The box filter's integral is then Σ_cells area × mean over the cell, in
//   closed form up to each cell's smooth quadrature error, instead of stratified samples
//   whose error at a jump falls as N^-3/4.
#pragma once
#include <cstdint>
#include <vector>

namespace penumbra {

/// A sample position inside a pixel, [0, 1)², its quadrature weight, and which cell of a
/// split pixel it lies in (0 elsewhere).
struct PixelSample {
  double x = 0.5, y = 0.5, weight = 1;
  uint8_t part = 0;
};

/// The k nodes and weights of the Gauss–Legendre rule on [0, 1] (k ≥ 1).
void gauss_legendre_01(int k, std::vector<double>& nodes, std::vector<double>& weights);

/// The k × k product rule on the pixel square.
std::vector<PixelSample> gauss_legendre_pixel(int k);

/// A line a·x + b·y = c in pixel-local coordinates.
struct PixelLine {
  double a = 1, b = 0, c = 0.5;
};

/// The cells of the pixel square cut by every line (at most 2^lines, fewer than 256), each
/// fan-triangulated, each triangle by the 6-point degree-4 rule; `subdivisions` times every
/// triangle is first split into four at its edge midpoints (a finer rule for spot checks).
/// Cells smaller than 1e-12 of the pixel are dropped (their weight is below any image's
/// precision). Appends to out.
void split_pixel(const std::vector<PixelLine>& lines, int subdivisions, std::vector<PixelSample>& out);

}  // namespace penumbra
