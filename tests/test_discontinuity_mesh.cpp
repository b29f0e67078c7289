// The discontinuity-conforming mesh (radiosity/discontinuity_mesh.hpp) on every committed
// scene with the real curves of all its lights: element areas sum to each face's area,
// every curve runs along element edges, elements are CCW and non-degenerate, nodes are
// duplicated exactly along D0 curves, refinement reduces the interpolation error, the
// locator finds the element of random points, and the uniform mesh has about its target
// count. Plus hand-made degenerate curves on a unit square.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <tuple>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/aspect/winding.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/gltf_loader.hpp"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

double luminance(Rgb e) { return 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b; }

// A scene, its aspect graphs, the curves of all lights, and the light function.
struct Lit {
  std::string name;
  Scene scene;
  std::unique_ptr<AspectIrradiance> aspect;
  std::vector<Curve> curves;
  std::function<double(int, Vec3)> light;
};

// Every committed scene (MESH_SCENE=<file name> restricts the list, for debugging one).
std::vector<std::string> scene_paths() {
  const fs::path dir = fs::path(PENUMBRA_SOURCE_DIR) / "scenes";
  std::vector<std::string> out;
  for (const fs::path& d : {dir, dir / "hard"})
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb")
        if (!std::getenv("MESH_SCENE") || e.path().filename() == std::getenv("MESH_SCENE")) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

const Lit& lit(const std::string& path) {
  static std::map<std::string, std::unique_ptr<Lit>> cache;
  auto& slot = cache[path];
  if (!slot) {
    slot = std::make_unique<Lit>();
    Lit& l = *slot;
    l.name = fs::relative(path, fs::path(PENUMBRA_SOURCE_DIR) / "scenes").string();
    l.scene = load_gltf(path);
    l.aspect = std::make_unique<AspectIrradiance>(l.scene.mesh, l.scene.lights);
    for (size_t k = 0; k < l.aspect->light_count(); ++k) {
      const auto& c = l.aspect->graph(k).curves();
      l.curves.insert(l.curves.end(), c.begin(), c.end());
    }
    const Lit* self = &l;
    l.light = [self](int face, Vec3 p) {
      return luminance(self->aspect->irradiance(p, self->scene.mesh.faces[face].normal, face));
    };
  }
  return *slot;
}

const std::string& cornell() {
  static const std::string p = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/cornell.gltf";
  return p;
}

// Meshes per scene, built once for the structural tests.
const DiscontinuityMesh& mesh_of(const std::string& path) {
  static std::map<std::string, DiscontinuityMesh> cache;
  auto it = cache.find(path);
  if (it == cache.end()) {
    const Lit& l = lit(path);
    MeshParams p;
    p.max_elements = 6000;
    it = cache.emplace(path, build_discontinuity_mesh(l.scene.mesh, l.curves, l.light, p)).first;
    const MeshStats& s = it->second.stats;
    std::printf("%-36s curves %6zu  elements %6zu  nodes %6zu  constraints %6zu  d0-dup %4zu  steps %6zu  "
                "evals %7zu  dropped %zu (area %.2g)  est.err %.4f\n",
                l.name.c_str(), l.curves.size(), s.elements, s.nodes, s.constraint_segments,
                s.d0_duplicated_nodes, s.refinement_steps, s.light_evaluations, s.dropped_elements,
                s.dropped_area, s.max_error_estimate);
  }
  return it->second;
}

// Random points on a face, uniform by area, from its welded input triangles.
Vec3 random_point(const Polyhedra& mesh, int f, std::mt19937_64& rng) {
  const Face& face = mesh.faces[f];
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> cum;
  double total = 0;
  for (const auto& t : face.triangles) {
    total += length(cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]));
    cum.push_back(total);
  }
  const size_t k = std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin();
  const auto& t = face.triangles[std::min(k, face.triangles.size() - 1)];
  double b1 = u(rng), b2 = u(rng);
  if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
  return (1 - b1 - b2) * mesh.vertices[t[0]] + b1 * mesh.vertices[t[1]] + b2 * mesh.vertices[t[2]];
}

