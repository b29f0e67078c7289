// `penumbra mesh SCENE`: the σ-aspect graph of every light as JSON, its curves as OBJ, and
// its statistics.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "command.hpp"
#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/snap_rounding.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/renderer/aspect_export.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/progress.hpp"

namespace penumbra::cli {
namespace {

struct MeshOptions {
  std::string scene, output, obj;
  int light = -1;  ///< -1: every light
  bool stats = false, quiet = false;
  std::string construction = "reference";
};

void print_stats(const MeshOptions& o, const Scene& scene, const std::vector<const BackprojectionTraversal*>& traversals,
                 const std::vector<int>& lights, double secs) {
  std::fprintf(stderr, "penumbra: σ-aspect graph of %s, %zu light(s), %.3f s on %d cores\n", o.scene.c_str(),
               lights.size(), secs, cores());
  std::fprintf(stderr,
               "  EV curves: exact segments; EEE curves: polylines, chord tolerance %.3g (1e-6 x diagonal);"
               " snap-rounding pixel %.3g (power of two <= 1e-9 x diagonal)\n",
               EeeParams{}.chord_tolerance * scene.mesh.diagonal(), snap_pixel(scene.mesh.diagonal()));
  for (size_t i = 0; i < traversals.size(); ++i) {
    const AspectStats& st = traversals[i]->graph().stats();
    const TraversalStats& ts = traversals[i]->stats();
    std::fprintf(stderr,
                 "  light %d: %zu lit faces, %zu curves, %zu regions, %zu arrangement vertices, %zu edges, "
                 "%zu dangling curve ends\n",
                 lights[i], st.lit_faces, st.curves, st.regions, st.arrangement_vertices, st.arrangement_edges,
                 st.dangling_ends);
    for (int kind = 0; kind < kSurfaceKinds; ++kind)
      std::fprintf(stderr, "    %-16s candidates %8lld  surfaces that exist %6lld  curve pieces %6lld\n",
                   to_string(SurfaceKind(kind)), st.cast.candidates[kind], st.cast.surfaces[kind],
                   st.cast.curves[kind]);
    std::fprintf(stderr,
                 "    EEE critical parameters (where a surface's landing may change, each stretch sampled): %lld\n",
                 st.cast.critical_parameters);
    if (st.construction == Construction::sweep) {
      const SweepStats& sw = st.sweep;
      long long cast = 0, exist = 0;
      for (int kind = 0; kind < kSurfaceKinds; ++kind) { cast += st.cast.candidates[kind]; exist += st.cast.surfaces[kind]; }
      const long long bps = sw.vertex_events + sw.edge_events + sw.refinements;
      std::fprintf(stderr,
                   "    sweep: surfaces cast %lld, exist %lld (%.2f cast per surface; candidates above count every "
                   "surface the sweep named, and the reference-enumerated families)\n"
                   "    sweep events: %lld vertex, %lld edge (+%lld refinements, %lld unresolved, %lld reused) over %lld edge walks, "
                   "%lld rounds, %lld cuts from cast surfaces, %lld parallel-line planes, %lld face piercings; %lld event equations solved, %lld roots off the silhouette "
                   "dropped\n"
                   "    sweep backprojections: %lld, %.1f vertices mean, %lld max; shaft %.1f edges per walk; "
                   "enumeration %.3f s (vertices %.3f, edges %.3f)\n",
                   cast, exist, exist ? double(cast) / exist : 0.0, sw.vertex_events, sw.edge_events, sw.refinements,
                   sw.unresolved, sw.reused_segments, sw.edge_walks, sw.rounds, sw.forced_events, sw.plane_events, sw.piercing_events, sw.roots, sw.culled_events, bps,
                   bps ? double(sw.backprojection_vertices) / bps : 0.0, sw.backprojection_max,
                   sw.edge_walks ? double(sw.shaft_edges) / sw.edge_walks : 0.0, sw.seconds_vertices + sw.seconds_edges,
                   sw.seconds_vertices, sw.seconds_edges);
    }
    std::fprintf(stderr, "    time: cast %.3f s, arrangements %.3f s, region structures %.3f s\n", st.seconds_cast,
                 st.seconds_arrange, ts.seconds);
    std::fprintf(stderr,
                 "    structures by traversal: %zu roots (oracle), %zu derived across curves, %zu fallbacks "
                 "(%.2f%%); storage %zu bytes in the interval tree vs %zu materialized (%.2fx)\n",
                 ts.roots, ts.derived, ts.fallbacks, 100 * ts.fallback_fraction(), ts.bytes_traversal,
                 ts.bytes_materialized,
                 ts.bytes_materialized ? double(ts.bytes_traversal) / ts.bytes_materialized : 0.0);
  }
}

int run(const MeshOptions& o) {
  const Scene scene = load_scene(o.scene, o.quiet);
  if (scene.lights.empty())
    throw InputError(o.scene + ": the scene has no emissive material, so there is no light to mesh for");
  std::vector<int> lights;
  if (o.light >= 0) {
    if (o.light >= int(scene.lights.size()))
      throw InputError(o.scene + ": --light " + std::to_string(o.light) + " out of range (" +
                       std::to_string(scene.lights.size()) + " lights)");
    lights.push_back(o.light);
  } else {
    for (size_t k = 0; k < scene.lights.size(); ++k) lights.push_back(int(k));
  }
  std::vector<std::unique_ptr<AspectGraph>> graphs;
  std::vector<std::unique_ptr<BackprojectionTraversal>> owned;
  std::vector<const BackprojectionTraversal*> traversals;
  std::vector<const AspectGraph*> graph_list;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k : lights) {
    // One bar per stage that has many steps (arrangements per face, structures per region).
    std::unique_ptr<Progress> bar;
    std::string stage;
    std::mutex mutex;
    auto progress = [&](const char* s, long long done, long long total) {
      if (o.quiet || total < 2) return;
      std::lock_guard lock(mutex);
      if (stage != s) {
        if (bar) bar->finish();
        stage = s;
        bar = std::make_unique<Progress>("light " + std::to_string(k) + ": " + s, total);
      }
      bar->advance();
    };
    // Region structures by the Gigus–Canny–Seidel traversal (the oracle at one region per
    // connected part of a face and at fallbacks), as `render --method aspect` has them.
    AspectGraphOptions go;
    go.brute_force_structures = false;
    go.construction = o.construction == "sweep" ? Construction::sweep : Construction::reference;
    graphs.push_back(std::make_unique<AspectGraph>(scene.mesh, scene.lights[k].polygon, go, progress));
    if (bar) bar->finish();
    owned.push_back(std::make_unique<BackprojectionTraversal>(*graphs.back()));
    traversals.push_back(owned.back().get());
    graph_list.push_back(graphs.back().get());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool want_json = !o.output.empty() || (o.obj.empty() && !o.stats);
  if (want_json) {
    if (!o.output.empty()) {
      std::ofstream out(o.output);
      if (!out) throw InputError(o.output + ": cannot write");
      write_aspect_json(out, scene, traversals, lights);
    } else {
      write_aspect_json(std::cout, scene, traversals, lights);
    }
  }
  if (!o.obj.empty()) {
    std::ofstream out(o.obj);
    if (!out) throw InputError(o.obj + ": cannot write");
    write_curves_obj(out, graph_list, lights);
  }
  if (o.stats) print_stats(o, scene, traversals, lights, secs);
  return 0;
}

}  // namespace

Command add_mesh(CLI::App& app) {
  auto o = std::make_shared<MeshOptions>();
  CLI::App* cmd = add_scene_command(app, "mesh", "the σ-aspect graph: curves and regions per face (JSON, OBJ)", o->scene,
      R"(Computes the σ-aspect graph of every light (or only light K): the discontinuity curves on
every face σ can light, and the regions of each face's arrangement with their
backprojection structure. Reference construction: EV surfaces (with their degenerate
families) and EEE surfaces (polylines within 1e-6 x diagonal of the exact conics); see
aspect/README.md for what is not cast yet. In the JSON a number that is not finite is
written as null.)");
  cmd->add_option("-o,--output", o->output,
                  "the graph as JSON (default: standard output unless --obj or\n--stats alone is asked for)")
      ->type_name("OUT.json");
  cmd->add_option("--obj", o->obj, "the curves as OBJ line elements (groups per light, usemtl D0/D1/D2)")
      ->type_name("CURVES.obj");
  cmd->add_option("--light", o->light, "only light K (see 'penumbra info')")
      ->type_name("K")
      ->check(CLI::Range(0, 1 << 30));
  cmd->add_flag("--stats", o->stats, "counts and time per stage on stderr");
  cmd->add_option("--construction", o->construction, "how the σ-aspect graph finds its curves: reference (default; every candidate surface cast) or sweep (only the surfaces that backprojections at vertices and along edges name, aspect/sweep.hpp)")
      ->check(CLI::IsMember({"reference", "sweep"}));
  cmd->add_flag("--quiet", o->quiet, "no warnings");
  return {cmd, [o] { return run(*o); }};
}

}  // namespace penumbra::cli
