// Lambert's closed form (radiosity/lambert.hpp) against independent answers: the analytic
// form factor of a parallel rectangle, numerical quadrature of the defining integral
// F = 1/π ∫ cos θ_p cos θ_s / r² dA, and invariances (scale, translation, holes).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "penumbra/radiosity/lambert.hpp"

using namespace penumbra;

namespace {

using Ring = std::vector<Vec3>;

// F by quadrature over a planar polygon (fan-triangulated from vertex 0, CCW about the
// emitter normal ns): each triangle is split 4^levels times and integrated with the
// 7-point degree-5 Radon rule. The integrand is clamped to the receiver's horizon, so a
// polygon crossing it is handled (with a kink, so only ~h² convergence there).
double quadrature_form_factor(Vec3 p, Vec3 n, const Ring& poly, int levels) {
  const Vec3 ns = normalize(cross(poly[1] - poly[0], poly[2] - poly[0]));
  auto f = [&](Vec3 x) {
    const Vec3 d = x - p;
    const double r2 = dot(d, d);
    const double cp = dot(n, d), cs = -dot(ns, d);
    if (cp <= 0 || cs <= 0) return 0.0;
    return cp * cs / (std::numbers::pi * r2 * r2);
  };
  // Radon's 7-point rule on the reference triangle (barycentric weights).
  const double a1 = 0.059715871789770, b1 = 0.470142064105115;
  const double a2 = 0.797426985353087, b2 = 0.101286507323456;
  const double w0 = 0.225, w1 = 0.132394152788506, w2 = 0.125939180544827;
  std::function<double(Vec3, Vec3, Vec3, int)> tri = [&](Vec3 a, Vec3 b, Vec3 c, int level) -> double {
    if (level > 0) {
      const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
      return tri(a, ab, ca, level - 1) + tri(ab, b, bc, level - 1) + tri(ca, bc, c, level - 1) +
             tri(ab, bc, ca, level - 1);
    }
    const double area = 0.5 * length(cross(b - a, c - a));
    auto at = [&](double u, double v, double w) { return f(u * a + v * b + w * c); };
    const double s = w0 * at(1.0 / 3, 1.0 / 3, 1.0 / 3) +
                     w1 * (at(a1, b1, b1) + at(b1, a1, b1) + at(b1, b1, a1)) +
                     w2 * (at(a2, b2, b2) + at(b2, a2, b2) + at(b2, b2, a2));
    return area * s;
  };
  double sum = 0;
  for (size_t i = 1; i + 1 < poly.size(); ++i) sum += tri(poly[0], poly[i], poly[i + 1], levels);
  return sum;
}

// A rectangle [x0,x1]×[z0,z1] at height h, facing down (CCW about -y).
Ring ceiling_rect(double x0, double x1, double z0, double z1, double h) {
  return {{x0, h, z0}, {x1, h, z0}, {x1, h, z1}, {x0, h, z1}};
}

// The ring reordered, if needed, to run counter-clockwise about the normal facing p
// (Newell's normal, so non-convex rings work too).
Ring facing(Vec3 p, Ring r) {
  Vec3 nn;
  for (size_t i = 0; i < r.size(); ++i) nn += cross(r[i], r[(i + 1) % r.size()]);
  if (dot(nn, p - r[0]) < 0) std::reverse(r.begin(), r.end());
  return r;
}

}  // namespace

TEST(Lambert, MatchesAnalyticParallelRectangleAtCorner) {
  // docs/maths.md, "Lambert": a × b rectangle at height c, the receiver normal through one corner.
  for (auto [a, b, c] : {std::tuple{1.0, 1.0, 1.0}, {2.0, 0.5, 0.3}, {0.01, 3.0, 2.0}, {5.0, 5.0, 0.01}}) {
    const double exact = corner_rectangle_form_factor(a, b, c);
    const double f = form_factor({0, 0, 0}, {0, 1, 0}, ceiling_rect(0, a, 0, b, c));
    EXPECT_NEAR(f, exact, 1e-14 + 1e-13 * exact) << a << " " << b << " " << c;
  }
}