double point_segment_distance(Vec3 p, Vec3 a, Vec3 b, double* param = nullptr) {
  const Vec3 d = b - a;
  const double l2 = dot(d, d);
  const double t = l2 > 0 ? std::clamp(dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  if (param) *param = l2 > 0 ? dot(p - a, d) / l2 : 0.0;
  return length(p - (a + t * d));
}

// Distance from p to the boundary of face f, and whether p is inside (winding in 2D).
double boundary_distance(const Polyhedra& mesh, int f, Vec3 p) {
  double d = INFINITY;
  for (const auto& loop : mesh.faces[f].loops)
    for (size_t i = 0; i < loop.size(); ++i)
      d = std::min(d, point_segment_distance(p, mesh.vertices[loop[i]], mesh.vertices[loop[(i + 1) % loop.size()]]));
  return d;
}
bool inside_face(const Polyhedra& mesh, int f, Vec3 p) {
  const FaceFrame fr = FaceFrame::of(mesh, f);
  const Vec2 q = fr.to2(p);
  int winding = 0;
  for (const auto& loop : mesh.faces[f].loops)
    for (size_t i = 0; i < loop.size(); ++i)
      winding += winding_crossing(fr.to2(mesh.vertices[loop[i]]), fr.to2(mesh.vertices[loop[(i + 1) % loop.size()]]), q);
  return winding != 0;
}

// Max and 99th-percentile relative error of linear interpolation of the light over the mesh
// at random points (area-weighted over the whole scene) against the brute force
// (DirectIrradianceOracle), relative to the largest light value met. Node values are the
// light at node_sample_point (just inside each element, so D0 nodes take their side's
// limit), which is what a solver storing the direct light per node interpolates.
struct InterpolationError {
  double max = 0, p99 = 0, mean = 0;
};
InterpolationError interpolation_error(const Lit& l, const DiscontinuityMesh& dm, int samples, uint64_t seed) {
  const Polyhedra& mesh = l.scene.mesh;
  const MeshLocator loc(mesh, dm);
  const DirectIrradianceOracle brute(mesh, l.scene.lights);
  std::mt19937_64 rng(seed);
  std::vector<double> area_cum;
  double total = 0;
  for (const Face& f : mesh.faces) area_cum.push_back(total += f.area);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::pair<int, Vec3>> points;
  for (int s = 0; s < samples; ++s) {
    const int f = int(std::lower_bound(area_cum.begin(), area_cum.end(), u(rng) * total) - area_cum.begin());
    points.push_back({f, random_point(mesh, f, rng)});
  }
  std::vector<double> truth(points.size(), -1), error(points.size(), 0);
  tbb::parallel_for(size_t(0), points.size(), [&](size_t s) {
    const auto [f, p] = points[s];
    std::array<double, 3> b;
    const int e = loc.locate(f, p, b);
    if (e < 0) return;
    double interp = 0;
    for (int i = 0; i < 3; ++i) interp += b[i] * l.light(f, node_sample_point(dm, e, i));
    truth[s] = luminance(brute.irradiance(p, mesh.faces[f].normal, f));
    error[s] = std::fabs(interp - truth[s]);
  });
  std::vector<double> errors;
  double scale = 0;
  for (size_t s = 0; s < points.size(); ++s)
    if (truth[s] >= 0) {
      scale = std::max(scale, truth[s]);
      errors.push_back(error[s]);
    }
  InterpolationError r;
  if (errors.empty() || scale <= 0) return r;
  for (double& e : errors) { e /= scale; r.mean += e / double(errors.size()); }
  std::sort(errors.begin(), errors.end());
  r.max = errors.back();
  r.p99 = errors[size_t(0.99 * double(errors.size() - 1))];
  return r;
}

}  // namespace

// (1) Per face, the elements tile the face: their areas (and the 3D areas of their node
// triangles) sum to the face's area to 1e-9 relative, on every committed scene.
TEST(DiscontinuityMesh, ElementAreasSumToFaceAreaOnEveryScene) {
  for (const std::string& path : scene_paths()) {
    const Lit& l = lit(path);
    const DiscontinuityMesh& dm = mesh_of(path);
    ASSERT_EQ(dm.face_elements.size(), l.scene.mesh.faces.size()) << l.name;
    for (size_t f = 0; f < l.scene.mesh.faces.size(); ++f) {
      const Face& face = l.scene.mesh.faces[f];
      double sum = 0, sum3 = 0;
      for (int e : dm.face_elements[f]) {
        const MeshElement& el = dm.elements[e];
        sum += el.area;
        const Vec3 a = dm.nodes[el.nodes[0]].position, b = dm.nodes[el.nodes[1]].position, c = dm.nodes[el.nodes[2]].position;
        sum3 += 0.5 * dot(cross(b - a, c - a), face.normal);
      }
      EXPECT_GT(dm.face_elements[f].size(), 0u) << l.name << " face " << f << " has no elements";
      EXPECT_NEAR(sum, face.area, 1e-9 * face.area) << l.name << " face " << f;
      EXPECT_NEAR(sum3, face.area, 1e-9 * face.area) << l.name << " face " << f;
    }
  }
}

