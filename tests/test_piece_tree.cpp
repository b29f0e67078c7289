// The casters' box tree over the face pieces (aspect/src/piece_tree.hpp): each query must
// return, in ascending order, every piece the casters' own tests can accept, so that the
// casters' loops over its answer give what their loops over every piece gave. Checked on
// a box stack (axis-aligned, many pieces exactly in a fan's plane) and rotated random
// boxes, against those tests run on every piece.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "penumbra/aspect/front_pieces.hpp"
#include "penumbra/renderer/box_stack.hpp"
#include "penumbra/renderer/random_boxes.hpp"
#include "piece_tree.hpp"  // aspect/src

using namespace penumbra;

namespace {

struct Random {
  uint64_t state;
  double uniform() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  }
};

void check(const Scene& scene, uint64_t seed) {
  const Polyhedra& mesh = scene.mesh;
  const LightPolygon& light = scene.lights[0].polygon;
  const double eps = 1e-9 * mesh.diagonal();
  const auto pieces = front_pieces(mesh, light, eps);
  const PieceTree tree(pieces, eps);
  Random rng{seed};
  std::vector<int> got;
  size_t planes_hit = 0, rays_hit = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // A plane through a scene vertex (as every fan's is), half of them axis-aligned.
    const Vec3 o = mesh.vertices[size_t(rng.uniform() * double(mesh.vertices.size())) % mesh.vertices.size()];
    Vec3 n = trial % 2 ? Vec3{0, 1, 0} : normalize(Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5});
    if (trial % 4 == 1) n = Vec3{1, 0, 0};
    tree.crossing_plane(n, o, got);
    ASSERT_TRUE(std::is_sorted(got.begin(), got.end()));
    for (int i = 0; i < int(pieces.size()); ++i) {
      double lo = INFINITY, hi = -INFINITY;
      for (const Vec3& p : pieces[i].points) {
        lo = std::min(lo, dot(n, p - o));
        hi = std::max(hi, dot(n, p - o));
      }
      if (lo >= -eps || hi <= eps) continue;  // the EV caster skips it
      ++planes_hit;
      ASSERT_TRUE(std::binary_search(got.begin(), got.end(), i)) << "plane " << trial << " lost piece " << i;
    }
    // A line from a point of σ through a scene vertex, on past it (the EEE landing).
    const Vec2 s2 = light.hull_2d[0] + rng.uniform() * (light.hull_2d[1] - light.hull_2d[0]);
    const Vec3 x = light.to_3d(s2), d = normalize(o - x);
    tree.along_ray(x, d, 0.0, got);
    ASSERT_TRUE(std::is_sorted(got.begin(), got.end()));
    for (int i = 0; i < int(pieces.size()); ++i) {
      const FacePiece& p = pieces[i];
      const double den = dot(p.normal, d);
      if (den == 0) continue;
      const double s = (p.offset - dot(p.normal, x)) / den;
      if (!(s > eps)) continue;
      const Vec3 q = x + s * d;
      bool inside = true;
      const size_t m = p.points.size();
      for (size_t k = 0; k < m && inside; ++k)
        inside = dot(cross(p.points[(k + 1) % m] - p.points[k], q - p.points[k]), p.normal) >
                 eps * length(p.points[(k + 1) % m] - p.points[k]);
      if (!inside) continue;  // the EEE caster skips it
      ++rays_hit;
      ASSERT_TRUE(std::binary_search(got.begin(), got.end(), i)) << "ray " << trial << " lost piece " << i;
    }
  }
  // The queries were not vacuous.
  EXPECT_GT(planes_hit, 100u);
  EXPECT_GT(rays_hit, 100u);
}

}  // namespace

TEST(PieceTree, BoxStackQueriesHoldEveryAcceptedPiece) { check(box_stack(4, 2), 1); }

TEST(PieceTree, RandomBoxesQueriesHoldEveryAcceptedPiece) { check(random_boxes(40, 3), 2); }
