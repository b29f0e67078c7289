// EEE curves with a light edge (aspect/eee_caster.hpp): every polyline vertex lies on the
// ruled quadric ⟨g, e_b, e_c⟩ — the line through it that meets the lines of e_b and e_c
// also meets σ's edge g — and on its face; chords stay within the stated tolerance of the
// exact curve.
#include <gtest/gtest.h>

#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/renderer/random_crowd.hpp"

#include <array>
#include <cmath>
#include <set>

using namespace penumbra;

namespace {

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
      // The unique line through q meeting the lines of e_b and e_c (docs/maths.md, "EEE surfaces") must meet g's line.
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

TEST(Eee, NarrowRunsBetweenUniformSamplesAreFound) {
  // A tiny sheet (edges ~0.01) beside a large one under a 0.6 × 0.6 light: the critical
  // lines through σ's edge g meeting an edge of each sheet exist only over a stretch of t
  // narrower than the 1/48 between uniform samples, some of them holding no uniform sample
  // at all. Oracle: a dense scan of t (200,000 values) for every σ edge and pair of edges
  // from the two sheets — a line meeting both segments beyond σ lands on the floor (the
  // sheets are the triple's own faces, so nothing else can block it). Every triple the scan
  // finds must be cast, including those whose stretch misses every uniform sample (the
  // fixture must contain some).
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  s.triangles.push_back({Vec3{-0.6, 1.2, -0.1}, Vec3{0.6, 1.25, 0.05}, Vec3{0.0, 1.3, 0.5}});
  s.group.push_back(0);
  s.triangles.push_back({Vec3{0.031, 0.8, 0.017}, Vec3{0.043, 0.79, 0.022}, Vec3{0.036, 0.805, 0.03}});
  s.group.push_back(0);
  add_quad(s, {-0.3, 2, -0.3}, {0.3, 2, -0.3}, {0.3, 2, 0.3}, {-0.3, 2, 0.3}, 1);
  const Polyhedra mesh = build_polyhedra(s);
  int light = -1;
  for (int i = 0; i < int(mesh.faces.size()); ++i)
    if (mesh.faces[i].group == 1) light = i;
  ASSERT_GE(light, 0);
  const LightPolygon L = make_light_polygon(mesh, light);
  // The sheets' edges, by sheet (the faces with 3 vertices at height > 0.5).
  std::vector<std::vector<int>> sheet_edges;
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    if (f == light || mesh.vertices[mesh.faces[f].loops[0][0]].y < 0.5) continue;
    sheet_edges.emplace_back();
    for (int e = 0; e < int(mesh.edges.size()); ++e)
      for (int g : mesh.edges[e].faces)
        if (g == f) sheet_edges.back().push_back(e);
  }
  ASSERT_EQ(sheet_edges.size(), 2u);
  std::vector<std::pair<Vec3, Vec3>> light_edges;
  for (const auto& loop : L.loops)
    for (size_t i = 0; i < loop.size(); ++i) light_edges.push_back({loop[i], loop[(i + 1) % loop.size()]});