// (3) No element has non-positive area; every one is CCW about its face's normal (in 3D,
// from its nodes' positions), its nodes belong to its face, and it is listed under its face.
TEST(DiscontinuityMesh, ElementsArePositiveAndCounterClockwise) {
  for (const std::string& path : scene_paths()) {
    const Lit& l = lit(path);
    const DiscontinuityMesh& dm = mesh_of(path);
    std::vector<int> listed(dm.elements.size(), -1);
    for (size_t f = 0; f < dm.face_elements.size(); ++f)
      for (int e : dm.face_elements[f]) listed[e] = int(f);
    int bad = 0;
    for (size_t e = 0; e < dm.elements.size(); ++e) {
      const MeshElement& el = dm.elements[e];
      const Face& face = l.scene.mesh.faces[el.face];
      const Vec3 a = dm.nodes[el.nodes[0]].position, b = dm.nodes[el.nodes[1]].position, c = dm.nodes[el.nodes[2]].position;
      const double a3 = 0.5 * dot(cross(b - a, c - a), face.normal);
      bad += !(el.area > 0) || !(a3 > 0) || listed[e] != el.face;
      for (int n : el.nodes) bad += dm.nodes[n].face != el.face;
      // Below the stated drop tolerance an element would have been dropped.
      bad += el.area < 1e-12 * face.area;
    }
    EXPECT_EQ(bad, 0) << l.name;
    EXPECT_EQ(dm.stats.elements, dm.elements.size());
    EXPECT_EQ(dm.stats.nodes, dm.nodes.size());
    EXPECT_LE(dm.stats.dropped_area, 1e-9 * length(l.scene.mesh.bounds.diagonal()) * length(l.scene.mesh.bounds.diagonal()));
  }
}

// (2) Every curve, clipped to its face, runs along element edges: points along it (away from
// the face boundary by 1e-6 × diagonal) lie within 1e-8 × diagonal of an edge of the element
// the locator puts them in.
TEST(DiscontinuityMesh, CurvesAreCoveredByElementEdges) {
  for (const std::string& path : scene_paths()) {
    const Lit& l = lit(path);
    const Polyhedra& mesh = l.scene.mesh;
    const DiscontinuityMesh& dm = mesh_of(path);
    const MeshLocator loc(mesh, dm);
    const double diag = mesh.diagonal();
    int samples = 0, missed = 0;
    double worst = 0;
    for (const Curve& c : l.curves)
      for (int k = 0; k < 16; ++k) {
        const Vec3 p = c.a + ((k + 0.5) / 16) * (c.b - c.a);
        if (boundary_distance(mesh, c.face, p) < 1e-6 * diag || !inside_face(mesh, c.face, p)) continue;
        std::array<double, 3> b;
        const int e = loc.locate(c.face, p, b);
        ASSERT_GE(e, 0);
        const MeshElement& el = dm.elements[e];
        double d = INFINITY;
        for (int i = 0; i < 3; ++i)
          d = std::min(d, point_segment_distance(p, dm.nodes[el.nodes[i]].position, dm.nodes[el.nodes[(i + 1) % 3]].position));
        ++samples;
        worst = std::max(worst, d / diag);
        missed += d > 1e-8 * diag;
        if (d > 1e-8 * diag && std::getenv("MESH_DEBUG"))
          std::printf("miss %s face %d order %s kind %s a (%g %g %g) b (%g %g %g) t %.3f d %g elem %d\n", l.name.c_str(),
                      c.face, to_string(c.order), to_string(c.kind), c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z,
                      (k + 0.5) / 16, d, e);
        if (d > 1e-8 * diag && std::getenv("MESH_DEBUG")) {
          double bd = INFINITY;
          for (int e2 : dm.face_elements[c.face]) {
            const MeshElement& el2 = dm.elements[e2];
            for (int i = 0; i < 3; ++i)
              bd = std::min(bd, point_segment_distance(p, dm.nodes[el2.nodes[i]].position, dm.nodes[el2.nodes[(i + 1) % 3]].position));
          }
          std::printf("   brute force nearest edge %g; bary %g %g %g\n", bd, b[0], b[1], b[2]);
        }
      }
    EXPECT_EQ(missed, 0) << l.name << ": " << missed << " of " << samples << " curve points off every edge (worst "
                         << worst << " × diagonal)";
  }
}

