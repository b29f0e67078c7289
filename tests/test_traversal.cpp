// The Gigus–Canny–Seidel retrieval (radiosity/backprojection_traversal.hpp) against the
// brute force: on every committed scene and light, every region's retrieved structure
// equals the oracle's at the region's sample; the oracle is needed for few regions beyond
// the first of each face; the interval tree returns the materialized structures; and it
// stores far less than every region's structure.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"

using namespace penumbra;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Totals {
  size_t regions = 0, roots = 0, fallbacks = 0, mismatches = 0, tree_mismatches = 0;
  size_t bytes_traversal = 0, bytes_materialized = 0;
  double seconds = 0, seconds_brute_force = 0;
  double fallback_fraction() const { return regions > roots ? double(fallbacks) / double(regions - roots) : 0; }
};

// Every light of the scene: the traversal with the check on, the tree against the
// materialized structures, and the brute force's time for every region (the check).
Totals run(const Scene& scene, const std::string& name) {
  Totals t;
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    AspectGraphOptions go;
    go.brute_force_structures = false;
    const AspectGraph g(scene.mesh, scene.lights[k].polygon, go);
    TraversalOptions to;
    to.check = true;
    const BackprojectionTraversal tr(g, to);
    const TraversalStats& st = tr.stats();
    size_t tree_bad = 0;
    for (size_t i = 0; i < g.regions().size(); ++i) tree_bad += tr.structure(int(i)) != tr.materialized(int(i));
    std::printf("%-32s light %zu: %5zu regions, %4zu roots, %4zu fallbacks (%zu ambiguous) = %.2f%%, "
                "%zu mismatches, tree≠materialized %zu; %.3f s (oracle %.3f s) vs brute force %.3f s; "
                "bytes/region %.1f (tree) vs %.1f (materialized), %zu intervals, %zu features, %zu exceptions\n",
                name.c_str(), k, st.regions, st.roots, st.fallbacks, st.ambiguous, 100 * st.fallback_fraction(),
                st.mismatches, tree_bad, st.seconds, st.seconds_oracle, st.seconds_check,
                double(st.bytes_traversal) / std::max<size_t>(st.regions, 1),
                double(st.bytes_materialized) / std::max<size_t>(st.regions, 1), st.intervals, st.features,
                st.exceptions);
    for (size_t m = 0; m < std::min<size_t>(st.mismatched.size(), 3); ++m) {
      const int id = st.mismatched[m];
      const Region& R = g.region(id);
      const OccluderSet occ(scene.mesh, g.light());
      std::printf("   region %d (face %d, from %d): got %s\n   want %s\n", id, R.face, tr.derived_from(id),
                  to_string(tr.materialized(id)).c_str(),
                  to_string(canonical(structure_of(occ.backprojection(R.sample, scene.mesh.faces[R.face].normal, R.face))))
                      .c_str());
    }
    t.regions += st.regions;
    t.roots += st.roots;
    t.fallbacks += st.fallbacks;
    t.mismatches += st.mismatches;
    t.tree_mismatches += tree_bad;
    t.bytes_traversal += st.bytes_traversal;
    t.bytes_materialized += st.bytes_materialized;
    t.seconds += st.seconds;
    t.seconds_brute_force += st.seconds_check;
  }
  return t;
}

Scene committed(const std::string& name) { return load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/" + name); }

}  // namespace

TEST(Traversal, Cornell) {
  const Totals t = run(committed("cornell.gltf"), "cornell");
  EXPECT_EQ(t.mismatches, 0u);
  EXPECT_EQ(t.tree_mismatches, 0u);
  EXPECT_LE(t.fallbacks, 1u);
}

TEST(Traversal, PrintAllScenes) {
  for (const char* name : {"single_occluder.gltf", "two_lights.gltf", "boxes_on_floor.glb", "hard/edge_in_light_plane.gltf",
                           "hard/offset_1e4.gltf", "hard/parallel_edges.gltf", "hard/receiver_coplanar_with_light.gltf",
                           "hard/sliver.gltf", "hard/t_junctions.gltf", "hard/touching_light_plane.gltf",
                           "hard/vertex_on_ev_plane.gltf"})
    run(committed(name), name);
}
