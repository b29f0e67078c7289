// The σ-aspect graph (aspect/aspect_graph.hpp) against the brute-force oracle: at random
// points the structure of the region containing the point equals the brute-force structure
// there, and the irradiance through the graph equals the brute force; plus counts derived
// by hand on a tiny scene, and no spurious curves.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "../tools/lit_points.hpp"  // the benchmarks' lit-face point sampler

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct Agreement {
  int points = 0, same = 0;
  int same_f = 0;         // points where |F_graph − F_bf| <= 1e-9 F_unoccluded
  double max_error = 0;   // |F_graph − F_bf| / F_unoccluded
  double sum_error = 0, sum_f = 0;  // Σ |F_graph − F_bf|, Σ F_bf
};

// Random points on the lit faces of light k's graph.
Agreement agreement(const Polyhedra& mesh, const AspectGraph& g, int count, uint64_t seed) {
  const OccluderSet occ(mesh, g.light());
  Pcg32 rng(seed);
  Agreement a;
  for (int tries = 0; a.points < count && tries < 100 * count; ++tries) {
    const int f = int(rng.next() % mesh.faces.size());
    if (!g.lit(f)) continue;
    const Face& face = mesh.faces[f];
    const auto& t = face.triangles[rng.next() % face.triangles.size()];
    double b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
    const Vec3 p = (1 - b1 - b2) * mesh.vertices[t[0]] + b1 * mesh.vertices[t[1]] + b2 * mesh.vertices[t[2]];
    const int r = g.locate(f, p);
    EXPECT_GE(r, 0) << "point on a lit face outside every region";
    if (r < 0) continue;
    ++a.points;
    const Backprojection bp = occ.backprojection(p, face.normal, f);
    if (structure_of(bp) == g.region(r).structure) ++a.same;
    const double full = g.light().height(p) > 0 ? form_factor(p, face.normal, g.light().loops) : 0.0;
    const double fb = form_factor(p, face.normal, bp.rings);
    const double fg = form_factor(p, face.normal, g.visible_part(f, p, face.normal));
    EXPECT_TRUE(std::isfinite(fg));
    if (full > 0) a.max_error = std::max(a.max_error, std::fabs(fg - fb) / full);
    a.same_f += std::fabs(fg - fb) <= 1e-9 * full;
    a.sum_error += std::fabs(fg - fb);
    a.sum_f += fb;
  }
  return a;
}

Scene committed(const std::string& name) { return load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + name); }

}  // namespace