// (4) Nodes are duplicated exactly along D0 curves: on boxes_on_floor and the Cornell box,
// the floor nodes on the contact outline come one per side that has elements there (two,
// unless one side's elements at the node were dropped as slivers), and nodes on D1/D2
// curves (away from D0 curves and face boundaries) are single.
TEST(DiscontinuityMesh, NodesDuplicatedExactlyAlongD0Curves) {
  for (const char* name : {"boxes_on_floor.glb", "cornell.gltf"}) {
    const std::string path = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + name;
    const Lit& l = lit(path);
    const Polyhedra& mesh = l.scene.mesh;
    const DiscontinuityMesh& dm = mesh_of(path);
    const double diag = mesh.diagonal(), tol = 1e-9 * diag;
    std::map<std::tuple<int, double, double, double>, int> count;
    for (const MeshNode& n : dm.nodes) ++count[{n.face, n.position.x, n.position.y, n.position.z}];
    // The elements around each position (all copies of a node together).
    std::map<std::tuple<int, double, double, double>, std::vector<int>> around;
    for (size_t e = 0; e < dm.elements.size(); ++e)
      for (int v : dm.elements[e].nodes) {
        const MeshNode& n = dm.nodes[v];
        around[{n.face, n.position.x, n.position.y, n.position.z}].push_back(int(e));
      }
    std::vector<std::vector<const Curve*>> d0(mesh.faces.size());
    int d0_curves = 0;
    for (const Curve& c : l.curves)
      if (c.order == Order::d0) {
        d0[c.face].push_back(&c);
        ++d0_curves;
        if (std::getenv("MESH_DEBUG"))
          std::printf("D0 %s face %d %s (%.9g %.9g %.9g) (%.9g %.9g %.9g)\n", name, c.face, to_string(c.kind), c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z);
      }
    EXPECT_GT(d0_curves, 0) << name << ": no contact curves";
    // Inside one contact line (at least 1e-6 × diagonal from every D0 curve's end points,
    // so corners and junctions of contact lines, where end points meet a few roundings
    // apart, are left out and counted, and likewise from any other node: three curves
    // crossing at one point in theory cross pairwise a few roundings apart, and of those
    // vertices only the ones on the D0 line itself are on it) a node has exactly two copies, one per side; on
    // D1/D2 curves at least 1e-6 × diagonal from every D0 curve, exactly one.
    int pairs = 0, not_pairs = 0, one_sided = 0, singles = 0, not_singles = 0, junctions = 0;
    const double away = 1e-6 * diag;
    for (const MeshNode& n : dm.nodes) {
      if (boundary_distance(mesh, n.face, n.position) < away) continue;
      const int k = count[{n.face, n.position.x, n.position.y, n.position.z}];
      bool inside_line = false, near_end = false, near_d0 = false;
      const Curve* line = nullptr;
      for (const Curve* c : d0[n.face]) {
        const double d = point_segment_distance(n.position, c->a, c->b);
        near_d0 |= d < away;
        near_end |= length(n.position - c->a) < away || length(n.position - c->b) < away;
        if (d < tol) {
          inside_line = true;
          line = c;
        }
      }
      for (const MeshNode& m : dm.nodes)
        near_end |= m.face == n.face && !(m.position == n.position) && length(m.position - n.position) < away;
      if (near_end) { ++junctions; continue; }
      if (inside_line) {
        // One copy per side of the line that has elements at the node: where the elements
        // on one side were dropped as slivers (or the node hangs on that side's edge) a
        // single copy is right.
        const Vec3 normal = mesh.faces[n.face].normal;
        bool left = false, right = false;
        for (int e : around[{n.face, n.position.x, n.position.y, n.position.z}]) {
          const auto& en = dm.elements[e].nodes;
          const Vec3 g = (1.0 / 3) * (dm.nodes[en[0]].position + dm.nodes[en[1]].position + dm.nodes[en[2]].position);
          (dot(cross(line->b - line->a, g - line->a), normal) > 0 ? left : right) = true;
        }
        const int sides = int(left) + int(right);
        ++pairs;
        one_sided += sides == 1;
        not_pairs += k != sides;
        if (k != 2 && std::getenv("MESH_DEBUG"))
          std::printf("node face %d (%.9g %.9g %.9g) on a D0 line: %d copies\n", n.face, n.position.x, n.position.y, n.position.z, k);
        continue;
      }
      if (near_d0) continue;
      bool on_smooth = false;
      for (const Curve& c : l.curves)
        if (c.face == n.face && c.order != Order::d0 && point_segment_distance(n.position, c.a, c.b) < tol) on_smooth = true;
      if (on_smooth) {
        ++singles;
        not_singles += k != 1;
        if (k != 1 && std::getenv("MESH_DEBUG"))
          std::printf("node face %d (%.9g %.9g %.9g) on a D1/D2 curve: %d copies\n", n.face, n.position.x, n.position.y, n.position.z, k);
      }
    }
    std::printf("%s: %d nodes at D0 end points/junctions not checked\n", name, junctions);
    std::printf("%s: %d nodes inside one D0 line (%d with elements on one side only; %d with the wrong count of "
                "copies), %d on D1/D2 curves (%d duplicated); d0_duplicated_nodes %zu\n",
                name, pairs, one_sided, not_pairs, singles, not_singles, dm.stats.d0_duplicated_nodes);
    EXPECT_GT(pairs, 0) << name;
    EXPECT_EQ(not_pairs, 0) << name;
    EXPECT_GT(singles, 0) << name;
    EXPECT_EQ(not_singles, 0) << name;
    EXPECT_GT(dm.stats.d0_duplicated_nodes, 0u) << name;
  }
}