TEST(Lambert, MatchesAnalyticParallelRectangleAnywhereUnderIt) {
  // A point under the rectangle: the sum of the four corner rectangles it splits into.
  const double x0 = -0.3, x1 = 0.9, z0 = -0.7, z1 = 0.4, h = 0.8;
  const double exact = corner_rectangle_form_factor(-x0, -z0, h) + corner_rectangle_form_factor(x1, -z0, h) +
                       corner_rectangle_form_factor(-x0, z1, h) + corner_rectangle_form_factor(x1, z1, h);
  EXPECT_NEAR(form_factor({0, 0, 0}, {0, 1, 0}, ceiling_rect(x0, x1, z0, z1, h)), exact, 1e-13);
}

TEST(Lambert, MatchesQuadratureForSkewTriangle) {
  // A triangle tilted against the receiver and off to the side, entirely above the horizon.
  const Vec3 p{0.1, 0.0, -0.2}, n = normalize(Vec3{0.2, 1.0, 0.1});
  Ring tri = {{0.5, 1.2, 0.3}, {-0.4, 0.9, 0.8}, {0.2, 1.6, -0.5}};
  if (dot(cross(tri[1] - tri[0], tri[2] - tri[0]), p - tri[0]) < 0) std::swap(tri[1], tri[2]);  // face p
  const double q = quadrature_form_factor(p, n, tri, 5);
  const double f = form_factor(p, n, tri);
  EXPECT_GT(f, 0.01);
  EXPECT_NEAR(f, q, 1e-10 * q);
}

TEST(Lambert, MatchesQuadratureForSkewQuad) {
  // A planar, non-rectangular convex quad, seen obliquely.
  const Vec3 p{0, 0, 0}, n{0, 1, 0};
  const Vec3 o{0.3, 0.7, 0.2}, u = normalize(Vec3{1, 0.3, 0.1}), v = normalize(cross(Vec3{0.2, -1, 0.3}, u));
  Ring quad = {o, o + 0.8 * u, o + 0.9 * u + 0.6 * v, o + 0.1 * u + 0.5 * v};
  if (dot(cross(quad[1] - quad[0], quad[2] - quad[0]), p - quad[0]) < 0) std::reverse(quad.begin(), quad.end());
  const double q = quadrature_form_factor(p, n, quad, 5);
  EXPECT_NEAR(form_factor(p, n, quad), q, 1e-10 * q);
}

TEST(Lambert, ClipsPolygonPartlyBelowTheHorizon) {
  // A vertical wall square crossing the receiver's tangent plane y = 0: only the upper half
  // sends light. Quadrature with the clamped integrand converges like h² at the kink, so the
  // tolerance is looser; the exact answer is also the form factor of the upper half alone.
  const Vec3 p{0, 0, 0}, n{0, 1, 0};
  const Ring wall = facing(p, {{-0.5, -0.5, 1}, {0.5, -0.5, 1}, {0.5, 0.5, 1}, {-0.5, 0.5, 1}});
  const Ring upper = facing(p, {{-0.5, 0, 1}, {0.5, 0, 1}, {0.5, 0.5, 1}, {-0.5, 0.5, 1}});
  const double f = form_factor(p, n, wall);
  EXPECT_NEAR(f, form_factor(p, n, upper), 1e-15);
  EXPECT_NEAR(f, quadrature_form_factor(p, n, wall, 7), 2e-5 * f);
  // Entirely below: nothing.
  const Ring below = facing(p, {{-0.5, -0.9, 1}, {0.5, -0.9, 1}, {0.5, -0.1, 1}, {-0.5, -0.1, 1}});
  EXPECT_EQ(form_factor(p, n, below), 0.0);
}

