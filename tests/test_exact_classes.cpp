// The configuration classes of issue 11 (scenes/hard/ and scenes/open/: a tilted light whose plane cuts the
// floor, an occluder sharing an edge with the light, solids sharing an edge, a face or a
// corner; crowds are the randomized regression's): the σ-aspect graph's direct light
// (structures by the traversal, as the renders use them) against the brute force at 1000
// area-uniform points on every face but the lights — lit by the graph or not — within 1e-9
// of the unoccluded form factor outside the chord band (renderer/irradiance_check.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/irradiance_check.hpp"
#include "surface_points.hpp"

using namespace penumbra;

namespace {

std::vector<CheckPoint> points_on(const Scene& scene, int count, uint64_t seed) {
  std::vector<CheckPoint> out;
  for (const auto& sp : penumbra::testing::random_points(scene, count, seed, true, 0.0)) out.push_back({sp.p, sp.face});
  return out;
}

}  // namespace

class ExactClass : public ::testing::TestWithParam<const char*> {};

TEST_P(ExactClass, GraphEqualsBruteForceAtEveryPoint) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + GetParam());
  const std::vector<AreaLight>& lights = scene.lights;
  const AspectIrradiance graph(scene.mesh, lights);
  const IrradianceCheck c = check_irradiance(scene.mesh, lights, graph, points_on(scene, 1000, 11), 1e-9);
  std::printf("%s: %zu point-lights, %zu in the chord band, worst %.3g (graph %.17g, brute force %.17g)\n",
              GetParam(), c.points, c.in_band, c.worst, c.worst_graph, c.worst_bruteforce);
  EXPECT_EQ(c.over, 0u) << "worst error " << c.worst << " at point " << c.worst_point << " light " << c.worst_light
                        << ": graph " << c.worst_graph << ", brute force " << c.worst_bruteforce
                        << ", unoccluded " << c.worst_full;
  EXPECT_EQ(c.in_band, 0u);
}

INSTANTIATE_TEST_SUITE_P(Issue11, ExactClass,
                         ::testing::Values("hard/tilted_light.gltf", "hard/partly_shared_edge.gltf", "open/flap_on_light.gltf",
                                           "hard/shared_edge_boxes.gltf"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n) if (c == '/') c = '_';
                           return n;
                         });

// The graph's D0 curves (where the light jumps: contacts; the radiosity mesh conforms to
// them) do not depend on the scene's units: scaled by 1e-3 and by 1e3 (the triangle soup's
// coordinates multiplied in double, so ×1e-3 rounds them), each committed scene's graph of
// light 0 has the same D0 curves — per receiver face, kind and generators, counted — as the
// original. boxes_on_floor's two boxes touching face to face, with a light edge in their
// shared plane, got a D0 curve at 1e-3 that the original has not (ev_fan_cast.cpp, a
// contact at the pivot vertex). D1 and D2 curves are counted and printed only: where two
// curves coincide (an EV curve of the boxes' shared plane along a face-plane curve), which
// of them is listed still goes by the roundings (boxes_on_floor: 250 curves, 254 at 1e-3,
// 253 at 1e3; floor_box_bar 133, 134 at 1e3), though the regions and the light are the same.
class ScaledGraph : public ::testing::TestWithParam<const char*> {};

TEST_P(ScaledGraph, SameContactCurvesAtEveryScale) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + GetParam());
  TriangleSoup soup;
  for (const Face& f : scene.mesh.faces)
    for (const auto& t : f.triangles) {
      soup.triangles.push_back({scene.mesh.vertices[t[0]], scene.mesh.vertices[t[1]], scene.mesh.vertices[t[2]]});
      soup.group.push_back(f.group);
    }
  using Key = std::tuple<int, int, int, int, int, int, int>;
  auto curves_of = [&](double scale) {
    TriangleSoup scaled = soup;
    for (auto& t : scaled.triangles)
      for (Vec3& p : t) p = scale * p;
    const Polyhedra mesh = build_polyhedra(scaled);
    EXPECT_EQ(mesh.faces.size(), scene.mesh.faces.size());
    const AspectGraph g(mesh, make_light_polygon(mesh, scene.lights[0].polygon.face));
    std::map<Key, int> count;
    for (const Curve& c : g.curves())
      if (c.order == Order::d0)
        ++count[{c.face, int(c.kind), int(c.order), int(c.generators[0].type) * 1000000 + c.generators[0].id,
               int(c.generators[1].type) * 1000000 + c.generators[1].id,
               int(c.generators[2].type) * 1000000 + c.generators[2].id, c.generator_count}];
    return std::make_pair(count, std::make_pair(g.curves().size(), g.regions().size()));
  };
  const auto [reference, n] = curves_of(1.0);
  for (double scale : {1e-3, 1e3}) {
    const auto [scaled, m] = curves_of(scale);
    std::printf("%s x%g: %zu curves, %zu regions (original %zu, %zu)\n", GetParam(), scale, m.first, m.second,
                n.first, n.second);
    for (const auto& [key, k] : reference)
      EXPECT_EQ(scaled.count(key) ? scaled.at(key) : 0, k)
          << "scale " << scale << ": face " << std::get<0>(key) << " kind " << std::get<1>(key) << " order "
          << std::get<2>(key) << " generators " << std::get<3>(key) << " " << std::get<4>(key) << " "
          << std::get<5>(key);
    for (const auto& [key, k] : scaled)
      if (!reference.count(key))
        ADD_FAILURE() << "scale " << scale << ": extra curve on face " << std::get<0>(key) << " kind "
                      << std::get<1>(key) << " order " << std::get<2>(key) << " generators " << std::get<3>(key)
                      << " " << std::get<4>(key) << " " << std::get<5>(key);
  }
}