  std::set<std::array<int, 3>> expected;
  int narrow_between_samples = 0;
  const int n = 200000;
  for (int g = 0; g < int(light_edges.size()); ++g)
    for (int b : sheet_edges[0])
      for (int c : sheet_edges[1]) {
        const auto [g0, g1] = light_edges[g];
        const Vec3 b0 = mesh.vertices[mesh.edges[b].v0], b1 = mesh.vertices[mesh.edges[b].v1];
        const Vec3 c0 = mesh.vertices[mesh.edges[c].v0], c1 = mesh.vertices[mesh.edges[c].v1];
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i <= n; ++i) {
          const double t = double(i) / n;
          const Vec3 x = g0 + t * (g1 - g0);
          Vec3 d = cross(cross(b0 - x, b1 - b0), cross(c0 - x, c1 - c0));
          if (dot(L.normal, d) < 0) d = -d;
          if (!(dot(L.normal, d) > 1e-12 * length(d))) continue;
          bool ok = true;
          for (auto [e0, e1] : {std::pair{b0, b1}, std::pair{c0, c1}}) {  // meets the segment beyond σ
            const Vec3 e = e1 - e0, w = x - e0;
            const double A = dot(d, d), B = dot(d, e), C = dot(e, e), D = dot(d, w), E = dot(e, w);
            const double den = A * C - B * B;
            const double sd = (B * E - C * D) / den, u = (A * E - B * D) / den;
            ok &= den != 0 && u > 0 && u < 1 && sd > 0;
          }
          if (!ok) continue;
          lo = std::min(lo, t);
          hi = std::max(hi, t);
        }
        if (lo > hi) continue;
        expected.insert({g, std::min(b, c), std::max(b, c)});
        if (std::floor(hi * 48) == std::floor(lo * 48) && std::floor(lo * 48) != lo * 48) ++narrow_between_samples;
      }
  ASSERT_GE(expected.size(), 4u);
  ASSERT_GE(narrow_between_samples, 1) << "the fixture must have runs between two uniform samples";

  CastStats st;
  const auto curves = cast_eee_surfaces(mesh, L, EeeParams{}, &st);
  std::set<std::array<int, 3>> cast;
  for (const Curve& c : curves)
    if (c.kind == SurfaceKind::eee_light_edge)
      cast.insert({c.generators[0].id, std::min(c.generators[1].id, c.generators[2].id),
                   std::max(c.generators[1].id, c.generators[2].id)});
  for (const auto& t : expected)
    EXPECT_TRUE(cast.count(t)) << "EEE ⟨σ edge " << t[0] << ", E" << t[1] << ", E" << t[2] << "⟩ exists but was not cast";
  std::printf("  %zu light-edge EEE surfaces found by the dense scan (%d inside one uniform sample step), %zu cast\n",
              expected.size(), narrow_between_samples, cast.size());
}

// Two boxes of a random crowd sharing a whole face (80 boxes, seed 6: faces 406 and 407 are
// one quad, back to back, inside the union; its edge E823 lies in the union's side face 401,
// which the boxes' coplanar sides merged into). The critical lines of ⟨LE0, E805, E837⟩ near
// where the surface passes on to ⟨LE0, E808, E837⟩ run in face 401's plane (E805 is one of
// its edges) through E823. Taken for a reflex edge (its two faces' normals are opposite, its
// convexity a rounding), E823 blocked them: the first curve ended 8.7e-8 short of the
// second's start, a hole in the floor's arrangement that merged two regions (crowd 80
// seed 6, 1 point wrong by 5.5e-6). Such an edge decides no blocking; the two curves meet.
TEST(Eee, DoubleWallEdgeDoesNotBlockALineAlongTheUnionsFace) {
  const Scene scene = random_crowd(80, 6);
  const Polyhedra& mesh = scene.mesh;
  ASSERT_GT(mesh.edges.size(), 837u);
  const Edge& wall = mesh.edges[823];
  ASSERT_EQ(wall.faces.size(), 2u);
  ASSERT_LT(dot(mesh.faces[wall.faces[0]].normal, mesh.faces[wall.faces[1]].normal), -1 + 1e-12);
  const auto curves = cast_eee_surfaces_listed(mesh, scene.lights.at(0).polygon, {}, {{0, 805, 837}, {0, 808, 837}}, {});
  std::vector<Vec3> ends805, ends808;
  for (const Curve& c : curves) {
    if (c.face != 0) continue;
    auto& ends = c.generators[1].id == 805 ? ends805 : ends808;
    ends.push_back(c.a);
    ends.push_back(c.b);
  }
  ASSERT_FALSE(ends805.empty());
  ASSERT_FALSE(ends808.empty());
  double gap = INFINITY;
  for (Vec3 p : ends805)
    for (Vec3 q : ends808) gap = std::min(gap, length(p - q));
  EXPECT_LE(gap, 1e-9 * mesh.diagonal()) << "the curves of <LE0, E805, E837> and <LE0, E808, E837> do not meet";
}
