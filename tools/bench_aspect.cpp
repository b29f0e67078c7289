// bench_aspect: cost of the σ-aspect graph (reference construction, EV surfaces) per
// committed scene and for a scaling series of random boxes under one light; and the cost
// of a direct-irradiance query through the graph against the brute-force oracle and
// Monte Carlo. Prints a table; never asserted in tests. With --traversal, instead: the
// Gigus–Canny–Seidel retrieval of the region structures (radiosity/backprojection_traversal.hpp),
// its time, fallbacks and storage split, per light 0. With --locate, instead: the
// discontinuity mesh's point locator (radiosity/discontinuity_mesh.hpp), ns per query.
// `bench_aspect --help` lists the options.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "process_usage.hpp"
#include "lit_points.hpp"
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/structure.hpp"
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/random_boxes.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/surface_points.hpp"
#include "penumbra/aspect/seconds_since.hpp"

using namespace penumbra;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

void bench(const std::string& name, const Scene& scene, int queries) {
  const Polyhedra& mesh = scene.mesh;
  const auto t0 = Clock::now();
  const AspectGraph g(mesh, scene.lights[0].polygon);
  const double build = seconds_since(t0);
  const AspectStats& st = g.stats();
  // Query points on lit faces.
  const std::vector<tools::LitPoint> pts = tools::random_lit_points(mesh, g, queries, 1);
  const OccluderSet occ(mesh, scene.lights[0].polygon);
  std::vector<double> exact(pts.size());
  auto t1 = Clock::now();
  for (size_t i = 0; i < pts.size(); ++i)
    exact[i] = form_factor(pts[i].p, mesh.faces[pts[i].face].normal, occ.visible_part(pts[i].p, mesh.faces[pts[i].face].normal, pts[i].face));
  const double bf_us = 1e6 * seconds_since(t1) / pts.size();
  double graph_err = 0, sum = 0;
  int agree = 0;
  t1 = Clock::now();
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 n = mesh.faces[pts[i].face].normal;
    const double f = form_factor(pts[i].p, n, g.visible_part(pts[i].face, pts[i].p, n));
    graph_err += std::fabs(f - exact[i]);
    agree += std::fabs(f - exact[i]) <= 1e-9 * std::max(exact[i], 1e-6);
    sum += exact[i];
  }
  const double graph_us = 1e6 * seconds_since(t1) / pts.size();
  const RayTracer tracer(mesh);
  const MonteCarloDirect mc(scene, tracer);
  double mc_err = 0;
  t1 = Clock::now();
  Pcg32 r2(3);
  for (size_t i = 0; i < pts.size(); ++i)
    mc_err += std::fabs(mc.form_factor(0, pts[i].p, mesh.faces[pts[i].face].normal, pts[i].face, 256, r2).value - exact[i]);
  const double mc_us = 1e6 * seconds_since(t1) / pts.size();
  std::printf("%-28s %6zu %6lld %6lld %6lld %6lld %6zu %7zu %7zu %8.3f %8.3f %8.3f %8.3f %6ld | %7.2f %7.2f %5.1f%% %9.2g | %7.2f %8.2g\n",
              name.c_str(), mesh.faces.size(), st.cast.surfaces[0], st.cast.surfaces[1], st.cast.surfaces[2],
              st.cast.surfaces[3] + st.cast.surfaces[4], st.curves,
              st.regions, st.arrangement_vertices, st.seconds_cast, st.seconds_arrange, st.seconds_structures, build,
              peak_rss_mib(), bf_us, graph_us, 100.0 * agree / pts.size(), graph_err / std::max(sum, 1e-300), mc_us,
              mc_err / std::max(sum, 1e-300));
  std::fflush(stdout);
}