// (5) Refinement reduces the interpolation error on the Cornell box (tolerance 0.01, errors
// against the brute force relative to the largest light met, at 4000 random points
// area-weighted over the scene). Measured on this machine:
//   budget   curves: elements  max     p99      | no curves: elements  max     p99
//   300              429       0.208   0.177    |            300       0.104   0.030
//   1000             999       0.0098  0.0082   |            999       0.097   0.0126
//   3000             1780      0.0136  0.0080   |            2999      0.080   0.0078
//   16000            3419      0.0088  0.0067   |            16000     0.029   0.0068
// With curves 300 is below the constrained triangulation itself (429 elements, no
// refinement); from 1000 on the refinement stops by itself once every element is within
// the tolerance or at the minimum edge (estimate 0.025 from 3000 on: elements at the
// minimum edge). Without
// curves the error falls with the budget but stays at shadow boundaries: at 16000 elements
// it is 3× the curve mesh's at 999.
TEST(DiscontinuityMesh, RefinementReducesInterpolationErrorOnCornell) {
  const Lit& l = lit(cornell());
  std::vector<InterpolationError> with, without;
  const size_t budgets[] = {300, 1000, 3000, 16000};
  for (size_t budget : budgets) {
    for (bool conform : {true, false}) {
      MeshParams p;
      p.max_elements = budget;
      p.tolerance = 0.01;
      p.conform_to_curves = conform;
      const DiscontinuityMesh dm = build_discontinuity_mesh(l.scene.mesh, l.curves, l.light, p);
      const InterpolationError e = interpolation_error(l, dm, 4000, 7);
      (conform ? with : without).push_back(e);
      std::printf("cornell %s budget %6zu: elements %6zu nodes %6zu steps %6zu evals %7zu %.2f s; "
                  "estimate %.4f; at random points max %.4f p99 %.5f mean %.6f\n",
                  conform ? "curves   " : "no curves", budget, dm.stats.elements, dm.stats.nodes,
                  dm.stats.refinement_steps, dm.stats.light_evaluations, dm.stats.seconds,
                  dm.stats.max_error_estimate, e.max, e.p99, e.mean);
    }
  }
  EXPECT_LT(with[1].max, with[0].max);
  EXPECT_LT(with[1].p99, with[0].p99);
  EXPECT_LT(with[3].max, 0.01);            // below the tolerance where the budget allows
  EXPECT_LT(without[3].max, without[0].max);
  EXPECT_LT(without[3].p99, without[0].p99);
  EXPECT_LT(with[1].max, 0.5 * without[1].max);  // equal element count (999)
}

