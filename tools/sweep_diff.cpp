// sweep_diff: the sweep construction's curves (aspect/sweep.hpp) against the reference
// construction's (every candidate cast), curves only (no arrangements or structures): the
// surfaces (kind and generating features) each misses or adds, with the missed surfaces'
// curves, whether the two curve lists are identical in order, and the sweep's own cost
// (CPU seconds, surfaces cast against those that exist, events). The reference's curves
// can be kept in a file (--reference FILE: read when it exists, else computed and
// written), since on a 1,202-face box stack they cost several times the sweep.
// --repeat N runs the sweep N times and compares each run's curve list with the first
// (the output must not depend on thread scheduling).
//
// usage: sweep_diff (--stack K [--layers L] | --boxes N [--seed S] | --scene FILE [--light I])
//                   [--reference FILE] [--sweep-out FILE] [--repeat N] [--no-reference] [--probe]
//
// --probe decides each missed surface by the brute force: at points along its reference
// curves, the exact backprojection (the oracle) just off the curve on either side; a
// surface that exists changes B across its curve (the structures differ), one that does
// not leaves B the same.
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "command_line.hpp"
#include "process_usage.hpp"
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/eee_caster.hpp"
#include "penumbra/aspect/structure.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/face_crossings.hpp"
#include "penumbra/aspect/sweep.hpp"
#include "penumbra/renderer/box_stack.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/random_boxes.hpp"

using namespace penumbra;

namespace {

using Key = std::tuple<SurfaceKind, std::array<Feature, 3>, int>;
Key key_of(const Curve& c) { return {c.kind, c.generators, c.generator_count}; }

std::string describe(const Key& k) {
  std::string s = to_string(std::get<0>(k));
  for (int i = 0; i < std::get<2>(k); ++i) {
    s += ' ';
    s += to_string(std::get<1>(k)[i]);
  }
  return s;
}

bool same_curve(const Curve& x, const Curve& y) {
  return x.face == y.face && x.kind == y.kind && x.order == y.order && x.generators == y.generators &&
         x.generator_count == y.generator_count && x.a.x == y.a.x && x.a.y == y.a.y && x.a.z == y.a.z &&
         x.b.x == y.b.x && x.b.y == y.b.y && x.b.z == y.b.z;
}

bool same_list(const std::vector<Curve>& a, const std::vector<Curve>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!same_curve(a[i], b[i])) return false;
  return true;
}

// One curve a line: face kind order count (type id)×3 a b, doubles as %a (exact).
void write_curves(const std::string& path, const std::vector<Curve>& curves) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return;
  for (const Curve& c : curves) {
    std::fprintf(f, "%d %d %d %d", c.face, int(c.kind), int(c.order), c.generator_count);
    for (const Feature& g : c.generators) std::fprintf(f, " %d %d", int(g.type), g.id);
    for (double x : {c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z}) std::fprintf(f, " %a", x);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

bool read_curves(const std::string& path, std::vector<Curve>& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    Curve c;
    int kind, order;
    is >> c.face >> kind >> order >> c.generator_count;
    c.kind = SurfaceKind(kind);
    c.order = Order(order);
    for (Feature& g : c.generators) {
      int type;
      is >> type >> g.id;
      g.type = Feature::Type(type);
    }
    std::string xs[6];
    for (auto& x : xs) is >> x;
    if (!is) return false;
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = std::strtod(xs[i].c_str(), nullptr);
    c.a = {v[0], v[1], v[2]};
    c.b = {v[3], v[4], v[5]};
    out.push_back(c);
  }
  return true;
}

// B just off each of `curves` on both sides, at a few points along it, offset by δ
// (relative to the scene's diagonal) across the curve within its face.
void probe_surface(const Polyhedra& mesh, const LightPolygon& light, const std::vector<const Curve*>& curves) {
  const OccluderSet occ(mesh, light);
  const double diag = mesh.diagonal();
  int shown = 0;
  for (const Curve* c : curves) {
    if (shown >= 3) break;
    ++shown;
    const Face& face = mesh.faces[c->face];
    const Vec3 t = c->b - c->a;
    if (!(length(t) > 0)) continue;
    const Vec3 across = normalize(cross(face.normal, t));
    for (double f : {0.1, 0.5, 0.9})
      for (double rel : {1e-7, 1e-10}) {
        const Vec3 p = c->a + f * t, p0 = p - (rel * diag) * across, p1 = p + (rel * diag) * across;
        const Structure s0 = canonical(structure_of(occ.backprojection(p0, face.normal, c->face)));
        const Structure s1 = canonical(structure_of(occ.backprojection(p1, face.normal, c->face)));
        std::printf("    at %.1f, off %.0e: %s", f, rel, s0 == s1 ? "same B: " : "B changes: ");
        std::printf("%s", to_string(s0).c_str());
        if (s0 != s1) std::printf("  ->  %s", to_string(s1).c_str());
        std::printf("\n");
      }
  }
}