INSTANTIATE_TEST_SUITE_P(CommittedScenes, ScaledGraph,
                         ::testing::Values("cornell.gltf", "floor_box_bar.gltf", "boxes_on_floor.glb"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

// The graph equals the brute force (1e-9 relative) at the points across a face's plane and
// at 4000 random surface points.
static void expect_exact_across_and_random(const Scene& scene, const AspectIrradiance& graph,
                                           const std::vector<CheckPoint>& across) {
  const IrradianceCheck c = check_irradiance(scene.mesh, scene.lights, graph, across, 1e-9);
  std::printf("across the face's plane: %zu points, %zu wrong, worst %.3g\n", c.points, c.over, c.worst);
  EXPECT_EQ(c.over, 0u) << "worst " << c.worst << " at point " << c.worst_point << ": graph " << c.worst_graph
                        << ", brute force " << c.worst_bruteforce;
  const IrradianceCheck r = check_irradiance(scene.mesh, scene.lights, graph, points_on(scene, 4000, 7919), 1e-9);
  std::printf("random: %zu points, %zu in the chord band, %zu wrong, worst %.3g\n", r.points, r.in_band, r.over, r.worst);
  EXPECT_EQ(r.over, 0u) << "worst " << r.worst << " at point " << r.worst_point << ": graph " << r.worst_graph
                        << ", brute force " << r.worst_bruteforce;
}

// The face holding both ends of a segment: the only one whose plane does (-1: none).
static int face_holding(const Scene& scene, Vec3 a, Vec3 b) {
  int face = -1;
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
    const Face& F = scene.mesh.faces[f];
    if (std::fabs(dot(F.normal, a) - F.offset) < 1e-7 && std::fabs(dot(F.normal, b) - F.offset) < 1e-7) {
      EXPECT_EQ(face, -1);
      face = f;
    }
  }
  return face;
}

// The scene under scenes/, checked at 201 points on the segment a → b (on `face`, or on the
// face whose plane holds the segment) and at 4000 random points.
static void expect_exact_on_segment(const char* path, Vec3 a, Vec3 b, int face = -1) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + path);
  const AspectIrradiance graph(scene.mesh, scene.lights);
  if (face < 0) face = face_holding(scene, a, b);
  ASSERT_GE(face, 0);
  std::vector<CheckPoint> across;
  for (int i = 0; i <= 200; ++i) across.push_back({a + (i / 200.0) * (b - a), face});
  expect_exact_across_and_random(scene, graph, across);
}

// hard/face_edge_on_hole.gltf: four rotated boxes of a random crowd (40 boxes, seed 5) leave
// a small hole of light on the floor; across the plane of one box's face the hole's side
// passes from one of that face's edges to the opposite, parallel one. The D1 plane of the
// two edges, fanned from where another box's edge pierces it, must be cast although the
// face's normal is at 90° to the plane's lines only up to rounding (ev_fan_cast.cpp,
// edge_tangent_in_plane), and on the box faces the walk must not carry "nothing" out of a
// solid across a face crossing (backprojection_traversal.cpp). Checked at 201 points on a
// floor segment across the face's plane, through the hole, and at 4000 random points.
TEST(ExactClass, FaceEdgeOnHole) {
  expect_exact_on_segment("hard/face_edge_on_hole.gltf", {1.8894338064684959, 0, -0.12245773776063773},
                         {1.8302868604660034, 0, -0.23607337474822998}, 0);
}

// hard/face_edge_on_corner.gltf: four rotated boxes of a random crowd (160 boxes, seed 1).
// Seen from a point of one box's face plane, that face is edge-on, and the corner where
// another box's edge crosses the face's line passes from one of its edges to the adjacent
// one; the lines of the face's plane through where that edge pierces it
// (ev_degenerate_families.cpp, scene_point_face) bound where. Checked at 201 points on a
// segment across that plane on box 141's side face, and at 4000 random points.
TEST(ExactClass, FaceEdgeOnCorner) {
  expect_exact_on_segment("hard/face_edge_on_corner.gltf",  // on box 141's side
                         {1.8547927460686056, 0.55155404488191273, 0.98316810187765569},
                         {1.8506875820751665, 0.5562479752037357, 0.98548007574671392});
}

