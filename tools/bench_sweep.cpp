// bench_sweep: the σ-aspect graph by the output-sensitive construction (aspect/sweep.hpp)
// against the reference construction, complete (EV + EEE + face crossings, arrangements,
// region structures by the Gigus–Canny–Seidel traversal as the renders use them), on box
// stacks (layers of k × k boxes above a floor), random boxes and geodesic spheres on a
// floor, light 0. Prints a table; never asserted in tests.
//
// usage: bench_sweep [--stacks 10] [--layers 2] [--boxes 20,40,80] [--seed S]
//                    [--spheres 2,3]
//                    [--reference-faces N]   (the reference too up to N faces; default 1300)
//                    [--no-reference] [--csv RUNS.csv]   (--help lists them)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "process_usage.hpp"
#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/backprojection_traversal.hpp"
#include "penumbra/renderer/box_stack.hpp"
#include "penumbra/renderer/geodesic_sphere.hpp"
#include "penumbra/renderer/random_boxes.hpp"
#include "penumbra/aspect/seconds_since.hpp"

using namespace penumbra;
using Clock = std::chrono::steady_clock;

namespace {

struct Run {
  double total = 0, cpu = 0, cast = 0, arrange = 0, structures = 0;
  long long surfaces = 0, cast_count = 0;
  size_t curves = 0, regions = 0;
  AspectStats stats;
  TraversalStats traversal;
  std::vector<Curve> curve_list;
  uint64_t digest = 0;  ///< of the curves, the regions' samples and their structures
};

// FNV-1a over the output (curves: face, kind, order, generators, end points; regions: face,
// sample; every region's structure): two builds that print the same digest built the same
// graph (a region's structure names generators, not curves, so it does not depend on the
// curves' order).
struct Digest {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  }
  void add(double x) { bytes(&x, sizeof x); }
  void add(long long x) { bytes(&x, sizeof x); }
  void add(Vec3 v) { add(v.x); add(v.y); add(v.z); }
};

uint64_t digest_of(const AspectGraph& graph, const BackprojectionTraversal& traversal) {
  // The curves as a set (the sweep's parallel casting may list them in another order from
  // run to run), then the regions in order.
  std::vector<uint64_t> curves;
  for (const Curve& c : graph.curves()) {
    Digest e;
    e.add((long long)c.face);
    e.add((long long)c.kind);
    e.add((long long)c.order);
    for (int i = 0; i < c.generator_count; ++i) {
      e.add((long long)c.generators[i].type);
      e.add((long long)c.generators[i].id);
    }
    e.add(c.a);
    e.add(c.b);
    curves.push_back(e.h);
  }
  std::sort(curves.begin(), curves.end());
  Digest d;
  for (uint64_t h : curves) d.add((long long)h);
  for (const Region& r : graph.regions()) {
    d.add((long long)r.face);
    d.add(r.sample);
    for (const auto& cycle : traversal.region_structure(r.id)) {
      d.add(-1LL);
      for (const Generator& g : cycle) {
        d.add((long long)g.kind);
        d.add((long long)g.id);
      }
    }
    d.add(-2LL);
  }
  return d.h;
}

Run build(const Scene& scene, Construction c) {
  Run r;
  const double cpu0 = cpu_seconds();
  const auto t0 = Clock::now();
  AspectGraphOptions go;
  go.brute_force_structures = false;
  go.construction = c;
  AspectGraph graph(scene.mesh, scene.lights[0].polygon, go);
  BackprojectionTraversal traversal(graph);
  r.total = seconds_since(t0);
  r.cpu = cpu_seconds() - cpu0;
  r.stats = graph.stats();
  r.cast = r.stats.seconds_cast;
  r.arrange = r.stats.seconds_arrange;
  r.structures = traversal.stats().seconds;
  r.traversal = traversal.stats();
  for (int k = 0; k < kSurfaceKinds; ++k) {
    r.surfaces += r.stats.cast.surfaces[k];
    r.cast_count += r.stats.cast.candidates[k];
  }
  r.curves = graph.curves().size();
  r.regions = graph.regions().size();
  r.curve_list = graph.curves();
  r.digest = digest_of(graph, traversal);
  return r;
}