TEST(AspectGraph, HandDerivedSquareSheetUnderSquareLight) {
  // Light: square |x|, |z| ≤ 0.25 at y = 2, facing down. Occluder: one square sheet
  // |x|, |z| ≤ 0.3 at y = 0.8. Floor: 4 × 4 at y = 0. All edges are parallel to x or z.
  // The EV wedges through a sheet edge at z = 0.3 and the light's edges z = ±0.25 meet the
  // floor at z = 0.3 + (0.3 ∓ 0.25)·0.8/1.2 = 1/3 and 2/3; by symmetry the floor holds 8
  // shadow lines, x, z ∈ {±1/3, ±2/3}, each spanning [−2/3, 2/3] (D1: edges parallel).
  // Their arrangement inside the floor: a 3 × 3 grid of cells (umbra in the middle, 4 edge
  // penumbrae, 4 corner penumbrae) plus the fully lit rest: 10 regions, 16 + 4 vertices.
  TriangleSoup s;
  add_quad(s, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, 0);                    // floor, up
  add_quad(s, {-0.3, 0.8, -0.3}, {-0.3, 0.8, 0.3}, {0.3, 0.8, 0.3}, {0.3, 0.8, -0.3}, 0);  // sheet, up
  add_quad(s, {-0.25, 2, -0.25}, {0.25, 2, -0.25}, {0.25, 2, 0.25}, {-0.25, 2, 0.25}, 1);  // light, down
  const Polyhedra mesh = build_polyhedra(s);
  ASSERT_EQ(mesh.faces.size(), 3u);
  int floor = -1, light = -1;
  for (int f = 0; f < 3; ++f) {
    if (mesh.faces[f].normal.y < 0) light = f;
    else if (mesh.faces[f].offset < 0.1) floor = f;
  }
  const AspectGraph g(mesh, make_light_polygon(mesh, light));
  std::set<std::pair<int, long long>> lines;  // (axis, rounded offset)
  for (const Curve& c : g.curves()) {
    if (c.face != floor) continue;
    EXPECT_EQ(c.order, Order::d1);
    const bool along_x = std::fabs(c.a.z - c.b.z) < 1e-12;
    ASSERT_TRUE(along_x || std::fabs(c.a.x - c.b.x) < 1e-12);
    const double offset = along_x ? c.a.z : c.a.x;
    const double k = std::round(std::fabs(offset) * 3);
    EXPECT_NEAR(std::fabs(offset), k / 3, 1e-12);
    lines.insert({along_x, std::llround(offset * 3)});
    for (double end : {along_x ? c.a.x : c.a.z, along_x ? c.b.x : c.b.z}) EXPECT_LE(std::fabs(end), 2.0 / 3 + 1e-12);
  }
  EXPECT_EQ(lines.size(), 8u);
  int floor_regions = 0, umbra = 0, full = 0;
  for (const Region& r : g.regions()) {
    if (r.face != floor) continue;
    ++floor_regions;
    if (r.structure.empty()) ++umbra;
    if (r.structure.size() == 1 && r.structure[0].size() == 4) {
      bool all_light = true;
      for (const Generator& gen : r.structure[0]) all_light &= gen.kind == Generator::Kind::light_edge;
      full += all_light;
    }
  }
  EXPECT_EQ(floor_regions, 10);
  EXPECT_EQ(umbra, 1);
  EXPECT_EQ(full, 1);
  const Agreement a = agreement(mesh, g, 1000, 3);
  EXPECT_EQ(a.same, a.points);
  EXPECT_LT(a.max_error, 1e-9);
}

TEST(AspectGraph, TriangleSheetUnderTriangleLightHasOnlyEvEvents) {
  // One skew triangle over a floor, lit by a triangle: every pair of the occluder's edges
  // meets at a vertex and no edges are parallel, so every EEE surface degenerates to EV:
  // the EV graph is complete and must agree with the brute force everywhere. 9 wedges
  // ⟨σ vertex, sheet edge⟩ and 9 ⟨σ edge, sheet vertex⟩ all reach the floor.
  TriangleSoup s;
  add_quad(s, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  s.triangles.push_back({Vec3{-0.4, 0.9, -0.2}, Vec3{0.1, 1.1, 0.5}, Vec3{0.5, 0.7, -0.3}});
  s.group.push_back(0);
  s.triangles.push_back({Vec3{-0.3, 2.2, -0.2}, Vec3{0.35, 2.1, -0.1}, Vec3{0.0, 2.3, 0.4}});
  s.group.push_back(1);
  Polyhedra mesh = build_polyhedra(s);
  int light = -1;
  for (int f = 0; f < int(mesh.faces.size()); ++f)
    if (mesh.faces[f].group == 1) light = f;
  if (mesh.faces[light].normal.y > 0) {  // make σ face down
    std::swap(s.triangles.back()[1], s.triangles.back()[2]);
    mesh = build_polyhedra(s);
  }
  const AspectGraph g(mesh, make_light_polygon(mesh, light));
  EXPECT_EQ(g.stats().cast.surfaces[int(SurfaceKind::ev_light_vertex)], 9);
  EXPECT_EQ(g.stats().cast.surfaces[int(SurfaceKind::ev_light_edge)], 9);
  const Agreement a = agreement(mesh, g, 2000, 5);
  EXPECT_EQ(a.same, a.points);
  EXPECT_LT(a.max_error, 1e-9);
}

class EvOnlyScene : public ::testing::TestWithParam<std::string> {};

TEST_P(EvOnlyScene, RegionStructureAndIrradianceEqualBruteForce) {
  // Scenes whose graph is complete (mostly EV wedges: axis-aligned boxes parallel to the
  // light, one occluder, or separated ones; a few EEE surfaces on the Cornell box and
  // vertex_on_ev_plane — whose last 3% of structure mismatches were zero-area antennas the
  // Boolean operations leave along the horizon): at 1000 random points per light, the
  // region's structure is the brute-force structure, and F through the graph equals the
  // brute force to 1e-9 of the unoccluded F.
  const Scene scene = committed(GetParam());
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const AspectGraph g(scene.mesh, scene.lights[k].polygon);
    const Agreement a = agreement(scene.mesh, g, 1000, 11 + k);
    EXPECT_EQ(a.same, a.points) << "light " << k;
    EXPECT_LT(a.max_error, 1e-9) << "light " << k;
    std::printf("  %s light %zu: %zu curves, %zu regions, %d/%d points agree, max error %.2g\n", GetParam().c_str(), k,
                g.curves().size(), g.regions().size(), a.same, a.points, a.max_error);
  }
}

