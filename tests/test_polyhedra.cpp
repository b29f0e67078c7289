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

// The box [x0, x1] × [y0, y1] × [z0, z1] of the frame c + x·ex + y·ey + z·ez, faces outward.
static void frame_box(TriangleSoup& s, Vec3 c, Vec3 ex, Vec3 ey, Vec3 ez, double x0, double x1, double y0, double y1,
                      double z0, double z1) {
  auto P = [&](double x, double y, double z) { return c + x * ex + y * ey + z * ez; };
  add_quad(s, P(x0, y1, z0), P(x0, y1, z1), P(x1, y1, z1), P(x1, y1, z0));  // top
  add_quad(s, P(x0, y0, z0), P(x1, y0, z0), P(x1, y0, z1), P(x0, y0, z1));  // bottom
  add_quad(s, P(x0, y0, z1), P(x1, y0, z1), P(x1, y1, z1), P(x0, y1, z1));  // +z
  add_quad(s, P(x1, y0, z0), P(x0, y0, z0), P(x0, y1, z0), P(x1, y1, z0));  // -z
  add_quad(s, P(x1, y0, z1), P(x1, y0, z0), P(x1, y1, z0), P(x1, y1, z1));  // +x
  add_quad(s, P(x0, y0, z0), P(x0, y0, z1), P(x0, y1, z1), P(x0, y1, z0));  // -x
}

TEST(Polyhedra, TheEdgesOfAFaceTwoBoxesShareAreFlatAndConvex) {
  // Two boxes sharing their whole face x = 0 (random crowds' partners), rotated about an
  // oblique axis by 20 angles: their tops, bottoms and sides merge into the union's six faces
  // across the shared face's four edges, which keep only the two coincident faces back to
  // back. Those edges lie inside the union's faces: flat (they cast nothing). Their wedge
  // is 0 or 2π, decided by a rounding before: convex_edges says convex (a line through them
  // runs between the two faces), whatever the rounding, as for a two-sided sheet's border,
  // which is not flat.
  int shared = 0;
  for (int i = 0; i < 20; ++i) {
    const double a = 0.3 + 0.137 * i, c = std::cos(a), s = std::sin(a), t = 1 - c;
    const Vec3 k = normalize(Vec3{0.48, 0.62, -0.37});
    const Vec3 ex{t * k.x * k.x + c, t * k.x * k.y + s * k.z, t * k.x * k.z - s * k.y};
    const Vec3 ey{t * k.x * k.y - s * k.z, t * k.y * k.y + c, t * k.y * k.z + s * k.x};
    const Vec3 ez{t * k.x * k.z + s * k.y, t * k.y * k.z - s * k.x, t * k.z * k.z + c};
    const Vec3 o{0.31, 0.87, -0.45};
    TriangleSoup soup;
    frame_box(soup, o, ex, ey, ez, 0, 0.2569, 0, 0.3806, 0, 0.4835);
    frame_box(soup, o, ex, ey, ez, -0.4686, 0, 0, 0.3806, 0, 0.4835);
    const Polyhedra m = build_polyhedra(soup);
    ASSERT_EQ(m.faces.size(), 8u) << "angle " << a;  // the union's 6 and the shared face twice
    const std::vector<char> convex = convex_edges(m);
    int flat = 0;
    for (size_t e = 0; e < m.edges.size(); ++e) {
      const Edge& E = m.edges[e];
      ASSERT_EQ(E.faces.size(), 2u);
      const bool back_to_back = dot(m.faces[E.faces[0]].normal, m.faces[E.faces[1]].normal) < -0.999;
      EXPECT_EQ(E.flat, back_to_back) << "angle " << a << " edge " << e;
      EXPECT_TRUE(convex[e]) << "angle " << a << " edge " << e;  // the union is a box
      flat += E.flat;
    }
    EXPECT_EQ(flat, 4) << "angle " << a;
    shared += flat;
  }
  EXPECT_EQ(shared, 80);

  TriangleSoup sheet;  // a two-sided sheet: its border is a real edge
  add_quad(sheet, {0, 0, 0}, {0, 0.3, 1}, {1, 0.3, 1}, {1, 0, 0});
  add_quad(sheet, {0, 0, 0}, {1, 0, 0}, {1, 0.3, 1}, {0, 0.3, 1});
  const Polyhedra m = build_polyhedra(sheet);
  const std::vector<char> convex = convex_edges(m);
  ASSERT_EQ(m.edges.size(), 4u);
  for (size_t e = 0; e < m.edges.size(); ++e) {
    EXPECT_FALSE(m.edges[e].flat);
    EXPECT_TRUE(convex[e]);
  }
}