bool same_curves(const std::vector<Curve>& a, const std::vector<Curve>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const Curve &x = a[i], &y = b[i];
    if (x.face != y.face || x.kind != y.kind || x.generators != y.generators || x.order != y.order || x.a.x != y.a.x ||
        x.a.y != y.a.y || x.a.z != y.a.z || x.b.x != y.b.x || x.b.y != y.b.y || x.b.z != y.b.z)
      return false;
  }
  return true;
}

// --csv: one line per run, for tools/plot_sweep.sh.
FILE* csv = nullptr;

// The second table: the per-face phases (arrangements, region structures) in wall and CPU
// seconds, their parts, and their CPU per output feature.
std::vector<std::string> phase_rows;

void phase_row(const std::string& name, const Scene& scene, const char* construction, const Run& r) {
  const AspectStats& a = r.stats;
  const TraversalStats& t = r.traversal;
  const double cpu = a.cpu_seconds_arrange + t.cpu_seconds;
  char line[1024];
  std::snprintf(line, sizeof line,
                "| %s | %zu | %s | %zu | %zu | %.2f / %.2f | %.2f / %.2f / %.2f / %.2f | %.2f / %.2f | %zu / %zu / %zu | %.2f | %.2f | %.2f | %.0f | %016llx |",
                name.c_str(), scene.mesh.faces.size(), construction, r.curves, r.regions, a.seconds_arrange,
                a.cpu_seconds_arrange, a.seconds_snap, a.seconds_insert, a.seconds_locators, a.seconds_samples,
                t.seconds, t.cpu_seconds, t.roots, t.fallbacks, t.ambiguous, t.seconds_oracle, t.seconds_walks - t.seconds_oracle,
                t.seconds_store, 1e6 * cpu / double(std::max<size_t>(1, r.curves + r.regions)), (unsigned long long)r.digest);
  phase_rows.push_back(line);
}

void csv_line(const std::string& name, const Scene& scene, const char* construction, const Run& r) {
  if (!csv) return;
  std::fprintf(csv, "%s,%zu,%s,%lld,%lld,%zu,%zu,%.3f,%.3f,%.3f,%ld,%.2f\n", name.c_str(), scene.mesh.faces.size(),
               construction, r.cast_count, r.surfaces, r.curves, r.regions, r.cast, r.total, r.cpu, peak_rss_mib(),
               1e6 * r.cpu / double(std::max<size_t>(1, r.curves + r.regions)));
  std::fflush(csv);
}