INSTANTIATE_TEST_SUITE_P(CommittedScenes, EvOnlyScene,
                         ::testing::Values("single_occluder.gltf", "two_lights.gltf", "hard/edge_in_light_plane.gltf",
                                           "hard/offset_1e4.gltf", "hard/receiver_coplanar_with_light.gltf",
                                           "hard/sliver.gltf", "hard/t_junctions.gltf", "hard/parallel_edges.gltf",
                                           "hard/touching_light_plane.gltf", "hard/vertex_on_ev_plane.gltf", "cornell.gltf",
                                           "boxes_on_floor.glb"),
                         [](const auto& info) {
                           std::string n = fs::path(info.param).stem().string();
                           return info.param.find("hard/") == 0 ? "hard_" + n : n;
                         });

TEST(AspectGraph, SkewBarsAgreeOutsideTheChordBand) {
  // Skew bars: thousands of EEE surfaces (light edge + two bar edges, three bar edges) whose
  // curves are polylines within the chord tolerance (1e-6 × diagonal) of their conics, runs
  // that pass over a bar's edge and down its side face, runs that leave a face a graze
  // short of its edge, scene vertices on the bars' own planes. Through the graph as the
  // renders use it (structures by the traversal), at 1000 random points: every point
  // farther than the chord band from every EEE curve has the brute-force structure and F
  // within 1e-9 of the unoccluded F. Measured: 1000/1000 outside the band, all agree, max
  // error 3.1e-14.
  const Scene scene = committed("skew_bars.gltf");
  const AspectIrradiance aspect(scene.mesh, scene.lights);
  const AspectGraph& g = aspect.graph(0);
  const OccluderSet occ(scene.mesh, g.light());
  int points = 0, in_band = 0, same = 0, same_f = 0;
  double max_error = 0;
  for (const auto& [p, f] : tools::random_lit_points(scene.mesh, g, 1000, 17)) {
    const Face& face = scene.mesh.faces[f];
    const int r = g.locate(f, p);
    ASSERT_GE(r, 0);
    ++points;
    if (g.distance_to_eee_curves(f, p) <= g.chord_band()) { ++in_band; continue; }
    const Backprojection bp = occ.backprojection(p, face.normal, f);
    const Structure& retrieved = aspect.traversal(0)->materialized(r);
    const bool s = structure_of(bp) == retrieved;
    same += s;
    const double full = form_factor(p, face.normal, g.light().loops);
    const double err = std::fabs(aspect.form_factor(0, p, face.normal, f) - form_factor(p, face.normal, bp.rings)) / full;
    same_f += err <= 1e-9;
    max_error = std::max(max_error, err);
    EXPECT_TRUE(s) << "face " << f << " region " << r << ": " << to_string(retrieved) << " vs "
                   << to_string(structure_of(bp));
  }
  std::printf("  skew_bars: %zu curves, %zu regions, chord band %.3g: %d of %d points in it; outside, structure "
              "equal at %d, F within 1e-9 at %d, max error %.2g of the unoccluded F\n",
              g.curves().size(), g.regions().size(), g.chord_band(), in_band, points, same, same_f, max_error);
  EXPECT_EQ(same_f, points - in_band);
  EXPECT_LE(in_band, points / 100);
}

