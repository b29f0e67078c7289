// EEE curves with a light edge (aspect/eee_caster.hpp): every polyline vertex lies on the
// ruled quadric ⟨g, e_b, e_c⟩ — the line through it that meets the lines of e_b and e_c
// also meets σ's edge g — and on its face; chords stay within the stated tolerance of the
// exact curve.
#include <gtest/gtest.h>

#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"

using namespace penumbra;

namespace {

void add_quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int group) {
  s.triangles.push_back({a, b, c});
  s.group.push_back(group);
  s.triangles.push_back({a, c, d});
  s.group.push_back(group);
}

// Plücker side product of the lines (p, p + d) and (q, q + e), scaled to be dimensionless.
double side(Vec3 p, Vec3 d, Vec3 q, Vec3 e) {
  const double s = dot(d, cross(q, q + e)) + dot(e, cross(p, p + d));
  return s / (length(d) * length(e) * std::max(1.0, length(p - q)));
}

struct Fixture {
  Polyhedra mesh;
  int light = -1, floor = -1;
};

// Two thin skew sheets (single triangles: their edges are borders, always tangent) under a
// square light: lines grazing an edge of each and σ's edges form EEE surfaces.
Fixture skew_sheets() {
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  s.triangles.push_back({Vec3{-0.6, 1.2, -0.1}, Vec3{0.6, 1.25, 0.05}, Vec3{0.0, 1.3, 0.5}});
  s.group.push_back(0);
  s.triangles.push_back({Vec3{-0.1, 0.8, -0.6}, Vec3{0.15, 0.75, 0.6}, Vec3{-0.5, 0.7, 0.1}});
  s.group.push_back(0);
  add_quad(s, {-0.3, 2, -0.3}, {0.3, 2, -0.3}, {0.3, 2, 0.3}, {-0.3, 2, 0.3}, 1);  // faces down
  Fixture f;
  f.mesh = build_polyhedra(s);
  for (int i = 0; i < int(f.mesh.faces.size()); ++i) {
    if (f.mesh.faces[i].group == 1) f.light = i;
    else if (f.mesh.faces[i].offset < 1e-9 && f.mesh.faces[i].normal.y > 0.99) f.floor = i;
  }
  return f;
}

}  // namespace

TEST(Eee, PolylineVerticesLieOnTheRuledQuadric) {
  const Fixture fx = skew_sheets();
  ASSERT_GE(fx.light, 0);
  const LightPolygon L = make_light_polygon(fx.mesh, fx.light);
  ASSERT_LT(L.normal.y, 0);
  CastStats st;
  const EeeParams params;
  const auto curves = cast_eee_surfaces(fx.mesh, L, params, &st);
  ASSERT_GT(st.surfaces[int(SurfaceKind::eee_light_edge)], 0) << "the fixture must have EEE surfaces";
  std::vector<std::pair<Vec3, Vec3>> light_edges;
  for (const auto& loop : L.loops)
    for (size_t i = 0; i < loop.size(); ++i) light_edges.push_back({loop[i], loop[(i + 1) % loop.size()]});
  int checked = 0;
  for (const Curve& c : curves) {
    ASSERT_EQ(c.kind, SurfaceKind::eee_light_edge);
    ASSERT_EQ(c.generator_count, 3);
    const auto [g0, g1] = light_edges[c.generators[0].id];
    const Edge& B = fx.mesh.edges[c.generators[1].id];
    const Edge& C = fx.mesh.edges[c.generators[2].id];
    const Vec3 b0 = fx.mesh.vertices[B.v0], b1 = fx.mesh.vertices[B.v1];
    const Vec3 c0 = fx.mesh.vertices[C.v0], c1 = fx.mesh.vertices[C.v1];
    const Face& face = fx.mesh.faces[c.face];
    for (const Vec3 q : {c.a, c.b}) {
      EXPECT_NEAR(dot(face.normal, q), face.offset, 1e-9);
      // The unique line through q meeting the lines of e_b and e_c (MATH.md) must meet g's line.
      const Vec3 d = cross(cross(b0 - q, b1 - b0), cross(c0 - q, c1 - c0));
      ASSERT_GT(length(d), 0);
      EXPECT_NEAR(side(q, d, g0, g1 - g0), 0.0, 1e-9) << "curve vertex off the quadric";
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(Eee, ChordsStayWithinTheStatedToleranceOfTheCurve) {
  // A coarse casting (8 samples, chord tolerance 1e-3 × diagonal, so it must refine) against
  // a reference 100× finer in sampling and 1e6× in tolerance, whose vertices lie on the
  // exact curve: every reference vertex is within the coarse tolerance of the coarse
  // polyline (plus the reference's own tolerance).
  const Fixture fx = skew_sheets();
  const LightPolygon L = make_light_polygon(fx.mesh, fx.light);
  EeeParams coarse{8, 1e-3};
  EeeParams fine{800, 1e-9};
  const auto a = cast_eee_surfaces(fx.mesh, L, coarse);
  const auto b = cast_eee_surfaces(fx.mesh, L, fine);
  ASSERT_GT(b.size(), a.size());
  const double tol = (coarse.chord_tolerance + fine.chord_tolerance) * fx.mesh.diagonal() + 1e-12;
  auto distance_to = [](Vec3 p, Vec3 s0, Vec3 s1) {
    const Vec3 d = s1 - s0;
    const double t = std::clamp(dot(p - s0, d) / std::max(dot(d, d), 1e-300), 0.0, 1.0);
    return length(p - (s0 + t * d));
  };
  double worst = 0;
  for (const Curve& f : b) {
    double best = INFINITY;
    for (const Curve& c : a)
      if (c.face == f.face && c.generators == f.generators) best = std::min(best, distance_to(f.a, c.a, c.b));
    ASSERT_TRUE(std::isfinite(best)) << "a fine piece with no coarse counterpart";
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, tol);
  std::printf("  chord tolerance %.1e x diagonal: %zu coarse pieces, %zu fine; worst deviation %.2e (bound %.2e)\n",
              coarse.chord_tolerance, a.size(), b.size(), worst, tol);
}
