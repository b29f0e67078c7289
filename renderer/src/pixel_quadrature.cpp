#include "penumbra/renderer/pixel_quadrature.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <utility>

namespace penumbra {

void gauss_legendre_01(int k, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.assign(k, 0);
  weights.assign(k, 0);
  // Newton's iteration on the Legendre polynomial P_k from the Chebyshev guesses; P_k and
  // its derivative by the three-term recurrence.
  const auto legendre = [k](double x) {
    double p0 = 1, p1 = x;
    for (int n = 2; n <= k; ++n) {
      const double p2 = ((2 * n - 1) * x * p1 - (n - 1) * p0) / n;
      p0 = p1;
      p1 = p2;
    }
    return std::pair{p1, k * (x * p1 - p0) / (x * x - 1)};
  };
  for (int i = 0; i < k; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (k + 0.5));
    for (int it = 0; it < 100; ++it) {
      const auto [p, dp] = legendre(x);
      const double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    // The derivative at the converged root, for the weight 2 / ((1 − x²) P'²).
    const double dp = legendre(x).second;
    nodes[i] = 0.5 * (1 - x);                          // ascending on [0, 1]
    weights[i] = 0.5 * 2 / ((1 - x * x) * dp * dp);
  }
}

std::vector<PixelSample> gauss_legendre_pixel(int k) {
  std::vector<double> u, w;
  gauss_legendre_01(k, u, w);
  std::vector<PixelSample> out;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) out.push_back({u[i], u[j], w[i] * w[j]});
  return out;
}

namespace {

struct Point2 {
  double x, y;
};

// Sutherland–Hodgman: the part of the convex polygon where side·(a·x + b·y − c) ≤ 0.
std::vector<Point2> clip(const std::vector<Point2>& poly, const PixelLine& l, double side) {
  std::vector<Point2> out;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Point2 p = poly[i], q = poly[(i + 1) % n];
    const double fp = side * (l.a * p.x + l.b * p.y - l.c), fq = side * (l.a * q.x + l.b * q.y - l.c);
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double t = fp / (fp - fq);
      out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
    }
  }
  return out;
}

// Dunavant's degree-4 rule: barycentric orbits (a, a, 1 − 2a) with their weights.
constexpr double kA1 = 0.445948490915965, kW1 = 0.223381589678011;
constexpr double kA2 = 0.091576213509771, kW2 = 0.109951743655322;

void triangle_rule(Point2 p, Point2 q, Point2 r, int subdivisions, uint8_t part, std::vector<PixelSample>& out) {
  if (subdivisions > 0) {
    const Point2 pq{0.5 * (p.x + q.x), 0.5 * (p.y + q.y)}, qr{0.5 * (q.x + r.x), 0.5 * (q.y + r.y)},
        rp{0.5 * (r.x + p.x), 0.5 * (r.y + p.y)};
    triangle_rule(p, pq, rp, subdivisions - 1, part, out);
    triangle_rule(pq, q, qr, subdivisions - 1, part, out);
    triangle_rule(rp, qr, r, subdivisions - 1, part, out);
    triangle_rule(pq, qr, rp, subdivisions - 1, part, out);
    return;
  }
  const double area = 0.5 * std::abs((q.x - p.x) * (r.y - p.y) - (r.x - p.x) * (q.y - p.y));
  if (!(area > 0)) return;
  for (const auto& [a, w] : {std::pair{kA1, kW1}, std::pair{kA2, kW2}}) {
    const double b = 1 - 2 * a;
    for (const std::array<double, 3>& l : {std::array{a, a, b}, std::array{a, b, a}, std::array{b, a, a}})
      out.push_back({l[0] * p.x + l[1] * q.x + l[2] * r.x, l[0] * p.y + l[1] * q.y + l[2] * r.y, area * w, part});
  }
}

double polygon_area(const std::vector<Point2>& poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Point2 p = poly[i], q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * std::abs(a);
}

}  // namespace

void split_pixel(const std::vector<PixelLine>& lines, int subdivisions, std::vector<PixelSample>& out) {
  std::vector<std::vector<Point2>> cells = {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, next;
  for (const PixelLine& line : lines) {
    next.clear();
    for (const std::vector<Point2>& cell : cells)
      for (double side : {1.0, -1.0}) {
        std::vector<Point2> part = clip(cell, line, side);
        if (part.size() >= 3 && polygon_area(part) >= 1e-12) next.push_back(std::move(part));
      }
    cells.swap(next);
  }
  for (size_t c = 0; c < cells.size(); ++c) {
    const std::vector<Point2>& poly = cells[c];
    for (size_t i = 1; i + 1 < poly.size(); ++i)
      triangle_rule(poly[0], poly[i], poly[i + 1], subdivisions, uint8_t(c), out);
  }
}

}  // namespace penumbra