void row(const std::string& name, const Scene& scene, bool reference) {
  std::fprintf(stderr, "bench_sweep: %s, %zu faces: the sweep%s ...\n", name.c_str(), scene.mesh.faces.size(),
               reference ? ", then the reference" : "");
  const Run s = build(scene, Construction::sweep);
  const SweepStats& sw = s.stats.sweep;
  const double per_feature = 1e6 * s.total / double(std::max<size_t>(1, s.curves + s.regions));
  std::printf("| %s | %zu | sweep | %lld | %lld | %zu | %zu | %lld / %lld | %.1f / %lld | %.2f | %.2f | %.2f | %.2f | %.2f | %ld | %.1f |",
              name.c_str(), scene.mesh.faces.size(), s.cast_count, s.surfaces, s.curves, s.regions, sw.vertex_events,
              sw.edge_events + sw.refinements,
              sw.vertex_events + sw.edge_events ? double(sw.backprojection_vertices) / double(sw.vertex_events + sw.edge_events + sw.refinements) : 0.0,
              sw.backprojection_max, sw.seconds_vertices + sw.seconds_edges, s.cast, s.total, s.cpu, s.arrange + s.structures,
              peak_rss_mib(), per_feature);
  std::printf(" unresolved %lld, rounds %lld, forced %lld; cast/exist:", sw.unresolved, sw.rounds, sw.forced_events);
  for (int k = 0; k < kSurfaceKinds; ++k)
    std::printf(" %s %lld/%lld", to_string(SurfaceKind(k)), s.stats.cast.candidates[k], s.stats.cast.surfaces[k]);
  std::printf(" |\n");
  std::fflush(stdout);
  csv_line(name, scene, "sweep", s);
  phase_row(name, scene, "sweep", s);
  if (!reference) return;
  const Run r = build(scene, Construction::reference);
  std::printf("| %s | %zu | reference | %lld | %lld | %zu | %zu | – | – | – | %.2f | %.2f | %.2f | %.2f | %ld | %.1f | identical curves: %s, %.1fx |\n",
              name.c_str(), scene.mesh.faces.size(), r.cast_count, r.surfaces, r.curves, r.regions, r.cast, r.total, r.cpu,
              r.arrange + r.structures, peak_rss_mib(), 1e6 * r.total / double(std::max<size_t>(1, r.curves + r.regions)),
              same_curves(s.curve_list, r.curve_list) ? "yes" : "NO", r.total / s.total);
  std::fflush(stdout);
  csv_line(name, scene, "reference", r);
  phase_row(name, scene, "reference", r);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> stacks = {10}, boxes = {20, 40, 80}, spheres = {};
  int layers = 2, reference_faces = 1300;
  uint64_t seed = 1;
  bool no_reference = false;
  CLI::App app("bench_sweep: the σ-aspect graph by the sweep against the reference construction, complete "
               "(curves, arrangements, structures by the traversal), light 0; prints a Markdown table",
               "bench_sweep");
  app.add_option("--stacks", stacks, "box stacks: k × k boxes per layer (the 1,202 / 3,074 / 4,802 / 6,914-face series is 10,16,20,24: 16 alone took 406 CPU s, docs/sweep.md; 20 and 24 are not measured)")->delimiter(',');
  app.add_option("--layers", layers, "layers of each box stack")->check(CLI::Range(1, 100));
  app.add_option("--boxes", boxes, "random-box scenes (renderer/random_boxes.hpp)")->delimiter(',');
  app.add_option("--spheres", spheres, "geodesic spheres on a floor: subdivisions (2: 320, 3: 1,280, 4: 5,120 triangles)")
      ->delimiter(',');
  app.add_option("--seed", seed, "random boxes' seed");
  app.add_option("--reference-faces", reference_faces, "also run the reference construction up to this many faces");
  app.add_flag("--no-reference", no_reference, "the sweep only");
  std::string csv_path;
  app.add_option("--csv", csv_path, "also write the runs as CSV (scene, faces, construction, surfaces cast, exist, "
                                    "curves, regions, cast s, total s, CPU s, peak MiB, CPU µs per curve+region)");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  if (no_reference) reference_faces = -1;
  if (!csv_path.empty()) {
    csv = std::fopen(csv_path.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "bench_sweep: cannot write %s\n", csv_path.c_str());
      return 1;
    }
    std::fprintf(csv, "scene,faces,construction,cast,exist,curves,regions,cast_s,total_s,cpu_s,peak_mib,cpu_us_per_feature\n");
  }
  std::printf("| scene | faces | construction | surfaces cast | exist | curves | regions | events vertex / edge | "
              "backprojection mean / max | enumerate s | cast s | total s | CPU s | arrangements + structures s | peak MiB | "
              "µs per curve+region | |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int k : stacks) {
    const Scene scene = box_stack(k, layers);
    row("box stack " + std::to_string(k) + "x" + std::to_string(k) + "x" + std::to_string(layers), scene,
        int(scene.mesh.faces.size()) <= reference_faces);
  }
  for (int n : boxes) {
    const Scene scene = random_boxes(n, seed);
    row("random boxes " + std::to_string(n), scene, int(scene.mesh.faces.size()) <= reference_faces);
  }
  for (int sub : spheres) {
    const Scene scene = geodesic_sphere(sub);
    row("geodesic sphere " + std::to_string(sub), scene, int(scene.mesh.faces.size()) <= reference_faces);
  }
  std::printf("\nPer-face phases (CPU summed over both cores; parts summed over faces or walks):\n\n"
              "| scene | faces | construction | curves | regions | arrangements wall / CPU s | "
              "snap / insert / locators / samples s | structures wall / CPU s | roots / fallbacks (ambiguous) | oracle CPU s | "
              "walk without oracle CPU s | store s | CPU µs per curve+region | output digest |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& line : phase_rows) std::printf("%s\n", line.c_str());
  return 0;
}
