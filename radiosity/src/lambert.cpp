#include "penumbra/radiosity/lambert.hpp"

#include <cmath>
#include <numbers>

namespace penumbra {
namespace {

// Σ Θᵢ n·ĉᵢ over a ring already above the horizon. Θ/|c| is evaluated as atan2(|c|, r·r')
// over |c|: accurate for tiny angles; a zero cross product (collinear with p, or a
// zero-length edge) contributes exactly zero.
double lambert_sum(Vec3 p, Vec3 n, const Vec3* ring, size_t m) {
  double sum = 0;
  for (size_t i = 0; i < m; ++i) {
    const Vec3 r0 = ring[i] - p, r1 = ring[(i + 1) % m] - p;
    const Vec3 c = cross(r0, r1);
    const double cl = length(c);
    if (cl == 0) continue;
    sum += std::atan2(cl, dot(r0, r1)) * dot(n, c) / cl;
  }
  return sum;
}

}  // namespace

double form_factor(Vec3 p, Vec3 n, const std::vector<Vec3>& ring) {
  if (ring.size() < 3) return 0;
  // Clip to the horizon (Sutherland–Hodgman). For a non-convex ring the result may contain
  // bridges along the horizon line; a bridge is traversed once each way and its two
  // contributions cancel exactly in this boundary sum.
  bool all_above = true, any_above = false;
  for (const Vec3& v : ring) {
    const double h = dot(n, v - p);
    all_above &= h >= 0;
    any_above |= h > 0;
  }
  if (!any_above) return 0;
  if (all_above) return -lambert_sum(p, n, ring.data(), ring.size()) / (2 * std::numbers::pi);
  std::vector<Vec3> clipped;
  const size_t m = ring.size();
  for (size_t i = 0; i < m; ++i) {
    const Vec3 a = ring[i], b = ring[(i + 1) % m];
    const double ha = dot(n, a - p), hb = dot(n, b - p);
    if (ha >= 0) clipped.push_back(a);
    if ((ha >= 0) != (hb >= 0)) clipped.push_back(a + (ha / (ha - hb)) * (b - a));
  }
  return -lambert_sum(p, n, clipped.data(), clipped.size()) / (2 * std::numbers::pi);
}

double form_factor(Vec3 p, Vec3 n, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 tri[3] = {a, b, c};
  const double h[3] = {dot(n, a - p), dot(n, b - p), dot(n, c - p)};
  if (h[0] <= 0 && h[1] <= 0 && h[2] <= 0) return 0;
  if (h[0] >= 0 && h[1] >= 0 && h[2] >= 0) return -lambert_sum(p, n, tri, 3) / (2 * std::numbers::pi);
  Vec3 clipped[4];  // a triangle cut by a plane keeps at most four vertices
  size_t m = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (h[i] >= 0) clipped[m++] = tri[i];
    if ((h[i] >= 0) != (h[j] >= 0)) clipped[m++] = tri[i] + (h[i] / (h[i] - h[j])) * (tri[j] - tri[i]);
  }
  return -lambert_sum(p, n, clipped, m) / (2 * std::numbers::pi);
}

double form_factor(Vec3 p, Vec3 n, const std::vector<std::vector<Vec3>>& rings) {
  double f = 0;
  for (const auto& ring : rings) f += form_factor(p, n, ring);
  return f;
}

double corner_rectangle_form_factor(double a, double b, double c) {
  const double A = a / c, B = b / c;
  const double sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * std::numbers::pi);
}

}  // namespace penumbra