// The traversal on light 0 of a graph built without brute-force structures: its own time
// (the walk and the tree), the storage split per region, and the stabbing query's cost.
void bench_traversal(const std::string& name, const Scene& scene) {
  AspectGraphOptions go;
  go.brute_force_structures = false;
  const AspectGraph g(scene.mesh, scene.lights[0].polygon, go);
  // CPU seconds too: on a shared machine they vary much less than the wall time.
  const double cpu0 = cpu_seconds();
  const BackprojectionTraversal tr(g);
  const double cpu_s = cpu_seconds() - cpu0;
  const TraversalStats& st = tr.stats();
  const double r = double(std::max<size_t>(st.regions, 1));
  const auto t0 = Clock::now();
  size_t bad = 0;
  for (size_t i = 0; i < st.regions; ++i) bad += tr.structure(int(i)) != tr.materialized(int(i));
  const double stab_us = 1e6 * seconds_since(t0) / r;
  // What the traversal replaces: the oracle's structure at every region's sample.
  const OccluderSet occ(scene.mesh, g.light());
  const auto t1 = Clock::now();
  std::vector<size_t> cycles(st.regions);
  tbb::parallel_for(0, int(st.regions), [&](int i) {
    const Region& R = g.region(i);
    cycles[i] = canonical(structure_of(occ.backprojection(R.sample, scene.mesh.faces[R.face].normal, R.face))).size();
  });
  const double brute_s = seconds_since(t1);
  // A digest of every region's structure and of where the walk derived it from: equal
  // digests mean the same results (to compare builds that should not change them).
  uint64_t digest = 0xcbf29ce484222325ull;
  auto mix = [&](uint64_t v) { digest = (digest ^ v) * 0x100000001b3ull; };
  for (size_t i = 0; i < st.regions; ++i) {
    mix(uint64_t(int64_t(tr.derived_from(int(i)))));
    for (const auto& c : tr.materialized(int(i))) {
      mix(c.size());
      for (const Generator& g : c) mix((uint64_t(g.kind) << 32) | uint32_t(g.id));
    }
  }
  std::printf("%-28s %7zu %5zu %5zu %5zu %5zu %6zu %8.3f %8.3f %8.3f | %6.1f %6.1f %6.1f %6.1f %6.1f %6.1f | %6.1f %6.1f %5.3f %5.3f | %6.2f %3zu %8.3f %016llx\n",
              name.c_str(), st.regions, st.roots, st.fallbacks, st.arbitrated, st.two_step, st.candidates, st.seconds, cpu_s,
              st.seconds_oracle,
              st.bytes_intervals / r, st.bytes_tree_nodes / r, st.bytes_features / r, st.bytes_index / r,
              st.bytes_exceptions / r, st.bytes_traversal / r, st.bytes_materialized / r, st.bytes_materialized_heap / r,
              double(st.bytes_traversal) / double(std::max<size_t>(st.bytes_materialized, 1)),
              double(st.bytes_traversal) / double(std::max<size_t>(st.bytes_materialized_heap, 1)), stab_us, bad, brute_s,
              (unsigned long long)digest);
  std::fflush(stdout);
}

