// The output-sensitive construction (aspect/sweep.hpp) against the reference construction
// (every candidate surface cast): the same surfaces by generating features and kind, the
// same curves bit for bit, hence the same regions and structures; irradiance through the
// swept graph against the brute force.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/aspect/face_crossings.hpp"
#include "penumbra/aspect/sweep.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/box_stack.hpp"
#include "penumbra/renderer/geodesic_sphere.hpp"
#include "penumbra/renderer/random_boxes.hpp"
#include "penumbra/renderer/random_crowd.hpp"
#include "../tools/lit_points.hpp"

using namespace penumbra;

namespace {

Scene committed(const std::string& name) { return load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + name); }

using SurfaceKey = std::tuple<SurfaceKind, std::array<Feature, 3>, int>;

std::set<SurfaceKey> surfaces_of(const std::vector<Curve>& curves) {
  std::set<SurfaceKey> out;
  for (const Curve& c : curves) out.insert({c.kind, c.generators, c.generator_count});
  return out;
}

std::string describe(const SurfaceKey& k) {
  std::string s = to_string(std::get<0>(k));
  for (int i = 0; i < std::get<2>(k); ++i) {
    s += ' ';  // appended in two steps: GCC 12 warns (-Wrestrict, falsely) on " " + std::string
    s += to_string(std::get<1>(k)[i]);
  }
  return s;
}

std::vector<Curve> reference_curves(const Polyhedra& mesh, const LightPolygon& light, CastStats* st = nullptr) {
  std::vector<Curve> curves = cast_ev_surfaces(mesh, light, st);
  const auto eee = cast_eee_surfaces(mesh, light, {}, st);
  curves.insert(curves.end(), eee.begin(), eee.end());
  const auto crossings = cast_face_crossings(mesh, light, st);
  curves.insert(curves.end(), crossings.begin(), crossings.end());
  return curves;
}

bool same_curve(const Curve& x, const Curve& y) {
  return x.face == y.face && x.kind == y.kind && x.order == y.order && x.generators == y.generators &&
         x.generator_count == y.generator_count && x.a.x == y.a.x && x.a.y == y.a.y && x.a.z == y.a.z &&
         x.b.x == y.b.x && x.b.y == y.b.y && x.b.z == y.b.z;
}

// Missing and extra surfaces of the sweep against the reference, and whether the curve
// lists are identical; prints up to 10 differences.
struct Comparison {
  size_t reference = 0, swept = 0, missing = 0, extra = 0;
  bool identical_curves = false;
  std::string detail;
};

Comparison compare(const Polyhedra& mesh, const LightPolygon& light) {
  CastStats rs, ss;
  SweepStats sw;
  const auto ref = reference_curves(mesh, light, &rs);
  const auto swept = cast_swept_surfaces(mesh, light, {}, &ss, &sw);
  const auto a = surfaces_of(ref), b = surfaces_of(swept);
  Comparison c;
  c.reference = a.size();
  c.swept = b.size();
  std::ostringstream os;
  int shown = 0;
  for (const auto& k : a)
    if (!b.count(k)) { ++c.missing; if (shown++ < 10) os << "  missing " << describe(k) << "\n"; }
  for (const auto& k : b)
    if (!a.count(k)) { ++c.extra; if (shown++ < 10) os << "  extra " << describe(k) << "\n"; }
  c.identical_curves = ref.size() == swept.size();
  for (size_t i = 0; c.identical_curves && i < ref.size(); ++i) c.identical_curves = same_curve(ref[i], swept[i]);
  if (!c.identical_curves) {
    size_t i = 0;
    while (i < std::min(ref.size(), swept.size()) && same_curve(ref[i], swept[i])) ++i;
    os << "  curves: reference " << ref.size() << ", swept " << swept.size() << "; first difference at " << i;
    for (const auto* list : {&ref, &swept})
      if (i < list->size()) {
        const Curve& x = (*list)[i];
        os << (list == &ref ? "\n  reference: " : "\n  swept: ") << describe({x.kind, x.generators, x.generator_count})
           << " face " << x.face << " (" << x.a.x << " " << x.a.y << " " << x.a.z << ")-(" << x.b.x << " " << x.b.y << " "
           << x.b.z << ")";
      }
    os << "\n";
  }
  c.detail = os.str();
  return c;
}

void expect_identical(const Scene& scene, const std::string& name) {
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const Comparison c = compare(scene.mesh, scene.lights[k].polygon);
    EXPECT_EQ(c.missing, 0u) << name << " light " << k << ": " << c.reference << " surfaces, " << c.swept << " swept\n"
                             << c.detail;
    EXPECT_EQ(c.extra, 0u) << name << " light " << k << "\n" << c.detail;
    EXPECT_TRUE(c.identical_curves) << name << " light " << k << "\n" << c.detail;
  }
}

}  // namespace