namespace {

/// A 4 × 4 floor (y = 0, up), a 0.6-wide box from y = bottom to 0.3 standing on or through
/// it, and a 0.5 m square light at y = 2 facing down.
Polyhedra box_through_floor(double bottom) {
  TriangleSoup s;
  add_quad(s, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, 0);  // floor, up
  const double X = 0.3, y0 = bottom, y1 = 0.3;
  auto V = [](double x, double y, double z) { return Vec3{x, y, z}; };
  add_quad(s, V(-X, y1, -X), V(-X, y1, X), V(X, y1, X), V(X, y1, -X), 0);  // top
  add_quad(s, V(-X, y0, -X), V(X, y0, -X), V(X, y0, X), V(-X, y0, X), 0);  // bottom
  add_quad(s, V(-X, y0, X), V(X, y0, X), V(X, y1, X), V(-X, y1, X), 0);    // +z
  add_quad(s, V(X, y0, -X), V(-X, y0, -X), V(-X, y1, -X), V(X, y1, -X), 0);  // -z
  add_quad(s, V(X, y0, X), V(X, y0, -X), V(X, y1, -X), V(X, y1, X), 0);    // +x
  add_quad(s, V(-X, y0, -X), V(-X, y0, X), V(-X, y1, X), V(-X, y1, -X), 0);  // -x
  add_quad(s, {-0.25, 2, -0.25}, {0.25, 2, -0.25}, {0.25, 2, 0.25}, {-0.25, 2, 0.25}, 1);  // light, down
  return build_polyhedra(s);
}

/// The light of box_through_floor: the face facing down at y = 2.
int light_of_box_through_floor(const Polyhedra& mesh) {
  for (int f = 0; f < int(mesh.faces.size()); ++f)
    if (mesh.faces[f].normal.y < -0.5 && mesh.faces[f].offset < -1) return f;
  ADD_FAILURE() << "no light";
  return 0;
}

}  // namespace

TEST(AspectGraph, BoxSunkIntoTheFloorGivesFaceCrossings) {
  // A box pushed 0.2 into the floor (its solids interpenetrate) under a square light. Where
  // its four sides pass through the floor, the floor's points inside the footprint are in
  // the box and dark; the sides' points below the floor are dark too — D0 curves that no
  // EV or EEE surface gives (the box's bottom edges are under the floor and touch nothing).
  // Derived: the floor receives 4 crossing faces (the sides) and each side receives the
  // floor: 8 (receiver, crossing face) pairs, each on the line y = 0; every point agrees
  // with the brute force.
  const Polyhedra mesh = box_through_floor(-0.2);
  const AspectGraph g(mesh, make_light_polygon(mesh, light_of_box_through_floor(mesh)));
  std::set<std::pair<int, int>> pairs;
  for (const Curve& c : g.curves()) {
    if (c.kind != SurfaceKind::face_crossing) continue;
    EXPECT_EQ(c.order, Order::d0);
    EXPECT_NEAR(c.a.y, 0, 1e-12);
    EXPECT_NEAR(c.b.y, 0, 1e-12);
    pairs.insert({c.face, c.generators[0].id});
  }
  EXPECT_EQ(pairs.size(), 8u);
  EXPECT_EQ(g.stats().cast.surfaces[int(SurfaceKind::face_crossing)], 8);
  const Agreement a = agreement(mesh, g, 1000, 9);
  EXPECT_EQ(a.same, a.points);
  EXPECT_LT(a.max_error, 1e-9);
}