// (5b) On every committed scene (budget 6000, tolerance 0.02) the refinement stops by itself
// well below the budget, its estimate is not blind (at least 0.9 × the error measured at
// 4000 random points against the brute force: it samples three midpoints and the centroid
// of each element, so the worst point may lie between), and that error is within the
// tolerance. Not skew_bars: its constrained triangulation alone is over the budget (no
// refinement step). Measured: 2670 elements at most (boxes_on_floor), max error 0.0191
// (two_lights); estimate / measured max ≥ 0.954 (hard/receiver_coplanar_with_light); a
// scene of more than 1,000 curves may end at the budget (below). A
// rule moving node samples 1e-7 × diagonal towards the centroid instead of off the
// element's edges fails it: needles along D0 curves sample the other side's light, so
// boxes_on_floor and hard/sliver run into the budget (5999, 5993 elements, estimates 0.37
// and 1.0) and floor_box_bar's max error is 0.0209.
TEST(DiscontinuityMesh, InterpolationWithinToleranceOnEveryScene) {
  for (const std::string& path : scene_paths()) {
    const Lit& l = lit(path);
    const DiscontinuityMesh& dm = mesh_of(path);
    if (dm.stats.refinement_steps == 0) {
      std::printf("%-36s not refined: %zu elements from the triangulation alone\n", l.name.c_str(), dm.stats.elements);
      continue;
    }
    const InterpolationError e = interpolation_error(l, dm, 4000, 7);
    std::printf("%-36s elements %5zu estimate %.4f; at 4000 random points max %.4f p99 %.5f mean %.6f\n",
                l.name.c_str(), dm.stats.elements, dm.stats.max_error_estimate, e.max, e.p99, e.mean);
    // A scene dense in curves whose triangulation leaves little of the budget (the crowd
    // extract hard/corner_on_edge_coplanar: 1,809 curves, refinement ends at the budget with
    // 5,976 elements, estimate 0.095) is checked for its error at the random points only.
    const bool at_budget = dm.stats.elements > 5900 && l.curves.size() > 1000;
    if (!at_budget) EXPECT_LT(dm.stats.elements, 5000u) << l.name;
    EXPECT_GE(dm.stats.max_error_estimate, 0.9 * e.max) << l.name;
    EXPECT_LT(e.max, 0.02) << l.name;
  }
}

// (6) The locator finds, for random points on every face, an element of that face whose
// barycentrics reproduce the point; a point a rounding outside gets the nearest element
// with clamped barycentrics.
TEST(DiscontinuityMesh, LocatorFindsContainingElement) {
  for (const std::string& path : scene_paths()) {
    const Lit& l = lit(path);
    const Polyhedra& mesh = l.scene.mesh;
    const DiscontinuityMesh& dm = mesh_of(path);
    const MeshLocator loc(mesh, dm);
    std::mt19937_64 rng(11);
    const double diag = mesh.diagonal();
    int bad = 0;
    for (int f = 0; f < int(mesh.faces.size()); ++f)
      for (int s = 0; s < 50; ++s) {
        const Vec3 p = random_point(mesh, f, rng);
        std::array<double, 3> b;
        const int e = loc.locate(f, p, b);
        if (e < 0 || dm.elements[e].face != f) { ++bad; continue; }
        Vec3 q{};
        for (int i = 0; i < 3; ++i) q += b[i] * dm.nodes[dm.elements[e].nodes[i]].position;
        bad += length(q - p) > 1e-9 * diag || std::min({b[0], b[1], b[2]}) < -1e-9;
      }
    EXPECT_EQ(bad, 0) << l.name;
    // The locator's cost per query: `bench_aspect --locate` (never timed in tests).
    if (l.name == "cornell.gltf") {
      // Shape: the smallest angle of each element.
      int below10 = 0, below20 = 0;
      for (const MeshElement& el : dm.elements) {
        double mn = 180;
        for (int i = 0; i < 3; ++i) {
          const Vec3 a = dm.nodes[el.nodes[i]].position, b = dm.nodes[el.nodes[(i + 1) % 3]].position,
                     c = dm.nodes[el.nodes[(i + 2) % 3]].position;
          mn = std::min(mn, std::acos(std::clamp(dot(normalize(b - a), normalize(c - a)), -1.0, 1.0)) * 180 / M_PI);
        }
        below10 += mn < 10;
        below20 += mn < 20;
      }
      std::printf("cornell: %.1f%% of elements with an angle below 10 degrees, %.1f%% below 20\n",
                  100.0 * below10 / double(dm.elements.size()), 100.0 * below20 / double(dm.elements.size()));
    }
    // Just outside a boundary vertex: the nearest element, barycentrics clamped to it.
    const Face& face = mesh.faces[0];
    const Vec3 v = mesh.vertices[face.loops[0][0]];
    const Vec3 centre = (mesh.faces[0].bounds.lo + mesh.faces[0].bounds.hi) / 2;
    const Vec3 out = v + 1e-10 * diag * normalize(v - centre);
    std::array<double, 3> b;
    const int e = loc.locate(0, out, b);
    ASSERT_GE(e, 0);
    EXPECT_GE(std::min({b[0], b[1], b[2]}), 0.0);
    EXPECT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-12);
    Vec3 q{};
    for (int i = 0; i < 3; ++i) q += b[i] * dm.nodes[dm.elements[e].nodes[i]].position;
    EXPECT_LT(length(q - out), 1e-8 * diag);
  }
}

