// What the EEE polylines' chord tolerance costs: per scene and tolerance, the σ-aspect
// graph's curves, regions and build time, and the direct light through it against the
// brute-force oracle at the same random points (fraction within 1e-9 of the unoccluded
// form factor, mean and max error). EEE curves are conics (the quadric of three lines cut
// by the receiver's plane); the graph stores them as polylines whose chords stay within the
// tolerance of the curve, so points in the band between chord and conic get the
// neighbouring region's structure. Printed, not asserted (aspect/README.md has the table).
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "lit_points.hpp"
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/random_boxes.hpp"
#include "penumbra/aspect/seconds_since.hpp"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

struct Query {
  Vec3 p;
  int face;
  double exact, full;
};

// Random points on faces light 0 can reach, with the oracle's form factor there.
std::vector<Query> queries(const Scene& scene, const AspectGraph& g, int count) {
  const Polyhedra& mesh = scene.mesh;
  const OccluderSet occ(mesh, scene.lights[0].polygon);
  std::vector<Query> out;
  for (const tools::LitPoint& q : tools::random_lit_points(mesh, g, count, 5)) {
    const Vec3 n = mesh.faces[q.face].normal;
    const double full = g.light().height(q.p) > 0 ? form_factor(q.p, n, g.light().loops) : 0.0;
    out.push_back({q.p, q.face, form_factor(q.p, n, occ.visible_part(q.p, n, q.face)), full});
  }
  return out;
}

void bench(const std::string& name, const Scene& scene, const std::vector<double>& tolerances, int count) {
  std::vector<Query> pts;
  for (double tol : tolerances) {
    AspectIrradianceOptions opt;
    opt.eee.chord_tolerance = tol;
    const auto t0 = Clock::now();
    const AspectIrradiance aspect(scene.mesh, {scene.lights[0]}, opt);
    const double seconds = seconds_since(t0);
    const AspectGraph& g = aspect.graph(0);
    if (pts.empty()) pts = queries(scene, g, count);
    int within = 0;
    double sum_err = 0, sum_f = 0, max_err = 0;
    for (const Query& q : pts) {
      const Vec3 n = scene.mesh.faces[q.face].normal;
      const double f = aspect.form_factor(0, q.p, n, q.face);
      const double e = std::fabs(f - q.exact);
      within += e <= 1e-9 * q.full;
      sum_err += e;
      sum_f += q.exact;
      if (q.full > 0) max_err = std::max(max_err, e / q.full);
    }
    const AspectStats& st = g.stats();
    const long long eee_pieces = st.cast.curves[int(SurfaceKind::eee_light_edge)] + st.cast.curves[int(SurfaceKind::eee_scene)];
    std::printf("%-22s %9.0e %9.2e %8lld %8zu %8zu %7.2f %7.3f %7.3f | %6.1f%% %9.2g %9.2g\n", name.c_str(), tol,
                tol * scene.mesh.diagonal(), eee_pieces, st.curves, st.regions, seconds, st.seconds_arrange,
                aspect.traversal(0)->stats().seconds, 100.0 * within / std::max<size_t>(pts.size(), 1), sum_err / std::max(sum_f, 1e-300),
                max_err);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string root = ".";
  std::vector<std::string> scenes = {"skew_bars.gltf", "cornell.gltf"};
  std::vector<double> tolerances = {1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6};
  int boxes = 40, count = 2000;
  CLI::App app("For each scene and each EEE chord tolerance (x scene diagonal): the graph's EEE polyline\n"
                "pieces, curves, regions and build seconds (arrangements and structures broken out), and the\n"
                "direct light through it at random points against the brute force: % within 1e-9 of the\n"
                "unoccluded form factor, mean error (sum |dF| / sum F) and max error (|dF| / unoccluded F).",
                "bench_chords");
  app.add_option("REPO_ROOT", root, "the repository root (default: the current directory)")->type_name("");
  app.add_option("--tolerances", tolerances, "chord tolerances x diagonal (default 1e-3,3e-4,...,1e-6)")
      ->delimiter(',')
      ->type_name("T,T,...");
  app.add_option("--scenes", scenes, "scenes in REPO_ROOT/scenes (default skew_bars.gltf,cornell.gltf)")
      ->delimiter(',')
      ->type_name("A,B,...");
  app.add_option("--boxes", boxes, "also N random boxes (default 40; 0 leaves them out)")->type_name("N")->check(CLI::NonNegativeNumber);
  app.add_option("--points", count, "random points on lit faces (default 2000)")->type_name("N")->check(CLI::PositiveNumber);
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  if (tolerances.empty() || count <= 0) {
    std::fprintf(stderr, "bench_chords: need at least one tolerance and one point\n");
    return 2;
  }
  std::printf("EEE chord tolerance vs cost and error, light 0, %d cores; %d random points on lit faces\n",
              tbb::this_task_arena::max_concurrency(), count);
  std::printf("%-22s %9s %9s %8s %8s %8s %7s %7s %7s | %7s %9s %9s\n", "scene", "tol/diag", "tol", "EEE pcs", "curves",
              "regions", "graph s", "arr s", "str s", "within", "mean err", "max err");
  try {
    for (const std::string& s : scenes) bench(s, load_gltf((fs::path(root) / "scenes" / s).string()), tolerances, count);
    if (boxes > 0) bench("random boxes " + std::to_string(boxes), random_boxes(boxes, 42 + boxes), tolerances, count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_chords: %s\n", e.what());
    return 1;
  }
  return 0;
}
