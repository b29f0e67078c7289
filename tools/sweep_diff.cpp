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
// usage: sweep_diff (--stack K [--layers L] | --boxes N [--seed S] | --crowd N [--seed S] | --scene FILE)
//                   [--light I] [--reference FILE] [--sweep-out FILE] [--repeat N] [--no-reference]
//                   [--probe [--offsets R,...] [--pieces K] [--rings] [--scan R]]
//
// --probe decides each missed surface by the brute force: at points along its reference
// curves (the first K pieces), the exact backprojection (the oracle) just off the curve on
// either side, R × the diagonal away; a surface that exists changes B across its curve
// (the structures differ), one that does not leaves B the same. The unoccluded-relative
// difference of the form factors on the two sides is printed with it.
#include <algorithm>
#include <cmath>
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
#include "penumbra/renderer/random_crowd.hpp"
#include "penumbra/radiosity/lambert.hpp"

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
void probe_surface(const Polyhedra& mesh, const LightPolygon& light, const std::vector<const Curve*>& curves,
                   const std::vector<double>& offsets, int pieces, bool rings, double scan) {
  const OccluderSet occ(mesh, light);
  const double diag = mesh.diagonal();
  int shown = 0;
  for (const Curve* c : curves) {
    if (shown >= pieces) break;
    ++shown;
    const Face& face = mesh.faces[c->face];
    const Vec3 t = c->b - c->a;
    if (!(length(t) > 0)) continue;
    const Vec3 across = normalize(cross(face.normal, t));
    // --scan R: B at 41 offsets from −R to R × the diagonal across the chord, each change of
    // structure with the offsets it lies between. An EEE curve is a chord of a conic, up to
    // the chord tolerance (1e-6 × the diagonal) off it, so the offsets above can all lie on
    // one side of the surface; the scan shows where B really changes.
    if (scan > 0)
      for (double f : {0.1, 0.5, 0.9}) {
        const Vec3 p = c->a + f * t;
        Structure prev;
        double prev_off = 0;
        std::printf("    piece %d at %.1f, scan ±%.0e:", shown, f, scan);
        for (int k = -20; k <= 20; ++k) {
          const double off = scan * k / 20.0;
          const Structure st = canonical(structure_of(occ.backprojection(p + (off * diag) * across, face.normal, c->face)));
          if (k == -20) std::printf(" %s", to_string(st).c_str());
          else if (st != prev) std::printf("  | %.2e..%.2e -> %s", prev_off, off, to_string(st).c_str());
          prev = st;
          prev_off = off;
        }
        std::printf("\n");
      }
    for (double f : {0.1, 0.5, 0.9})
      for (double rel : offsets) {
        const Vec3 p = c->a + f * t, p0 = p - (rel * diag) * across, p1 = p + (rel * diag) * across;
        const Backprojection b0 = occ.backprojection(p0, face.normal, c->face);
        const Backprojection b1 = occ.backprojection(p1, face.normal, c->face);
        const Structure s0 = canonical(structure_of(b0)), s1 = canonical(structure_of(b1));
        const double full = form_factor(p, face.normal, light.loops);
        const double jump = full > 0 ? (form_factor(p1, face.normal, b1.rings) - form_factor(p0, face.normal, b0.rings)) / full : 0;
        std::printf("    piece %d at %.1f, off %.0e (F jump %.2e): %s", shown, f, rel, jump,
                    s0 == s1 ? "same B: " : "B changes: ");
        std::printf("%s", to_string(s0).c_str());
        if (s0 != s1) std::printf("  ->  %s", to_string(s1).c_str());
        std::printf("\n");
        if (rings)
          for (const Backprojection* b : {&b0, &b1})
            for (const Ring& r : b->rings) {
              std::printf("      %s ring:", b == &b0 ? "-" : "+");
              for (const Vec3& q : r) {
                const Vec2 u = light.to_2d(q);
                std::printf(" (%.12g %.12g)", u.x, u.y);
              }
              std::printf("\n");
            }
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
  int stack = 0, layers = 2, boxes = 0, crowd = 0, light_index = 0, repeat = 1, pieces = 3;
  std::vector<double> offsets{1e-7, 1e-10};
  uint64_t seed = 1;
  std::string scene_path, reference_path, sweep_path;
  bool no_reference = false, probe = false, rings = false;
  double scan = 0;
  std::vector<double> at;
  CLI::App app("sweep_diff: the sweep construction's curves against the reference's, with the sweep's cost",
               "sweep_diff");
  app.add_option("--stack", stack, "box stack of K × K boxes per layer");
  app.add_option("--layers", layers, "the box stack's layers");
  app.add_option("--boxes", boxes, "random boxes (renderer/random_boxes.hpp)");
  app.add_option("--crowd", crowd, "random crowd of N rotated, touching boxes (renderer/random_crowd.hpp)");
  app.add_option("--seed", seed, "random boxes' or crowd's seed");
  app.add_option("--scene", scene_path, "a glTF scene");
  app.add_option("--light", light_index, "which light");
  app.add_option("--reference", reference_path, "the reference's curves: read if the file exists, else written");
  app.add_option("--sweep-out", sweep_path, "write the sweep's curves (the first run's) to this file");
  app.add_option("--repeat", repeat, "run the sweep this many times; each run's curves must equal the first's");
  app.add_flag("--no-reference", no_reference, "the sweep only (cost, determinism)");
  app.add_flag("--probe", probe, "decide each missed surface by the brute force across its curves");
  app.add_option("--offsets", offsets, "--probe's offsets across a curve, relative to the diagonal")->delimiter(',');
  app.add_option("--pieces", pieces, "--probe's curve pieces per surface");
  app.add_option("--scan", scan, "--probe also scans B from -R to R × the diagonal across each curve");
  app.add_option("--at", at, "print B (no receiver) at these points x,y,z,... and exit")->delimiter(',');
  app.add_flag("--rings", rings, "--probe prints B's rings (σ's 2D frame) on both sides");
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  const Scene scene = stack > 0     ? box_stack(stack, layers)
                      : boxes > 0   ? random_boxes(boxes, seed)
                      : crowd > 0   ? random_crowd(crowd, seed)
                                    : load_gltf(scene_path);
  const LightPolygon& light = scene.lights.at(size_t(light_index)).polygon;
  std::printf("faces %zu, edges %zu\n", scene.mesh.faces.size(), scene.mesh.edges.size());
  if (!at.empty()) {
    // B at given points as the enumerator computes it (no receiver, horizon off).
    const OccluderSet occ(scene.mesh, light);
    for (size_t i = 0; i + 2 < at.size(); i += 3) {
      const Vec3 x{at[i], at[i + 1], at[i + 2]};
      const Backprojection b = occ.backprojection(x, -1.0 * light.normal, -1);
      std::printf("B at (%.12g %.12g %.12g): %s\n", x.x, x.y, x.z, to_string(canonical(structure_of(b))).c_str());
      for (size_t r = 0; r < b.rings.size(); ++r) {
        std::printf("  ring:");
        for (size_t k = 0; k < b.rings[r].size(); ++k) {
          const Vec2 u = light.to_2d(b.rings[r][k]);
          std::printf(" (%.9g %.9g) %s", u.x, u.y, to_string(Structure{{b.generators[r][k]}}).c_str());
        }
        std::printf("\n");
      }
    }
    return 0;
  }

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
    if (probe) {
      const auto& gens = std::get<1>(k);
      for (int i = 0; i < std::get<2>(k); ++i) {
        const Feature& g = gens[size_t(i)];
        if (g.type == Feature::Type::scene_edge) {
          const Edge& E = scene.mesh.edges[size_t(g.id)];
          const Vec3 p = scene.mesh.vertices[size_t(E.v0)], q = scene.mesh.vertices[size_t(E.v1)];
          std::printf("    %s: V%d (%.9g %.9g %.9g) - V%d (%.9g %.9g %.9g), faces", to_string(g).c_str(), E.v0, p.x, p.y,
                      p.z, E.v1, q.x, q.y, q.z);
          for (int f : E.faces) std::printf(" %d", f);
          // Other faces whose plane holds the edge and whose interior holds its midpoint
          // (a partner box's face the edge lies in: the edge is no silhouette of the union).
          const double tol = 1e-9 * scene.mesh.diagonal();
          const Vec3 mid = 0.5 * (p + q);
          for (int f = 0; f < int(scene.mesh.faces.size()); ++f) {
            const Face& F = scene.mesh.faces[size_t(f)];
            if (std::find(E.faces.begin(), E.faces.end(), f) != E.faces.end()) continue;
            if (std::fabs(dot(F.normal, p) - F.offset) > tol || std::fabs(dot(F.normal, q) - F.offset) > tol) continue;
            bool inside = false;
            for (const auto& tri : F.triangles) {
              const Vec3 a = scene.mesh.vertices[size_t(tri[0])], b = scene.mesh.vertices[size_t(tri[1])],
                         c = scene.mesh.vertices[size_t(tri[2])];
              const Vec3 n = cross(b - a, c - a);
              const double u = dot(cross(c - b, mid - b), n) / dot(n, n), v = dot(cross(a - c, mid - c), n) / dot(n, n);
              inside = inside || (u >= -1e-9 && v >= -1e-9 && u + v <= 1 + 1e-9);
            }
            std::printf("; in the plane of face %d%s", f, inside ? " (midpoint inside it)" : "");
          }
          std::printf("\n");
        } else if (g.type == Feature::Type::scene_vertex) {
          const Vec3 p = scene.mesh.vertices[size_t(g.id)];
          std::printf("    %s: (%.9g %.9g %.9g)\n", to_string(g).c_str(), p.x, p.y, p.z);
        }
      }
      probe_surface(scene.mesh, light, curves, offsets, pieces, rings, scan);
    }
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
