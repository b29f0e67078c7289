// Backprojection structure (aspect/structure.hpp): the generators recovered from the exact
// Booleans, and the closed-form instantiation of a structure at another point of the same
// region, checked against the brute-force oracle on every committed scene.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "penumbra/aspect/structure.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/box_stack.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/surface_points.hpp"
#include "committed_scenes.hpp"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

using penumbra::testing::committed_scene_name;
using penumbra::testing::committed_scenes;

class StructureOnScene : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(StructureOnScene, InstantiatedStructureMatchesBruteForceNearby) {
  // At random points p: (1) the generator-labelled backprojection integrates to the same
  // form factor as the plain one; (2) its structure instantiated at p gives it again; (3) at
  // a nearby point q whose brute-force structure is the same, the structure taken at p
  // instantiated at q gives the brute-force value at q. Tolerance 1e-9 relative to the
  // unoccluded form factor (the rounding of one projection per vertex, well inside).
  const Scene scene = load_gltf(GetParam());
  const Polyhedra& mesh = scene.mesh;
  const double step = 1e-3 * mesh.diagonal();
  int same = 0, checked = 0, unknown = 0;
  Pcg32 rng(9);
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const OccluderSet occ(mesh, scene.lights[k].polygon);
    const LightPolygon& L = scene.lights[k].polygon;
    // Front sides only, off the triangles' edges by 2% (barycentrics ≥ 0.02).
    for (const SurfacePoint& s : random_surface_points(scene, 120, 17 + k, {.back_sides = false, .margin = 0.02})) {
      const Face& face = mesh.faces[s.face];
      const Vec3 n = face.normal;
      const double full = L.height(s.p) > 0 ? form_factor(s.p, n, L.loops) : 0.0;
      const double tol = 1e-9 * std::max(full, 1e-6);
      const Backprojection bp = occ.backprojection(s.p, n, s.face);
      const double plain = form_factor(s.p, n, occ.visible_part(s.p, n, s.face));
      ASSERT_NEAR(form_factor(s.p, n, bp.rings), plain, tol) << to_string(structure_of(bp));
      const Structure st = structure_of(bp);
      for (const auto& c : st)
        for (const Generator& g : c) unknown += g.kind == Generator::Kind::unknown;
      ++checked;
      EXPECT_NEAR(form_factor(s.p, n, instantiate(st, L, mesh, s.p, n)), plain, tol)
          << "at p = (" << s.p.x << ", " << s.p.y << ", " << s.p.z << "), structure " << to_string(st);
      // A nearby point on the same face, in a random tangent direction.
      const Vec3 t1 = normalize(cross(n, std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
      const Vec3 t2 = cross(n, t1);
      const double a = 2 * M_PI * rng.uniform();
      const Vec3 q = s.p + step * (std::cos(a) * t1 + std::sin(a) * t2);
      const Backprojection bq = occ.backprojection(q, n, s.face);
      if (structure_of(bq) != st) continue;
      ++same;
      EXPECT_NEAR(form_factor(q, n, instantiate(st, L, mesh, q, n)), form_factor(q, n, bq.rings), tol)
          << "at q, structure " << to_string(st);
    }
  }
  EXPECT_EQ(unknown, 0) << "generators that matched no input line";
  EXPECT_GT(same, checked / 2) << "too few nearby points in the same region to mean anything";
  std::printf("  %s: %d points, %d nearby points in the same region checked\n",
              fs::path(GetParam()).filename().c_str(), checked, same);
}

INSTANTIATE_TEST_SUITE_P(CommittedScenes, StructureOnScene, ::testing::ValuesIn(committed_scenes()),
                         committed_scene_name);

TEST(Structure, HandDerivedUmbraPenumbraAndFullLight) {
  // single_occluder: from (1.5, 0, 1.5) the light is whole: its 4 edges. From the origin
  // (umbra) nothing. From (0.45, 0, 0) the plate's edge x = 0.3 cuts the light: the visible
  // part is bounded by 3 light edges and the projection of one plate edge.
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/single_occluder.gltf");
  const OccluderSet occ(scene.mesh, scene.lights[0].polygon);
  const Vec3 up{0, 1, 0};
  auto st = [&](Vec3 p) { return structure_of(occ.backprojection(p, up, locate_face(scene, p))); };
  const Structure full = st({1.5, 0, 1.5});
  ASSERT_EQ(full.size(), 1u);
  EXPECT_EQ(full[0].size(), 4u);
  for (const Generator& g : full[0]) EXPECT_EQ(g.kind, Generator::Kind::light_edge);
  EXPECT_TRUE(st({0, 0, 0}).empty());
  const Structure part = st({0.45, 0, 0});
  ASSERT_EQ(part.size(), 1u) << to_string(part);
  ASSERT_EQ(part[0].size(), 4u) << to_string(part);
  int scene_edges = 0;
  for (const Generator& g : part[0]) scene_edges += g.kind == Generator::Kind::scene_edge;
  EXPECT_EQ(scene_edges, 1) << to_string(part);
}

// Edges of several solids standing in a row lie on one line, and so do their images from
// every point: the oracle labels a ring edge along that line by the lowest edge whose
// segment holds it (backprojection.cpp, canonical_label), not by the first segment on the
// line in its own list. At 3000 random points each of a 6 × 6 × 2 box stack, of three
// boxes whose edges share lines (diagonal_box_corners) and of two boxes sharing part of an
// edge (hard/partly_shared_edge, where two edges hold the overlap): every ring edge
// labelled by a scene edge has both ends on that edge's segment seen from the point, and
// no lower edge on the same line holds it too. With the first-on-the-line label 32 of the
// stack's 3,141 labelled ring edges and 18 of diagonal_box_corners' 432 lay off their
// label's segment.
TEST(Structure, CollinearEdgesLabelledByTheEdgeHoldingThem) {
  const std::vector<std::pair<std::string, Scene>> scenes = {
      {"box stack 6x6x2", box_stack(6, 2)},
      {"diagonal_box_corners", load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/hard/diagonal_box_corners.gltf")},
      {"partly_shared_edge", load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/hard/partly_shared_edge.gltf")}};
  for (const auto& [name, scene] : scenes) {
    const Polyhedra& mesh = scene.mesh;
    const OccluderSet occ(mesh, scene.lights[0].polygon);
    const double tol = 1e-9;
    // Whether the line from p through x (on σ's plane) meets edge e's segment (as the
    // traversal's validator asks, candidate_validator.hpp on_feature).
    auto on_segment = [&](int e, Vec3 p, Vec3 x) {
      const Vec3 a = mesh.vertices[mesh.edges[e].v0], w = mesh.vertices[mesh.edges[e].v1] - a, d = x - p;
      const Vec3 cw = cross(d, w);
      const double den = dot(cw, cw);
      if (!(den > 0)) return false;
      const double s = -dot(cross(d, a - p), cw) / den;
      return s >= -tol && s <= 1 + tol;
    };
    auto same_line = [&](int e, int h) {
      const Vec3 a = mesh.vertices[mesh.edges[e].v0], d = mesh.vertices[mesh.edges[e].v1] - a;
      for (int v : {mesh.edges[h].v0, mesh.edges[h].v1})
        if (length(cross(d, mesh.vertices[v] - a)) > 1e-9 * length(d) * mesh.diagonal()) return false;
      return true;
    };
    size_t labelled = 0, off_segment = 0, not_lowest = 0;
    for (const SurfacePoint& sp : random_surface_points(scene, 3000, 3, {.skip_lights = true, .back_sides = false, .margin = 1e-3})) {
      const Backprojection bp = occ.backprojection(sp.p, sp.n, sp.face);
      for (size_t r = 0; r < bp.rings.size(); ++r)
        for (size_t i = 0; i < bp.rings[r].size(); ++i) {
          const Generator g = bp.generators[r][i];
          if (g.kind != Generator::Kind::scene_edge) continue;
          const Vec3 x0 = bp.rings[r][i], x1 = bp.rings[r][(i + 1) % bp.rings[r].size()];
          ++labelled;
          if (!on_segment(g.id, sp.p, x0) || !on_segment(g.id, sp.p, x1)) {
            if (off_segment++ < 3) ADD_FAILURE() << name << ": S" << g.id << " labels a ring edge off its segment";
            continue;
          }
          for (int h = 0; h < g.id; ++h)
            if (same_line(g.id, h) && on_segment(h, sp.p, x0) && on_segment(h, sp.p, x1)) {
              if (not_lowest++ < 3) ADD_FAILURE() << name << ": S" << g.id << " labels a ring edge S" << h << " holds";
              break;
            }
        }
    }
    std::printf("%s: %zu ring edges labelled by scene edges, %zu off their segment, %zu not the lowest\n", name.c_str(),
                labelled, off_segment, not_lowest);
    EXPECT_GT(labelled, 100u) << name;
    EXPECT_EQ(off_segment, 0u) << name;
    EXPECT_EQ(not_lowest, 0u) << name;
  }
}

TEST(Structure, MinRotationIsTheFirstSmallestRotation) {
  // min_rotation compares only the rotations starting at a smallest generator; against
  // the definition (every rotation, the first smallest kept) on random short cycles with
  // repeats, including periodic ones (A B A B) where several rotations are equal.
  uint64_t state = 12345;
  auto next = [&] { state = state * 6364136223846793005ull + 1442695040888963407ull; return state >> 33; };
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<Generator> c(1 + next() % 7);
    for (auto& g : c) g = {Generator::Kind(next() % 3), int(next() % 3)};
    if (trial % 5 == 0) {  // periodic
      const size_t half = c.size();
      c.insert(c.end(), c.begin(), c.begin() + half);
    }
    std::vector<Generator> expected = c;
    for (size_t r = 1; r < c.size(); ++r) {
      std::vector<Generator> rot(c.begin() + r, c.end());
      rot.insert(rot.end(), c.begin(), c.begin() + r);
      if (compare(rot, expected) < 0) expected = rot;
    }
    std::vector<Generator> got = c;
    min_rotation(got);
    ASSERT_EQ(compare(got, expected), 0) << "trial " << trial;
  }
}