TEST(AspectGraph, BoxARoundingIntoTheFloorRestsOnIt) {
  // The same box with its bottom 1e-12 under the floor (~2e-13 of the diagonal: what the
  // roundings of a node matrix that moves a scene 1e4 away leave of a box resting on a
  // floor). Its sides reach below the floor by less than the 1e-9 × diagonal band in which
  // a face lies on a plane, so they rest on it: no face crossings (each would run ~1e-12
  // from the footprint's contact curves and split the discontinuity mesh into slivers),
  // and the graph still equals the brute force.
  const Polyhedra mesh = box_through_floor(-1e-12);
  const AspectGraph g(mesh, make_light_polygon(mesh, light_of_box_through_floor(mesh)));
  EXPECT_EQ(g.stats().cast.surfaces[int(SurfaceKind::face_crossing)], 0);
  const Agreement a = agreement(mesh, g, 1000, 9);
  EXPECT_EQ(a.same, a.points);
  EXPECT_LT(a.max_error, 1e-9);
}

TEST(AspectGraph, NoSpuriousCurvesBetweenRegions) {
  // Regions on either side of an arrangement edge have different structures: a curve that
  // changes nothing would be a spurious surface (or two regions that should be one).
  for (const char* name : {"single_occluder.gltf", "two_lights.gltf", "hard/sliver.gltf", "hard/t_junctions.gltf"}) {
    const Scene scene = committed(name);
    for (size_t k = 0; k < scene.lights.size(); ++k) {
      const AspectGraph g(scene.mesh, scene.lights[k].polygon);
      int same = 0;
      const auto pairs = g.neighbours();
      for (const auto& [a, b] : pairs) same += g.region(a).structure == g.region(b).structure;
      EXPECT_EQ(same, 0) << name << " light " << k << ": " << same << " of " << pairs.size()
                         << " neighbouring region pairs have equal structures";
    }
  }
}

TEST(AspectGraph, EveryHardSceneBuildsWithoutNaN) {
  // All committed scenes: valid arrangements (every lit face has at least one region), no
  // NaN in any curve or sample point, and the region structures equal the brute force at
  // 500 random points per light (measured: 100% on every scene and light; the points are
  // seeded, and none of them lies in skew_bars' chord band).
  std::vector<std::string> all;
  for (const char* dir : {"scenes", "scenes/hard"})
    for (const auto& e : fs::directory_iterator(fs::path(PENUMBRA_SOURCE_DIR) / dir))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") all.push_back(e.path().string());
  std::sort(all.begin(), all.end());
  for (const auto& path : all) {
    const Scene scene = load_gltf(path);
    for (size_t k = 0; k < scene.lights.size(); ++k) {
      const AspectGraph g(scene.mesh, scene.lights[k].polygon);
      for (const Curve& c : g.curves()) ASSERT_TRUE(is_finite(c.a) && is_finite(c.b)) << path;
      std::vector<int> per_face(scene.mesh.faces.size(), 0);
      for (const Region& r : g.regions()) {
        ASSERT_TRUE(is_finite(r.sample)) << path;
        ++per_face[r.face];
      }
      for (int f = 0; f < int(scene.mesh.faces.size()); ++f)
        if (g.lit(f)) {
          EXPECT_GT(per_face[f], 0) << path << " face " << f;
        }
      const Agreement a = agreement(scene.mesh, g, 500, 21 + k);
      std::printf("  %-50s light %zu: %4zu curves %5zu regions, structure agrees at %5.1f%% of %d points\n",
                  fs::relative(path, PENUMBRA_SOURCE_DIR).c_str(), k, g.curves().size(), g.regions().size(),
                  100.0 * a.same / std::max(1, a.points), a.points);
      EXPECT_EQ(a.points, 500) << path;
      EXPECT_EQ(a.same, a.points) << path << " light " << k;
    }
  }
}