TEST(Lambert, NonConvexPolygonClippedByHorizonKeepsCancellingBridges) {
  // A U shape crossing the horizon twice: Sutherland–Hodgman leaves a bridge along the
  // clip line whose two traversals cancel. Compare with the sum of its convex parts.
  const Vec3 p{0, 0, 0}, n{0, 1, 0};
  // In the plane z = 1, facing p.
  const Ring u = facing(p, {{-0.6, -0.4, 1}, {0.6, -0.4, 1}, {0.6, 0.5, 1}, {0.3, 0.5, 1}, {0.3, -0.2, 1},
            {-0.3, -0.2, 1}, {-0.3, 0.5, 1}, {-0.6, 0.5, 1}});
  const Ring left = facing(p, {{-0.6, -0.4, 1}, {-0.3, -0.4, 1}, {-0.3, 0.5, 1}, {-0.6, 0.5, 1}});
  const Ring right = facing(p, {{0.3, -0.4, 1}, {0.6, -0.4, 1}, {0.6, 0.5, 1}, {0.3, 0.5, 1}});
  const Ring bottom = facing(p, {{-0.3, -0.4, 1}, {0.3, -0.4, 1}, {0.3, -0.2, 1}, {-0.3, -0.2, 1}});
  const double parts = form_factor(p, n, left) + form_factor(p, n, right) + form_factor(p, n, bottom);
  EXPECT_GT(parts, 0);
  EXPECT_NEAR(form_factor(p, n, u), parts, 1e-15);
}

TEST(Lambert, HoleIsSubtracted) {
  const Vec3 p{0.05, 0, -0.1}, n{0, 1, 0};
  const Ring outer = ceiling_rect(-1, 1, -1, 1, 1);
  Ring hole = ceiling_rect(-0.2, 0.3, -0.4, 0.1, 1);
  const double f_hole = form_factor(p, n, hole);
  std::reverse(hole.begin(), hole.end());  // holes run clockwise
  EXPECT_NEAR(form_factor(p, n, std::vector<Ring>{outer, hole}), form_factor(p, n, outer) - f_hole, 1e-15);
}

TEST(Lambert, ZeroLengthEdgesAndRepeatedVerticesContributeNothing) {
  const Vec3 p{0, 0, 0}, n{0, 1, 0};
  const Ring r = ceiling_rect(-0.5, 0.7, -0.2, 0.4, 0.9);
  Ring repeated = {r[0], r[0], r[1], r[2], r[2], r[2], r[3]};
  EXPECT_DOUBLE_EQ(form_factor(p, n, repeated), form_factor(p, n, r));
  EXPECT_EQ(form_factor(p, n, Ring{r[0], r[1]}), 0.0);
  EXPECT_EQ(form_factor(p, n, Ring{r[0], r[0], r[0]}), 0.0);
}

TEST(Lambert, InvariantUnderTinyAndHugeScales) {
  // F is dimensionless: scaling the whole configuration leaves it unchanged.
  const Vec3 p{0.1, 0, 0.2}, n = normalize(Vec3{0.1, 1, -0.2});
  // A planar quad: the plane through three points, the fourth placed on it.
  const Vec3 a{-0.3, 1.1, -0.2}, b{-0.1, 0.9, 0.6}, c{0.8, 1.3, 0.4};
  const Ring r = facing(p, {a, b, c, a + (c - b) * 0.9});
  const double f = form_factor(p, n, r);
  for (double s : {1e-9, 1e-6, 1e3, 1e6, 1e9}) {
    Ring rs;
    for (const Vec3& v : r) rs.push_back(s * v);
    EXPECT_NEAR(form_factor(s * p, n, rs), f, 1e-13 * f) << "scale " << s;
  }
}

TEST(Lambert, AccurateUnderLargeOffsets) {
  // Translating by 1e4 costs only the rounding of the coordinates (relative 1e-16 of 1e4 on
  // vectors of length ~1): the stated bound is 1e-10 relative.
  const Vec3 p{0.1, 0, 0.2}, n{0, 1, 0};
  const Ring r = ceiling_rect(-0.25, 0.25, -0.25, 0.25, 2.0);
  const double f = form_factor(p, n, r);
  const Vec3 t{1e4, 0, 1e4};
  Ring rt;
  for (const Vec3& v : r) rt.push_back(v + t);
  EXPECT_NEAR(form_factor(p + t, n, rt), f, 1e-10 * f);
}

TEST(Lambert, HemisphereCoveringPolygonGivesOne) {
  // A huge square just above the receiver fills its hemisphere: F → 1.
  const double f = form_factor({0, 0, 0}, {0, 1, 0}, ceiling_rect(-1e6, 1e6, -1e6, 1e6, 1e-3));
  EXPECT_NEAR(f, 1.0, 1e-8);
}
