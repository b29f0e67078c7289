// Overlays: the table, the --overlay lists, and the geometry each one draws.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/viewer/overlays.hpp"
#include "penumbra/viewer/view_settings.hpp"

using namespace penumbra;

namespace {

LitMesh coarse_lit_mesh(const Scene& scene) {
  LitMeshParams p;
  p.max_edge = 0.2;
  p.progress = false;
  return compute_lit_mesh(scene, p);
}

}  // namespace

TEST(Overlays, TableNamesAndKeysAreUniqueAndParseBack) {
  std::set<std::string> names, keys;
  for (const OverlayInfo& o : overlay_table()) {
    EXPECT_TRUE(names.insert(o.name).second);
    EXPECT_TRUE(keys.insert(o.key).second);
    OverlaySet set;
    std::string bad;
    ASSERT_TRUE(parse_overlay_list(o.name, set, bad));
    for (const OverlayInfo& p : overlay_table()) EXPECT_EQ(set[size_t(p.id)], p.id == o.id);
    EXPECT_EQ(to_string(set), o.name);
  }
  EXPECT_EQ(names.size(), kOverlayCount);
}

TEST(Overlays, ListsParse) {
  OverlaySet set;
  std::string bad;
  ASSERT_TRUE(parse_overlay_list("wireframe,outlines,lights", set, bad));
  EXPECT_EQ(to_string(set), "wireframe,outlines,lights");
  ASSERT_TRUE(parse_overlay_list("lights,curves", set, bad));
  EXPECT_EQ(to_string(set), "curves,lights");   // table order
  ASSERT_TRUE(parse_overlay_list("none", set, bad));
  EXPECT_EQ(to_string(set), "none");
  ASSERT_TRUE(parse_overlay_list("", set, bad));
  EXPECT_FALSE(parse_overlay_list("outlines,bogus", set, bad));
  EXPECT_EQ(bad, "bogus");
}

TEST(Overlays, ShadingModesParse) {
  for (Shading s : {Shading::lit, Shading::direct, Shading::reflectance, Shading::flat}) {
    Shading back = Shading::lit;
    ASSERT_TRUE(parse_shading(to_string(s), back));
    EXPECT_EQ(back, s);
  }
  Shading x;
  EXPECT_FALSE(parse_shading("phong", x));
}

// Outlines are the polygon loops: in the Cornell box every face is a quad of two input
// triangles, so 4 segments a face and never the diagonal the triangles share.
TEST(Overlays, OutlinesAreTheFaceLoopsNotTheTriangleDiagonals) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf");
  const LineSet lines = build_overlay(Overlay::outlines, scene, coarse_lit_mesh(scene));
  size_t expected = 0;
  for (const Face& f : scene.mesh.faces)
    for (const auto& loop : f.loops) expected += loop.size();
  EXPECT_EQ(lines.segments(), expected);
  EXPECT_EQ(lines.segments(), 4 * scene.mesh.faces.size());
  auto key = [](Vec3 a, Vec3 b) {
    std::array<double, 6> k{a.x, a.y, a.z, b.x, b.y, b.z};
    if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) k = {b.x, b.y, b.z, a.x, a.y, a.z};
    return k;
  };
  std::set<std::array<double, 6>> drawn;
  for (size_t i = 0; i < lines.segments(); ++i) drawn.insert(key(lines.points[2 * i], lines.points[2 * i + 1]));
  for (const Face& f : scene.mesh.faces) {
    ASSERT_EQ(f.triangles.size(), 2u);
    // The diagonal: the edge both triangles use.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int a0 = f.triangles[0][i], a1 = f.triangles[0][(i + 1) % 3];
        const int b0 = f.triangles[1][j], b1 = f.triangles[1][(j + 1) % 3];
        if (a0 != b1 || a1 != b0) continue;
        EXPECT_EQ(drawn.count(key(scene.mesh.vertices[a0], scene.mesh.vertices[a1])), 0u) << "diagonal drawn";
      }
  }
  for (const Rgb& c : lines.colours) EXPECT_TRUE(c.r == 0 && c.g == 1 && c.b == 1);
}