// (7) The uniform mesh has about its target count (within 15%) and similar-size elements.
TEST(DiscontinuityMesh, UniformMeshHasAboutTheTargetCount) {
  const Lit& l = lit(cornell());
  for (size_t target : {2000, 8000}) {
    const DiscontinuityMesh dm = build_uniform_mesh(l.scene.mesh, target);
    double total = 0;
    for (const MeshElement& e : dm.elements) total += e.area;
    const double mean = total / double(dm.elements.size());
    size_t within = 0;
    for (const MeshElement& e : dm.elements) within += e.area > 0.2 * mean && e.area < 3 * mean;
    std::printf("uniform cornell target %zu: %zu elements, %.0f%% with area in [0.2, 3] × mean\n", target,
                dm.elements.size(), 100.0 * double(within) / double(dm.elements.size()));
    EXPECT_NEAR(double(dm.elements.size()), double(target), 0.15 * double(target));
    EXPECT_GT(double(within), 0.8 * double(dm.elements.size()));
  }
}

// (8) The solve mesh's grading toward the concave edges (MeshParams::grade_radius): on the
// Cornell box's blocks' sides, whose only concave edge is the foot on the floor (their top
// and vertical edges are convex), elements touching the foot's 1 cm band are smaller than
// those above 6 cm, by about the floor's square (0.5² of the area) with the solve mesh's
// grading (GlobalIlluminationParams::kGradeRadius), and about equal without it. The mesh as the global illumination builds
// it: the contact (D0) curves only, an even base mesh spent to the budget.
TEST(DiscontinuityMesh, SolveMeshGradedTowardConcaveEdges) {
  const Lit& l = lit(cornell());
  const Polyhedra& mesh = l.scene.mesh;
  const std::vector<Curve> d0 = contact_curves(mesh);
  auto ratio = [&](double grade_radius) {
    MeshParams mp;
    mp.max_elements = 4000;
    mp.base_budget = 1.0;
    mp.base_edge = 1e-4;
    mp.grade_radius = grade_radius;
    mp.grade_floor = GlobalIlluminationParams{}.solve_grade_floor;
    const DiscontinuityMesh dm = build_discontinuity_mesh(mesh, d0, {}, mp);
    double near = 0, far = 0;
    int n_near = 0, n_far = 0;
    for (const MeshElement& e : dm.elements) {
      const Face& f = mesh.faces[e.face];
      if (std::fabs(f.normal.y) > 1e-6 || f.bounds.hi.y > 0.4) continue;  // the blocks' sides only
      double lo = INFINITY;
      for (int n : e.nodes) lo = std::min(lo, dm.nodes[n].position.y);
      if (lo < 0.01) { near += e.area; ++n_near; }
      if (lo > 0.06) { far += e.area; ++n_far; }
    }
    EXPECT_GT(n_near, 10);
    EXPECT_GT(n_far, 10);
    return (near / n_near) / (far / n_far);
  };
  const double graded = ratio(GlobalIlluminationParams::kGradeRadius), even = ratio(0);
  std::printf("blocks' sides: mean element area at the foot / above 6 cm: graded %.2f, even %.2f\n", graded, even);
  EXPECT_LT(graded, 0.5);
  EXPECT_GT(even, 0.7);
}