// The discontinuity mesh of every light's curves (light: the luminance of the aspect
// irradiance, at most 6000 elements, as tests/test_discontinuity_mesh.cpp builds it) and
// the cost of MeshLocator::locate at `queries` random surface points, on one core.
void bench_locate(const std::string& name, const Scene& scene, int queries) {
  const AspectIrradiance aspect(scene.mesh, scene.lights);
  std::vector<Curve> curves;
  for (size_t k = 0; k < aspect.light_count(); ++k) {
    const auto& c = aspect.graph(k).curves();
    curves.insert(curves.end(), c.begin(), c.end());
  }
  MeshParams params;
  params.max_elements = 6000;
  const auto light = [&](int face, Vec3 p) {
    const Rgb e = aspect.irradiance(p, scene.mesh.faces[face].normal, face);
    return 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b;
  };
  const DiscontinuityMesh dm = build_discontinuity_mesh(scene.mesh, curves, light, params);
  const MeshLocator loc(scene.mesh, dm);
  SurfaceSampling sampling;
  sampling.skip_lights = false;
  sampling.back_sides = false;
  const std::vector<SurfacePoint> pts = random_surface_points(scene, queries, 11, sampling);
  const auto t0 = Clock::now();
  long long sum = 0;  // keeps the loop from being optimised away; printed
  size_t missed = 0;
  for (const SurfacePoint& s : pts) {
    std::array<double, 3> b;
    const int e = loc.locate(s.face, s.p, b);
    sum += e;
    missed += e < 0;
  }
  const double ns = 1e9 * seconds_since(t0) / double(std::max<size_t>(pts.size(), 1));
  std::printf("%-28s %6zu %7zu %7zu %8.0f %6zu %14lld\n", name.c_str(), curves.size(), dm.elements.size(), pts.size(), ns,
              missed, sum);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string root = ".";
  std::vector<int> boxes = {10, 20, 40, 80, 160};
  int queries = 0;  // 0: the mode's default
  bool traversal = false;
  bool locate = false;
  std::vector<std::string> only;  // committed scenes to run (relative to scenes/); empty: all
  CLI::App app("Prints the σ-aspect graph's counts, stage times, memory and query costs for every scene in\n"
                "REPO_ROOT/scenes and scenes/hard and for random-box scenes. --traversal: the region\n"
                "structures' retrieval by traversal instead (time, fallbacks, bytes per region).",
                "bench_aspect");
  app.add_option("REPO_ROOT", root, "the repository root (default: the current directory)")->type_name("");
  std::vector<std::string> box_sizes;
  app.add_option("--boxes", box_sizes, "random-box scenes of these sizes (default 10,20,40,80,160), or none")
      ->delimiter(',')
      ->type_name("N,N,...")
      ->check(CLI::Validator(
          [](std::string& n) {
            size_t used = 0;
            int v = 0;
            try { v = std::stoi(n, &used); } catch (const std::exception&) {}
            return n == "none" || (used == n.size() && v > 0) ? std::string() : "not a box count: '" + n + "'";
          },
          "N"));
  app.add_option("--queries", queries, "query points per scene (default 2000; --locate 200000)")->type_name("N")->check(CLI::PositiveNumber);
  app.add_option("--scenes", only, "only these committed scenes, relative to scenes/ (e.g.\nskew_bars.gltf,hard/x.gltf), or none")
      ->delimiter(',')
      ->type_name("A,B,...");
  app.add_flag("--traversal", traversal, "the region structures' retrieval by traversal instead");
  app.add_flag("--locate", locate, "the discontinuity mesh's point locator instead (ns per query; --queries\npoints, default 200000)");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  if (!box_sizes.empty()) {
    boxes.clear();
    for (const std::string& n : box_sizes)
      if (n != "none") boxes.push_back(std::stoi(n));
  }
  if (!fs::is_directory(fs::path(root) / "scenes")) {
    std::fprintf(stderr, "bench_aspect: %s has no scenes/ directory (give the repository root)\n", root.c_str());
    return 2;
  }
  std::vector<std::string> scenes;
  for (const char* dir : {"scenes", "scenes/hard"})
    for (const auto& e : fs::directory_iterator(fs::path(root) / dir))
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") {
        const std::string rel = fs::relative(e.path(), fs::path(root) / "scenes").string();
        if (only.empty() || std::find(only.begin(), only.end(), rel) != only.end()) scenes.push_back(e.path().string());
      }
  std::sort(scenes.begin(), scenes.end());
  if (locate) {
    if (queries == 0) queries = 200000;
    std::printf("Discontinuity mesh point location (MeshLocator::locate), one core: the mesh of every light's curves\n"
                "(at most 6000 elements), random points on every face; ns per query; missed = no element found.\n\n");
    std::printf("%-28s %6s %7s %7s %8s %6s %14s\n", "scene", "curves", "elems", "points", "ns", "missed", "checksum");
    for (const auto& path : scenes) bench_locate(fs::relative(path, root).string(), load_gltf(path), queries);
    for (int n : boxes) bench_locate("random boxes " + std::to_string(n), random_boxes(n, 42 + n), queries);
    return 0;
  }
  if (queries == 0) queries = 2000;
  if (traversal) {
    std::printf("Region structures by traversal, light 0, %d cores. s = the walk and the tree, cpu s = its CPU time\n"
                "over all threads, oracle s = the oracle's part (summed over threads); bytes per region: intervals, tree nodes, feature table, preorder index,\n"
                "structures kept whole, their total; the materialized structures (and with malloc's overhead);\n"
                "stab = µs per stabbing query; bad = queries that differ from the materialized structure; cands =\n"
                "candidate structures validated; bf s = the oracle's structure at every region's sample instead (the\n"
                "same parallelism); digest: of every region's structure and derived_from.\n\n",
                tbb::this_task_arena::max_concurrency());
    std::printf("%-28s %7s %5s %5s %5s %5s %6s %8s %8s %8s | %6s %6s %6s %6s %6s %6s | %6s %6s %5s %5s | %6s %3s %8s %16s\n",
                "scene", "regions", "roots", "fallb", "arbit", "2step", "cands", "s", "cpu s", "oracle s", "intv", "nodes", "feat",
                "index", "whole", "total", "mater", "malloc", "ratio", "(mal)", "stab", "bad", "bf s", "digest");
    for (const auto& path : scenes) bench_traversal(fs::relative(path, root).string(), load_gltf(path));
    for (int n : boxes) bench_traversal("random boxes " + std::to_string(n), random_boxes(n, 42 + n));
    return 0;
  }
  std::printf("σ-aspect graph, reference construction (see aspect/README.md for what is cast), light 0, %d cores\n"
              "for the graph, one core for queries. Surfaces that exist: LV = ⟨σ vertex, edge⟩, LE = ⟨σ edge, vertex⟩, SC = ⟨edge, vertex⟩ and\n"
              "⟨face plane, vertex⟩, EEE = ⟨σ edge, edge, edge⟩ + ⟨edge, edge, edge⟩. k = arrangement vertices. Queries: µs per point;\n"
              "'agree' = graph within 1e-9 of the brute force; errors are mean |F − F_exact| / mean F_exact.\n"
              "MC: 256 samples per point.\n\n", tbb::this_task_arena::max_concurrency());
  std::printf("%-28s %6s %6s %6s %6s %6s %6s %7s %7s %8s %8s %8s %8s %6s | %7s %7s %6s %9s | %7s %8s\n", "scene", "faces",
              "LV", "LE", "SC", "EEE", "curves", "regions", "k", "cast s", "arr s", "struct s", "total s", "MiB", "bf us",
              "graph us", "agree", "graph err", "mc us", "mc err");
  for (const auto& path : scenes) bench(fs::relative(path, root).string(), load_gltf(path), queries);
  for (int n : boxes) bench("random boxes " + std::to_string(n), random_boxes(n, 42 + n), queries);
  return 0;
}