// hard/eee_across_merged_face.gltf: five rotated boxes of a random crowd (40 boxes, seed 15).
// Two boxes sharing a whole face have coplanar tops, merged into one face that goes by its
// triangles, one of whose diagonals is the boxes' shared edge. The EEE curve of light edge 1
// and two other boxes' edges crosses that diagonal; a line through it must land on the face
// (eee_caster.cpp: the diagonal is no border), else the curve has a hole wider than the snap
// pixel and the regions on its two sides are one. Checked at 201 points on a segment across
// the curve where it crosses the diagonal, and at 4000 random points.
TEST(ExactClass, EeeAcrossMergedFace) {
  expect_exact_on_segment("hard/eee_across_merged_face.gltf", {-0.3922467377528708, 1.2567639373873383, 0.7960721806379728},
                         {-0.3615841622471292, 1.2565914026126617, 0.8217582993620273});
}

// hard/corner_on_edge_coplanar.gltf: four rotated boxes of a random crowd (80 boxes, seed 6).
// A box's corner lies on another box's edge, and the two boxes' faces there are coplanar
// (the smaller shares part of the larger's face). The lines from the light through that
// corner to other boxes' edges touch the larger box's faces at the corner only: no block
// (ev_fan_cast.cpp), so the corner's EV curves with those edges are cast (taken as blocked,
// its curves on the floor with the other two boxes' edges were missing: 2 of the 201 points
// below wrong, 1.2e-4). Checked at 201 points on a floor segment across two of them, and at
// 4000 random points.
TEST(ExactClass, CornerOnEdgeCoplanar) {
  expect_exact_on_segment("hard/corner_on_edge_coplanar.gltf", {-2.45, 0, 1.0}, {-2.45, 0, 1.9}, 0);
}

// hard/contact_sliver.gltf: three rotated boxes of a random crowd (16 boxes, seed 13), two of
// which share exactly one corner, their coplanar faces touching only there. Across the curve
// where one of those faces turns edge-on at the corner, a piece of the light opens between
// the two boxes' edges at the corner and the light's edge, bounded by generators that no
// crossed curve involves: the oracle gives the regions there (Context::opens_contact_sliver,
// backprojection_traversal.cpp). Derived instead, the floor regions beyond lacked the piece:
// all 201 points of a floor segment through them wrong (up to 1.8e-3) and 2 of the 4000
// random points (4.8e-3). Checked at those points.
TEST(ExactClass, ContactSliver) {
  expect_exact_on_segment("hard/contact_sliver.gltf", {2.7780182361602783, 0, -0.39225304126739502},
                         {2.986608624458313, 0, -0.50256764888763428}, 0);
}

// hard/shared_face_boxes.gltf: two rotated boxes of a random crowd (40 boxes, seed 4) sharing
// a whole face. The union's faces merge across the shared face's four edges, which keep only
// the two coincident faces back to back: they lie inside the union's faces and are flat
// (polyhedra.cpp), so no curve names them. Their convexity had been the sign of a rounding;
// taken as convex, here, they generated 16 EV curves along the union's faces' planes that
// coincide with the union's real curves. Checked on the curves and at 4000 random points.
TEST(ExactClass, SharedFaceEdgesCastNothing) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/hard/shared_face_boxes.gltf");
  const Polyhedra& m = scene.mesh;
  std::vector<int> shared;  // edges of two faces back to back
  for (int e = 0; e < int(m.edges.size()); ++e) {
    const Edge& E = m.edges[e];
    if (E.faces.size() == 2 && dot(m.faces[E.faces[0]].normal, m.faces[E.faces[1]].normal) < -0.999) {
      shared.push_back(e);
      EXPECT_TRUE(E.flat) << "E" << e;
    }
  }
  EXPECT_EQ(shared.size(), 4u);
  const AspectIrradiance graph(scene.mesh, scene.lights);
  int naming = 0;
  for (const Curve& c : graph.graph(0).curves())
    for (int i = 0; i < c.generator_count; ++i)
      naming += c.generators[i].type == Feature::Type::scene_edge &&
                std::count(shared.begin(), shared.end(), c.generators[i].id) > 0;
  std::printf("%zu curves, %d naming a shared-face edge\n", graph.graph(0).curves().size(), naming);
  EXPECT_EQ(naming, 0);
  expect_exact_across_and_random(scene, graph, {});
}

// hard/contact_plane_hole.gltf: four rotated boxes of a random crowd (80 boxes, seed 4), two of
// which share exactly one corner. Across the plane of their coplanar faces a hole of light
// opens between their edges in that plane, closed by the edges of the other two boxes; the
// floor regions beyond are reached across the plane's curves that do not pass through the
// corner (one face's edge-on fan at its other corner, the fans where the other boxes' edges
// pierce the plane, their EV curves with the edges in it), and the hole comes with a
// silhouette edge passing to the face's other side: three changes at once. Every curve in a
// contact plane counts as opening a sliver (Context::opens_contact_sliver), so the oracle
// gives those regions. With only the edge-on fan at the corner counted, the floor beyond
// lacked the hole: 173 of the 201 points of this segment across the plane wrong (up to
// 2.2e-3), 44 of the scene's 1469 regions.
TEST(ExactClass, ContactPlaneHole) {
  expect_exact_on_segment("hard/contact_plane_hole.gltf", {-0.762, 0, 1.07}, {-0.742, 0, 1.07}, 0);
}