class SweepCommitted : public ::testing::TestWithParam<std::string> {};

TEST_P(SweepCommitted, SameSurfacesAndCurvesAsReference) {
  expect_identical(committed(GetParam()), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Scenes, SweepCommitted,
                         ::testing::Values("cornell.gltf", "single_occluder.gltf", "boxes_on_floor.glb", "two_lights.gltf",
                                           "skew_bars.gltf", "floor_box_bar.gltf", "hard/edge_in_light_plane.gltf",
                                           "hard/offset_1e4.gltf", "hard/parallel_edges.gltf",
                                           "hard/receiver_coplanar_with_light.gltf", "hard/sliver.gltf",
                                           "hard/t_junctions.gltf", "hard/tilted_light.gltf",
                                           "hard/touching_light_plane.gltf", "hard/vertex_on_ev_plane.gltf",
                                           "hard/face_edge_on_corner.gltf", "hard/face_edge_on_hole.gltf",
                                           "hard/partly_shared_edge.gltf", "hard/contact_sliver.gltf",
                                           "hard/eee_across_merged_face.gltf", "hard/face_edge_on_chain.gltf",
                                           "open/flap_on_light.gltf", "hard/shared_edge_boxes.gltf"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

// (boxes, seed, surfaces the sweep is known to miss): 0 means identical to the reference,
// curves bit for bit; otherwise a ratchet (no extra surface, at most that many missing).
// 80 boxes seed 1 guards the EEE caster's rule that a line through a scene edge between
// σ and the generators, not between that edge's two faces, is blocked: ⟨LE0, E587, E782⟩
// had one 2e-8-long reference curve on the floor under a box, whose critical line ran
// inside the box through E587 and out of it exactly through one of its edges (the brute
// force sees nothing of σ on either side of that curve; the sweep never named it); seed 2
// had 8 more such curves.
class SweepRandomBoxes : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(SweepRandomBoxes, SameSurfacesAsReference) {
  const auto [n, seed, known_missing] = GetParam();
  const Scene scene = random_boxes(n, uint64_t(seed));
  const std::string name = "random boxes " + std::to_string(n) + " seed " + std::to_string(seed);
  if (known_missing == 0) {
    expect_identical(scene, name);
    return;
  }
  const Comparison c = compare(scene.mesh, scene.lights[0].polygon);
  EXPECT_EQ(c.extra, 0u) << name << "\n" << c.detail;
  EXPECT_LE(c.missing, size_t(known_missing)) << name << "\n" << c.detail;
}

INSTANTIATE_TEST_SUITE_P(Boxes, SweepRandomBoxes,
                         ::testing::Values(std::tuple{10, 1, 0}, std::tuple{10, 2, 0}, std::tuple{10, 3, 0},
                                           std::tuple{20, 1, 0}, std::tuple{20, 2, 0}, std::tuple{20, 3, 0},
                                           std::tuple{40, 1, 0}, std::tuple{40, 2, 0}, std::tuple{40, 3, 0},
                                           std::tuple{80, 1, 0}, std::tuple{80, 2, 0}));

// Random crowds (renderer/random_crowd.hpp: boxes turned about random axes, touching and
// cutting through each other, partners sharing an edge, a face or a corner): identical to the
// reference, curves bit for bit, at 10 boxes (seeds 1–3) and 20 (seeds 1–4). Larger crowds
// are not identical (docs/sweep.md: the reference casts surfaces of edges two boxes share,
// which bound nothing, and keeps 1e-8-long EEE curves its graze tolerance lets through).
class SweepRandomCrowd : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(SweepRandomCrowd, SameSurfacesAndCurvesAsReference) {
  const auto [n, seed] = GetParam();
  expect_identical(random_crowd(n, uint64_t(seed)), "random crowd " + std::to_string(n) + " seed " + std::to_string(seed));
}

INSTANTIATE_TEST_SUITE_P(Crowds, SweepRandomCrowd,
                         ::testing::Values(std::tuple{10, 1}, std::tuple{10, 2}, std::tuple{10, 3}, std::tuple{20, 1},
                                           std::tuple{20, 2}, std::tuple{20, 3}, std::tuple{20, 4}));

// Box stacks (the benchmark's scene, small): layers of axis-aligned boxes, whose faces
// share planes across boxes. (k, layers, surfaces the sweep is known to miss).
class SweepBoxStack : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(SweepBoxStack, SameSurfacesAsReference) {
  const auto [k, layers, known_missing] = GetParam();
  const Scene scene = box_stack(k, layers);
  const std::string name = "box stack " + std::to_string(k) + "x" + std::to_string(k) + "x" + std::to_string(layers);
  const Comparison c = compare(scene.mesh, scene.lights[0].polygon);
  EXPECT_EQ(c.extra, 0u) << name << "\n" << c.detail;
  EXPECT_LE(c.missing, size_t(known_missing)) << name << ": " << c.reference << " surfaces\n" << c.detail;
  if (known_missing == 0) {
    EXPECT_TRUE(c.identical_curves) << name << "\n" << c.detail;
  }
}

INSTANTIATE_TEST_SUITE_P(Stacks, SweepBoxStack,
                         ::testing::Values(std::tuple{3, 2, 0}, std::tuple{4, 2, 0}, std::tuple{6, 2, 0}));

// A plane holding three parallel scene edges, each grazed, with solids on both sides
// (sweep_degenerate_planes.cpp): the corner of the 10 × 10 × 2 box stack, three boxes whose
// vertical edges lie in the plane x − z = 1/4. Without the rule the sweep misses the D1
// plane ⟨LE1, E18 ∥ E40⟩ and the EV fans ⟨E18, V28⟩ and ⟨E40, V9⟩ in it. The one surface
// it still misses is ⟨LE1, E10, E40⟩, the reference's 1.37e-8-long floor curve of a surface
// that is empty in exact arithmetic: from a point of E10 at ε from its end V10 the critical
// line pierces the upper-left box's bottom face 0.76 ε inside its edge x = −1.5 (rational
// arithmetic, docs/sweep.md), and the caster's graze tolerance (1e-9 × the diagonal) lets
// the lines within it through; B is the same 1e-10 × the diagonal away on either side.
TEST(SweepDegeneratePlanes, DiagonalBoxCorners) {
  const Scene scene = committed("hard/diagonal_box_corners.gltf");
  const auto& light = scene.lights[0].polygon;
  const auto ref = surfaces_of(reference_curves(scene.mesh, light));
  const auto swept = surfaces_of(cast_swept_surfaces(scene.mesh, light, {}));
  std::vector<std::string> missing, extra;
  for (const auto& k : ref)
    if (!swept.count(k)) missing.push_back(describe(k));
  for (const auto& k : swept)
    if (!ref.count(k)) extra.push_back(describe(k));
  EXPECT_TRUE(extra.empty()) << extra.front();
  for (const std::string& m : missing) EXPECT_EQ(m, "EEE light-edge LE1 E10 E40") << "missed";
}

// A walk's sample exactly on an event (sweep_edge_walk.cpp): three boxes of the 10 × 10 × 2
// box stack, where the lower box's top edge E13 has its midpoint — the walk's first sample
// — exactly on ⟨LV3, E40⟩ (σ's corner behind the upper box's vertical edge E40): there the
// triangle of σ seen past E40 between σ's edges 2 and 3 has shrunk to the corner, and B is
// empty with no events. The next round's cut at that point must not let the sample stand
// for the half where the triangle is: without that ⟨LE2, E13, E40⟩ (the triangle's vertex
// on σ's edge 2) is never named, a real surface (B changes across its curve, 2–4e-7 × the
// diagonal off its chords at every probe; sweep_diff --probe --scan). On the whole stack
// it was ⟨LE2, E718, E1912⟩.
TEST(SweepEdgeWalk, SampleOnAnEventStandsForNeitherSide) {
  expect_identical(committed("open/stack_edge_midpoint.gltf"), "open/stack_edge_midpoint");
}

// A collinear image that only touches a ring edge of B(x) at its end (sweep_backprojection.cpp):
// thirteen boxes of the 10 × 10 × 2 box stack's corner whose vertical edges lie in the planes
// x − z = ±1/4. On the whole stack, from a point of E1206 the ring edge along the plane's
// trace is labelled E1192 (the lowest segment holding it) and E2142's image ends at the vertex
// where σ's edge LE0 meets it; unless E2142 is attached to that ring edge the D1 plane ⟨LE0,
// E1206 ∥ E2142⟩ (and its mirror ⟨LE3, E1204 ∥ E2140⟩) is never named, a real surface (B
// changes across its curve). Here they are ⟨LE0, E54 ∥ E66⟩ and ⟨LE3, E52 ∥ E64⟩ (0.157 long
// on the floor). The misses left are five EEE light-edge surfaces whose reference curves are
// 1.0–1.4e-8 long (under 1e-8 × the diagonal), the reference's graze-tolerance curves
// (docs/sweep.md), like the stack's ⟨LE0, E1066, E1192⟩.
TEST(SweepBackprojection, TouchingCollinearImageNamesItsSurface) {
  const Scene scene = committed("open/stack_diagonal_touching_images.gltf");
  const auto& light = scene.lights[0].polygon;
  const auto ref_curves = reference_curves(scene.mesh, light);
  const auto ref = surfaces_of(ref_curves);
  const auto swept = surfaces_of(cast_swept_surfaces(scene.mesh, light, {}));
  const double diagonal = length(scene.mesh.bounds.diagonal());
  std::map<SurfaceKey, double> longest;
  for (const Curve& c : ref_curves) {
    double& l = longest[{c.kind, c.generators, c.generator_count}];
    l = std::max(l, length(c.b - c.a));
  }
  for (const auto& k : swept) EXPECT_TRUE(ref.count(k)) << "extra " << describe(k);
  int missing = 0;
  for (const auto& k : ref)
    if (!swept.count(k)) {
      ++missing;
      EXPECT_EQ(std::get<0>(k), SurfaceKind::eee_light_edge) << "missed " << describe(k);
      EXPECT_LT(longest[k], 1e-8 * diagonal) << "missed " << describe(k);
    }
  EXPECT_LE(missing, 5);
}

// A solid's corner on another solid's edge (hard/corner_on_edge_coplanar: box 16's corner V20
// on box 15's edge): from points of the lower boxes' edges, B has a vertex where box 15's
// edge and one of box 16's edges at V20 meet — V20's image — but the two generators share
// no vertex, so the walk named only the triple, not ⟨e, V20⟩. Without the rule the sweep
// misses the EV scene surfaces ⟨E35, V20⟩, ⟨E46, V20⟩, ⟨E48, V20⟩, ⟨E49, V20⟩, ⟨E52, V20⟩
// (floor curves 0.006–0.58 m long). What it still misses are five EEE light-edge surfaces
// whose only reference curves are 1.2–4.1e-8 long, at those EV curves' ends (the junction
// at V20's image; the same kind as hard/diagonal_box_corners' ⟨LE1, E10, E40⟩,
// docs/sweep.md): checked here as no EV surface missed and nothing longer than 1e-7.
TEST(SweepEdgeWalk, CornerOnAnotherSolidsEdgeNamesItsFans) {
  const Scene scene = committed("hard/corner_on_edge_coplanar.gltf");
  const auto& light = scene.lights[0].polygon;
  const auto ref_curves = reference_curves(scene.mesh, light);
  const auto swept = surfaces_of(cast_swept_surfaces(scene.mesh, light, {}));
  std::map<SurfaceKey, double> longest;
  for (const Curve& c : ref_curves) {
    double& l = longest[{c.kind, c.generators, c.generator_count}];
    l = std::max(l, length(c.b - c.a));
  }
  int missing = 0;
  for (const auto& [k, l] : longest) {
    if (swept.count(k)) continue;
    ++missing;
    EXPECT_EQ(std::get<0>(k), SurfaceKind::eee_light_edge) << "missed " << describe(k);
    EXPECT_LT(l, 1e-7) << "missed " << describe(k);
  }
  EXPECT_LE(missing, 5);
  for (const auto& k : swept) EXPECT_TRUE(longest.count(k)) << "extra " << describe(k);
}

// The lemma behind naming only opposite-side D1 pairs in a plane holding three or more
// parallel grazed edges (sweep_degenerate_planes.cpp, parallel_edge_plane_fans): seen from
// just off the plane, σ's part next to the plane's trace is bounded by at most one edge of
// each side. open/same_side_parallel_edges: bars whose corner edges lie in x = 0, two with
// their solids on −x (y = 2.25 and 1.75) and one on +x (y = 1, nearest the floor); every
// line of the plane from the floor to σ crosses all three. By the lemma the sliver opens
// on one side only, between the −x edge at y = 1.75 (the nearer −x edge) and the +x edge,
// and the −x edge at y = 2.25 bounds nothing there. Checked with the brute force at
// floor points 1e-6 × the diagonal either side of the plane; and the sweep names every
// surface of the reference there but two EEE curves 2.5e-8 long at the bars' ends (the
// tolerance kind of docs/sweep.md).
TEST(SweepDegeneratePlanes, SameSidePairBoundsNothingNextToThePlane) {
  const Scene scene = committed("open/same_side_parallel_edges.gltf");
  const Polyhedra& mesh = scene.mesh;
  const auto& light = scene.lights[0].polygon;
  // The plane's edges: along z, both ends at x = 0; by height.
  std::map<double, int> plane_edge;
  for (int e = 0; e < int(mesh.edges.size()); ++e) {
    const Vec3 p = mesh.vertices[mesh.edges[e].v0], q = mesh.vertices[mesh.edges[e].v1];
    if (p.x == 0 && q.x == 0 && p.y == q.y && std::fabs(p.z - q.z) > 3) plane_edge[p.y] = e;
  }
  ASSERT_EQ(plane_edge.size(), 3u);
  const int far_minus = plane_edge.at(2.25), near_minus = plane_edge.at(1.75), plus = plane_edge.at(1.0);
  const OccluderSet occ(mesh, light);
  const double delta = 1e-6 * mesh.diagonal();
  int sliver_sides[2] = {0, 0};
  for (double z : {-1.5, -0.75, 0.0, 0.75, 1.5})
    for (int side : {0, 1}) {
      const Vec3 w{side ? delta : -delta, 0, z};
      const Backprojection b = occ.backprojection(w, {0, 1, 0}, -1);
      for (const auto& ring : b.generators) {
        bool has_near = false, has_plus = false;
        for (const Generator& g : ring) {
          if (g.kind != Generator::Kind::scene_edge) continue;
          EXPECT_NE(g.id, far_minus) << "the farther -x edge bounds B at z = " << z << ", side " << side;
          has_near |= g.id == near_minus;
          has_plus |= g.id == plus;
        }
        if (has_near && has_plus) ++sliver_sides[side];
      }
    }
  // The sliver between the nearer −x edge and the +x edge opens on exactly one side.
  EXPECT_TRUE((sliver_sides[0] == 5 && sliver_sides[1] == 0) || (sliver_sides[0] == 0 && sliver_sides[1] == 5))
      << sliver_sides[0] << " " << sliver_sides[1];
  // The sweep against the reference there.
  const auto ref = surfaces_of(reference_curves(mesh, light));
  const auto swept = surfaces_of(cast_swept_surfaces(mesh, light, {}));
  int missing = 0;
  for (const auto& k : ref)
    if (!swept.count(k)) {
      ++missing;
      EXPECT_EQ(std::get<0>(k), SurfaceKind::eee_light_edge) << "missed " << describe(k);
    }
  EXPECT_LE(missing, 2);
  for (const auto& k : swept) EXPECT_TRUE(ref.count(k)) << "extra " << describe(k);
}

// A smooth model: a geodesic sphere (every edge convex, silhouettes that move at every
// vertex) on a floor, 82 and 322 faces: the same surfaces and curves bit for bit.
TEST(SweepSmoothModel, GeodesicSpheresSameAsReference) {
  for (int subdivisions : {1, 2})
    expect_identical(geodesic_sphere(subdivisions), "geodesic sphere " + std::to_string(subdivisions));
}

// The swept graph: the same regions and structures as the reference's, and irradiance at
// random points equal to the brute force within 1e-9 of the unoccluded value outside the
// chord band.
TEST(SweepGraph, RegionsAndIrradiance) {
  for (const std::string name : {"cornell.gltf", "boxes_on_floor.glb", "random boxes 20"}) {
    const Scene scene = name == "random boxes 20" ? random_boxes(20, 1) : committed(name);
    AspectGraphOptions ro, so;
    so.construction = Construction::sweep;
    const AspectGraph ref(scene.mesh, scene.lights[0].polygon, ro);
    const AspectGraph swept(scene.mesh, scene.lights[0].polygon, so);
    ASSERT_EQ(ref.regions().size(), swept.regions().size()) << name;
    for (size_t r = 0; r < ref.regions().size(); ++r)
      EXPECT_EQ(ref.region(int(r)).structure, swept.region(int(r)).structure) << name << " region " << r;
    const OccluderSet occ(scene.mesh, swept.light());
    int within = 0, counted = 0;
    for (const auto& [p, f] : tools::random_lit_points(scene.mesh, swept, 1000, 29)) {
      const Face& face = scene.mesh.faces[f];
      if (swept.distance_to_eee_curves(f, p) <= swept.chord_band()) continue;
      const double full = form_factor(p, face.normal, swept.light().loops);
      const double fb = form_factor(p, face.normal, occ.backprojection(p, face.normal, f).rings);
      const double fg = form_factor(p, face.normal, swept.visible_part(f, p, face.normal));
      ++counted;
      within += std::fabs(fg - fb) <= 1e-9 * full;
    }
    EXPECT_GT(counted, 900) << name;
    EXPECT_EQ(within, counted) << name;
  }
}