long long total(const long long (&a)[kSurfaceKinds]) {
  long long s = 0;
  for (long long x : a) s += x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int stack = 0, layers = 2, boxes = 0, light_index = 0, repeat = 1;
  uint64_t seed = 1;
  std::string scene_path, reference_path, sweep_path;
  bool no_reference = false, probe = false;
  CLI::App app("sweep_diff: the sweep construction's curves against the reference's, with the sweep's cost",
               "sweep_diff");
  app.add_option("--stack", stack, "box stack of K × K boxes per layer");
  app.add_option("--layers", layers, "the box stack's layers");
  app.add_option("--boxes", boxes, "random boxes (renderer/random_boxes.hpp)");
  app.add_option("--seed", seed, "random boxes' seed");
  app.add_option("--scene", scene_path, "a glTF scene");
  app.add_option("--light", light_index, "which light");
  app.add_option("--reference", reference_path, "the reference's curves: read if the file exists, else written");
  app.add_option("--sweep-out", sweep_path, "write the sweep's curves (the first run's) to this file");
  app.add_option("--repeat", repeat, "run the sweep this many times; each run's curves must equal the first's");
  app.add_flag("--no-reference", no_reference, "the sweep only (cost, determinism)");
  app.add_flag("--probe", probe, "decide each missed surface by the brute force across its curves");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  const Scene scene = stack > 0     ? box_stack(stack, layers)
                      : boxes > 0   ? random_boxes(boxes, seed)
                                    : load_gltf(scene_path);
  const LightPolygon& light = scene.lights.at(size_t(light_index)).polygon;
  std::printf("faces %zu, edges %zu\n", scene.mesh.faces.size(), scene.mesh.edges.size());

  std::vector<Curve> swept;
  for (int run = 0; run < repeat; ++run) {
    CastStats cs;
    SweepStats st;
    const double c0 = cpu_seconds();
    std::vector<Curve> curves = cast_swept_surfaces(scene.mesh, light, {}, &cs, &st);
    const double cpu = cpu_seconds() - c0;
    std::printf("sweep run %d: %.2f CPU s, surfaces cast %lld, exist %lld, curves %zu; vertex events %lld, edge events "
                "%lld, cuts %lld, rounds %lld\n",
                run + 1, cpu, total(cs.candidates), total(cs.surfaces), curves.size(), st.vertex_events, st.edge_events,
                st.forced_events, st.rounds);
    if (run == 0) {
      swept = std::move(curves);
    } else if (!same_list(swept, curves)) {
      size_t i = 0;
      while (i < std::min(swept.size(), curves.size()) && same_curve(swept[i], curves[i])) ++i;
      std::printf("  NOT the first run's curve list: first difference at %zu of %zu\n", i, swept.size());
    }
  }
  if (!sweep_path.empty()) write_curves(sweep_path, swept);
  if (no_reference) return 0;

  std::vector<Curve> ref;
  if (reference_path.empty() || !read_curves(reference_path, ref)) {
    ref.clear();
    CastStats rs;
    const double c0 = cpu_seconds();
    ref = cast_ev_surfaces(scene.mesh, light, &rs);
    const auto eee = cast_eee_surfaces(scene.mesh, light, {}, &rs);
    ref.insert(ref.end(), eee.begin(), eee.end());
    const auto crossings = cast_face_crossings(scene.mesh, light, &rs);
    ref.insert(ref.end(), crossings.begin(), crossings.end());
    std::printf("reference: %.2f CPU s, surfaces cast %lld, exist %lld, curves %zu\n", cpu_seconds() - c0,
                total(rs.candidates), total(rs.surfaces), ref.size());
    if (!reference_path.empty()) write_curves(reference_path, ref);
  } else {
    std::printf("reference: %zu curves read from %s\n", ref.size(), reference_path.c_str());
  }
  std::map<Key, std::vector<const Curve*>> a, b;
  for (const Curve& c : ref) a[key_of(c)].push_back(&c);
  for (const Curve& c : swept) b[key_of(c)].push_back(&c);
  size_t missing = 0, extra = 0;
  std::map<SurfaceKind, int> missing_by_kind;
  for (const auto& [k, curves] : a) {
    if (b.count(k)) continue;
    ++missing;
    ++missing_by_kind[std::get<0>(k)];
    std::printf("missing %s:", describe(k).c_str());
    for (const Curve* c : curves)
      std::printf(" [face %d (%.9g %.9g %.9g)-(%.9g %.9g %.9g) length %.3g]", c->face, c->a.x, c->a.y, c->a.z, c->b.x,
                  c->b.y, c->b.z, length(c->b - c->a));
    std::printf("\n");
    if (probe) probe_surface(scene.mesh, light, curves);
  }
  for (const auto& [k, curves] : b)
    if (!a.count(k)) {
      ++extra;
      std::printf("extra %s\n", describe(k).c_str());
    }
  std::printf("surfaces: reference %zu, sweep %zu, missing %zu", a.size(), b.size(), missing);
  for (const auto& [kind, n] : missing_by_kind) std::printf(" (%s %d)", to_string(kind), n);
  std::printf(", extra %zu; curve lists identical: %s\n", extra, same_list(ref, swept) ? "yes" : "no");
  return missing == 0 && extra == 0 ? 0 : 1;
}