TEST(Overlays, LightsAreTheLightPolygonsAndWireframeTheElementEdges) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/two_lights.gltf");
  const LitMesh lit = coarse_lit_mesh(scene);
  size_t light_edges = 0;
  for (const AreaLight& l : scene.lights)
    for (const auto& loop : l.polygon.loops) light_edges += loop.size();
  EXPECT_EQ(build_overlay(Overlay::lights, scene, lit).segments(), light_edges);
  EXPECT_EQ(light_edges, 4u + 3u);   // a square and a triangle
  EXPECT_EQ(build_overlay(Overlay::wireframe, scene, lit).segments(), element_edges(lit.mesh).size());
}

// Curves: one segment per curve piece of the lit mesh, coloured by order (a distinct colour
// per order, lighter for EEE), EV solid, EEE dashed with the dash running on along a
// polyline.
TEST(Overlays, CurvesAreTheLitMeshCurvesColouredByOrderAndKind) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/hard/vertex_on_ev_plane.gltf");
  const LitMesh lit = coarse_lit_mesh(scene);
  ASSERT_GT(lit.curves.size(), 0u);
  const LineSet lines = build_overlay(Overlay::curves, scene, lit);
  ASSERT_EQ(lines.segments(), lit.curves.size());
  ASSERT_EQ(lines.dash.size(), lines.points.size());
  ASSERT_EQ(lines.priority.size(), lines.points.size());
  std::set<std::array<double, 3>> colours;
  int eee = 0, continued = 0;
  for (size_t i = 0; i < lit.curves.size(); ++i) {
    const LitCurve& c = lit.curves[i];
    EXPECT_TRUE(lines.points[2 * i] == c.a && lines.points[2 * i + 1] == c.b);
    const Rgb col = lines.colours[2 * i];
    EXPECT_TRUE(col.r == curve_colour(c.order, is_eee(c.kind)).r && col.g == curve_colour(c.order, is_eee(c.kind)).g &&
                col.b == curve_colour(c.order, is_eee(c.kind)).b);
    colours.insert({col.r, col.g, col.b});
    EXPECT_EQ(lines.priority[2 * i], curve_priority(c.order, is_eee(c.kind)));
    if (!is_eee(c.kind)) {
      EXPECT_EQ(lines.dash[2 * i], -1);
      EXPECT_EQ(lines.dash[2 * i + 1], -1);
      continue;
    }
    ++eee;
    EXPECT_GE(lines.dash[2 * i], 0);
    EXPECT_NEAR(lines.dash[2 * i + 1] - lines.dash[2 * i], length(c.b - c.a), 1e-12);
    if (lines.dash[2 * i] > 0) {
      ++continued;
      EXPECT_EQ(lines.dash[2 * i], lines.dash[2 * i - 1]);   // runs on from the previous piece
      EXPECT_TRUE(lit.curves[i - 1].b == c.a);
    }
  }
  EXPECT_GT(eee, 0);
  EXPECT_GT(continued, 0);
  EXPECT_GE(colours.size(), 3u);   // this scene has D1 and D2 EV curves and EEE ones
}

TEST(Overlays, CurveColoursAreDistinctExactBytesAndNotTheOtherOverlays) {
  std::set<std::array<int, 3>> seen;
  for (const OverlayInfo& o : overlay_table())
    if (o.id != Overlay::curves)
      seen.insert({int(std::lround(o.colour.r * 255)), int(std::lround(o.colour.g * 255)), int(std::lround(o.colour.b * 255))});
  for (Order order : {Order::d0, Order::d1, Order::d2})
    for (bool eee : {false, true}) {
      const Rgb c = curve_colour(order, eee);
      for (double v : {c.r, c.g, c.b}) EXPECT_EQ(v * 255, std::round(v * 255)) << "not exact in 8 bits";
      EXPECT_TRUE(seen.insert({int(std::lround(c.r * 255)), int(std::lround(c.g * 255)), int(std::lround(c.b * 255))}).second);
    }
  EXPECT_EQ(curve_colour(Order::d0, false).r, 1);
  EXPECT_EQ(curve_colour(Order::d0, false).g, 0);   // magenta
  EXPECT_GT(curve_priority(Order::d0, false), curve_priority(Order::d2, false));
  EXPECT_GT(curve_priority(Order::d2, false), curve_priority(Order::d2, true));
}