// Degenerate curves on a unit square (z = 0, normal +z), each line one case: the mesh must
// tile the square, every element positive, and the D0 segment gets its pairs.
TEST(DiscontinuityMesh, DegenerateCurvesOnASquare) {
  TriangleSoup soup;
  soup.triangles = {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}}, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}}};
  soup.group = {0, 0};
  const Polyhedra mesh = build_polyhedra(soup);
  ASSERT_EQ(mesh.faces.size(), 1u);
  auto curve = [](Vec3 a, Vec3 b, Order o = Order::d2) { Curve c; c.face = 0; c.a = a; c.b = b; c.order = o; return c; };
  const double r = 1e-15;  // a rounding
  const std::vector<Curve> curves = {
      curve({0.2, 0.5, 0}, {0.6, 0.5, 0}),                       // collinear overlapping pieces
      curve({0.4, 0.5, 0}, {0.8, 0.5, 0}),
      curve({0.5, 0.5, 0}, {0.6, 0.5, 0}),                       // contained in both
      curve({0.3, -r, 0}, {0.3, 1 + r, 0}),                      // a rounding outside at both ends
      curve({1e-13, 0.1, 0}, {1 - 1e-13, 0.1, 0}, Order::d1),    // touches the boundary a rounding short
      curve({r, 0.9, 0}, {1, 0.9, 0}),                           // along y = 0.9, starting a rounding in
      curve({0.0, 0.0, 0}, {1.0, r, 0}),                         // along the boundary edge y = 0
      curve({0.7, 0.7, 0}, {0.7 + 1e-14, 0.7, 0}),               // tiny
      curve({0.1, 0.2, 0}, {0.9, 0.8, 0}),                       // crosses several
      curve({0.6, 0.3 + 1e-14, 0}, {0.6, 0.5 - 1e-14, 0}),       // T-junction, short by a rounding
      curve({0.65, 0.3, 0}, {0.65, 0.5 + 1e-14, 0}),             // T-junction, past by a rounding
      curve({0.2, 0.3, 0}, {0.9, 0.3, 0}, Order::d0),            // a contact line
      curve({0.2, 0.3, 0}, {0.9, 0.3, 0}, Order::d0),            // ... twice
      curve({0.2, 0.3 + 1e-16, 0}, {0.5, 0.3, 0}),               // a smooth curve a rounding along it
      curve({-0.5, 0.5, 0}, {-0.1, 0.5, 0}),                     // outside the face entirely
  };
  // A light with a jump across y = 0.3 for x in (0.2, 0.9), smooth elsewhere.
  auto light = [](int, Vec3 p) { return (p.y < 0.3 && p.x > 0.2 && p.x < 0.9 ? 0.2 : 1.0) + 0.3 * p.x * p.x; };
  for (bool conform : {true, false}) {
    MeshParams params;
    params.max_elements = 3000;
    params.conform_to_curves = conform;
    const DiscontinuityMesh dm = build_discontinuity_mesh(mesh, curves, light, params);
    double sum = 0;
    int bad = 0;
    for (const MeshElement& e : dm.elements) {
      sum += e.area;
      const Vec3 a = dm.nodes[e.nodes[0]].position, b = dm.nodes[e.nodes[1]].position, c = dm.nodes[e.nodes[2]].position;
      bad += !(e.area >= 1e-12) || !(cross(b - a, c - a).z > 0);
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
    EXPECT_EQ(bad, 0);
    EXPECT_LE(dm.stats.elements, params.max_elements);
    if (!conform) { EXPECT_EQ(dm.stats.d0_duplicated_nodes, 0u); continue; }
    // Nodes strictly inside the contact line come in pairs; elsewhere single.
    std::map<std::pair<double, double>, int> count;
    for (const MeshNode& n : dm.nodes) ++count[{n.position.x, n.position.y}];
    int on_line = 0, wrong = 0;
    for (const auto& [xy, k] : count) {
      // The mesher rounds its input to 2^-40 of the diagonal: nodes are within 1e-12 of their place.
      const bool inside_line = std::fabs(xy.second - 0.3) < 1e-11 && xy.first > 0.2 + 1e-9 && xy.first < 0.9 - 1e-9;
      on_line += inside_line;
      const bool w = inside_line ? k != 2 : k != 1;
      if (w) ADD_FAILURE() << "node at (" << xy.first << ", " << xy.second << ") appears " << k << " times";
      wrong += w;
    }
    EXPECT_GT(on_line, 3);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(dm.stats.d0_duplicated_nodes, size_t(on_line));
    std::printf("square: %zu elements, %zu nodes, %d pairs on the contact line, dropped %zu (area %.2g), "
                "%zu curves dropped\n", dm.stats.elements, dm.stats.nodes, on_line, dm.stats.dropped_elements,
                dm.stats.dropped_area, dm.stats.curves_dropped);
  }
}
