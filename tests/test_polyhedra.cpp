// Scene preparation on plain geometry (aspect/polyhedra.hpp), without any file format.
#include <gtest/gtest.h>

#include <cmath>

#include "penumbra/aspect/polyhedra.hpp"

using namespace penumbra;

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

namespace {
// A regular octagon of radius r about c in the plane spanned by u, v, fan-triangulated from
// its centre, every coordinate rounded to `digits` significant digits as an exporter writes.
TriangleSoup rounded_octagon(Vec3 c, Vec3 u, Vec3 v, double r, int digits) {
  auto round = [&](double x) {
    if (x == 0) return 0.0;
    const double scale = std::pow(10.0, digits - 1 - int(std::floor(std::log10(std::fabs(x)))));
    return std::round(x * scale) / scale;
  };
  auto rounded = [&](Vec3 p) { return Vec3{round(p.x), round(p.y), round(p.z)}; };
  TriangleSoup s;
  for (int k = 0; k < 8; ++k) {
    const double a0 = 2 * M_PI * k / 8, a1 = 2 * M_PI * (k + 1) / 8;
    s.triangles.push_back({rounded(c), rounded(c + r * std::cos(a0) * u + r * std::sin(a0) * v),
                           rounded(c + r * std::cos(a1) * u + r * std::sin(a1) * v)});
    s.group.push_back(0);
  }
  return s;
}

double largest_plane_distance(const Polyhedra& m) {
  double worst = 0;
  for (const Face& f : m.faces)
    for (const auto& t : f.triangles)
      for (int v : t) worst = std::max(worst, std::fabs(dot(f.normal, m.vertices[v]) - f.offset));
  return worst;
}
}  // namespace

TEST(Polyhedra, AFaceExportedWithSixDigitsIsPlanarAndProjectedOntoItsPlane) {
  // A tilted octagon 0.7 m across at (0.13, 0.47, -0.24) written with 6 significant digits
  // (coordinates below 1: rounded to 1e-6 m): its corners leave the plane by ~1e-6 of its
  // size, as in the converted OBJ lights, above the strict 1e-9 and below 1e-5.
  const Vec3 u = normalize(Vec3{1, 0.3, 0.2}), v = normalize(cross(Vec3{0.1, 1, 0.35}, u));
  const TriangleSoup s = rounded_octagon({0.13, 0.47, -0.24}, u, v, 0.35, 6);
  PolyhedraParams strict;
  strict.planarity_tolerance = 0;
  EXPECT_GT(build_polyhedra(s, strict).faces.size(), 1u);  // rounding bends it for the strict test

  const Polyhedra m = build_polyhedra(s);
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.faces[0].loops.size(), 1u);
  EXPECT_EQ(m.faces[0].loops[0].size(), 8u);
  EXPECT_EQ(m.planarity.snapped_faces, 1);
  EXPECT_GT(m.planarity.largest_deviation, 1e-8);
  EXPECT_LT(m.planarity.largest_deviation, 1e-5);
  EXPECT_GT(m.planarity.largest_correction, 0);
  EXPECT_LT(m.planarity.largest_relative_correction, 1e-5);
  EXPECT_LT(largest_plane_distance(m), 1e-15);  // exactly planar up to rounding
  EXPECT_NEAR(m.faces[0].area, 8 * 0.5 * 0.35 * 0.35 * std::sin(M_PI / 4), 1e-5);
}

TEST(Polyhedra, ABendAboveThePlanarityToleranceStaysTwoFaces) {
  // Two triangles sharing an edge, the far corner lifted by 1e-4 of the size: not planar.
  TriangleSoup s;
  s.triangles.push_back({Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 0, -1}});
  s.triangles.push_back({Vec3{1, 0, 0}, Vec3{1, 1.4e-4, -1}, Vec3{0, 0, -1}});
  s.group = {0, 0};
  const Polyhedra m = build_polyhedra(s);
  EXPECT_EQ(m.faces.size(), 2u);
  EXPECT_EQ(m.planarity.snapped_faces, 0);
  // Lifted by 1e-6 of the size it is one face whose corners are moved onto its plane.
  s.triangles[1][1].y = 1.4e-6;
  const Polyhedra flat = build_polyhedra(s);
  EXPECT_EQ(flat.faces.size(), 1u);
  EXPECT_EQ(flat.planarity.snapped_faces, 1);
  EXPECT_LT(largest_plane_distance(flat), 1e-15);
}

TEST(Polyhedra, ACurvedStripIsNotMergedByDriftingPlanes) {
  // 400 quads around a cylinder of radius 1 (dihedral 0.0157 rad each): every quad is its
  // own face, although each is nearly coplanar with its neighbour.
  TriangleSoup s;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    add_quad(s, {std::cos(a0), 0, std::sin(a0)}, {std::cos(a0), 1, std::sin(a0)}, {std::cos(a1), 1, std::sin(a1)},
             {std::cos(a1), 0, std::sin(a1)});
  }
  const Polyhedra m = build_polyhedra(s);
  EXPECT_EQ(m.faces.size(), size_t(n));
}
