// Scene preparation on plain geometry (aspect/polyhedra.hpp), without any file format.
#include <gtest/gtest.h>

#include "penumbra/aspect/polyhedra.hpp"

using namespace penumbra;

namespace {
void add_quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int group = 0) {
  s.triangles.push_back({a, b, c});
  s.group.push_back(group);
  s.triangles.push_back({a, c, d});
  s.group.push_back(group);
}
}  // namespace

TEST(Polyhedra, WeldsCornersWithinToleranceOnly) {
  // Two quads sharing an edge whose corners differ by 1e-13 (below 1e-9 × diagonal) weld;
  // a third quad 1e-3 away does not.
  TriangleSoup s;
  add_quad(s, {0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1});
  add_quad(s, {1 + 1e-13, 0, 0}, {2, 0, 0}, {2, 0, 1}, {1, 0, 1 - 1e-13});
  add_quad(s, {2.001, 0, 0}, {3, 0, 0}, {3, 0, 1}, {2.001, 0, 1});
  const Polyhedra m = build_polyhedra(s);
  EXPECT_EQ(m.vertices.size(), 10u);  // 6 for the merged 2×1 rectangle, 4 for the separate one
  EXPECT_EQ(m.faces.size(), 2u);
}

TEST(Polyhedra, TJunctionsDoNotMergeAcrossTheUnsharedEdge) {
  // Left: one quad [0,1]×[0,2]; right: two quads [1,2]×[0,1] and [1,2]×[1,2]. The vertex
  // (1,0,1) lies in the middle of the left quad's edge, so no edge is shared with the left
  // quad: it stays its own face; the two right quads share a full edge and merge.
  TriangleSoup s;
  add_quad(s, {0, 0, 0}, {0, 0, 2}, {1, 0, 2}, {1, 0, 0});
  add_quad(s, {1, 0, 0}, {1, 0, 1}, {2, 0, 1}, {2, 0, 0});
  add_quad(s, {1, 0, 1}, {1, 0, 2}, {2, 0, 2}, {2, 0, 1});
  const Polyhedra m = build_polyhedra(s);
  EXPECT_EQ(m.faces.size(), 2u);
  for (const Face& f : m.faces) EXPECT_GT(f.normal.y, 0.99);
}

TEST(Polyhedra, OppositeOrientationsNeverMerge) {
  // Two back-to-back coplanar quads (a two-sided sheet) are two faces, one each way, and
  // every edge they share is used by both faces.
  TriangleSoup s;
  add_quad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});
  add_quad(s, {0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1});
  const Polyhedra m = build_polyhedra(s);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_LT(dot(m.faces[0].normal, m.faces[1].normal), -0.99);
  EXPECT_EQ(m.edges.size(), 4u);
  for (const Edge& e : m.edges) EXPECT_EQ(e.faces.size(), 2u);
}

TEST(Polyhedra, DropsDegenerateTriangles) {
  TriangleSoup s;
  add_quad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});
  s.triangles.push_back({Vec3{0, 0, 0}, Vec3{0.5, 0, 0}, Vec3{1, 0, 0}});  // collinear
  s.group.push_back(0);
  s.triangles.push_back({Vec3{0, 0, 0}, Vec3{0, 0, 0}, Vec3{0, 1, 0}});  // repeated corner
  s.group.push_back(0);
  const Polyhedra m = build_polyhedra(s);
  EXPECT_EQ(m.dropped_triangles, (std::vector<int>{2, 3}));
  EXPECT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.triangle_face[2], -1);
  EXPECT_NEAR(m.faces[0].area, 1.0, 1e-15);
}

TEST(Polyhedra, FacePlaneAndAreaOfMergedPolygon) {
  // A regular hexagon fan (6 triangles) tilted in space: one convex face with area 3√3/2 r².
  TriangleSoup s;
  const Vec3 c{1, 2, 3}, u = normalize(Vec3{1, 1, 0}), v = normalize(Vec3{-1, 1, 1});
  const Vec3 w = normalize(cross(u, cross(v, u)));
  for (int k = 0; k < 6; ++k) {
    const double a0 = k * M_PI / 3, a1 = (k + 1) * M_PI / 3;
    s.triangles.push_back({c, c + std::cos(a0) * u + std::sin(a0) * w, c + std::cos(a1) * u + std::sin(a1) * w});
    s.group.push_back(0);
  }
  const Polyhedra m = build_polyhedra(s);
  ASSERT_EQ(m.faces.size(), 1u);
  const Face& f = m.faces[0];
  EXPECT_TRUE(f.convex);
  EXPECT_EQ(f.loops.size(), 1u);
  EXPECT_EQ(f.loops[0].size(), 6u);
  EXPECT_NEAR(f.area, 3 * std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(dot(f.normal, c), f.offset, 1e-12);
  EXPECT_NEAR(std::fabs(dot(f.normal, normalize(cross(u, w)))), 1.0, 1e-12);
  EXPECT_EQ(m.edges.size(), 6u);  // the spokes are interior: not edges
}
