// The output-sensitive construction's fixed point: enumerate, cast what is new, cut the
// edges where the new surfaces cross them, walk those edges again (sweep.hpp).
#include <algorithm>
#include <set>
#include <tuple>

#include "penumbra/aspect/face_crossings.hpp"
#include "penumbra/aspect/sweep.hpp"

namespace penumbra {
namespace {

// What `b` adds to `a` (both sorted, unique), appended to `a`; returns the new ones.
template <class T>
std::vector<T> merge_new(std::vector<T>& a, const std::vector<T>& b) {
  std::vector<T> fresh;
  std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(fresh));
  std::vector<T> all;
  std::merge(a.begin(), a.end(), fresh.begin(), fresh.end(), std::back_inserter(all));
  a = std::move(all);
  return fresh;
}

struct Fresh {
  SurfaceEnumeration s;
  bool empty() const { return s.size() == 0; }
};

Fresh absorb(SurfaceEnumeration& all, const SurfaceEnumeration& found) {
  Fresh f;
  f.s.light_vertex_edge = merge_new(all.light_vertex_edge, found.light_vertex_edge);
  f.s.light_edge_vertex = merge_new(all.light_edge_vertex, found.light_edge_vertex);
  f.s.scene_edge_vertex = merge_new(all.scene_edge_vertex, found.scene_edge_vertex);
  f.s.light_triples = merge_new(all.light_triples, found.light_triples);
  f.s.scene_triples = merge_new(all.scene_triples, found.scene_triples);
  f.s.parallel_pairs = merge_new(all.parallel_pairs, found.parallel_pairs);
  return f;
}

// The casters' own orders (ev_caster.cpp, eee_caster.cpp), so that curves cast in rounds
// come out as one reference run would give them.
void sort_ev(std::vector<Curve>& out) {
  std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
    return std::tie(x.face, x.kind, x.generators, x.a.x, x.a.y, x.a.z, x.b.x, x.b.y, x.b.z) <
           std::tie(y.face, y.kind, y.generators, y.a.x, y.a.y, y.a.z, y.b.x, y.b.y, y.b.z);
  });
}
void sort_eee(std::vector<Curve>& out) {
  std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
    return std::tie(x.face, x.generators, x.a.x, x.a.y, x.a.z) < std::tie(y.face, y.generators, y.a.x, y.a.y, y.a.z);
  });
}

// Curves grouped by surface (kind, then generators), for SweepEnumerator::crossings.
std::vector<Curve> by_surface(std::vector<Curve> c) {
  std::stable_sort(c.begin(), c.end(), [](const Curve& x, const Curve& y) {
    return std::tie(x.kind, x.generators) < std::tie(y.kind, y.generators);
  });
  return c;
}

}  // namespace

std::vector<Curve> cast_swept_surfaces(const Polyhedra& mesh, const LightPolygon& light, const EeeParams& eee,
                                       CastStats* cast_stats, SweepStats* sweep_stats) {
  SweepStats local;
  SweepStats& st = sweep_stats ? *sweep_stats : local;
  const SweepEnumerator sweep(mesh, light);
  SurfaceEnumeration all;
  std::vector<Curve> ev, triples;
  std::vector<std::vector<double>> forced(mesh.edges.size());
  std::vector<int> walk(mesh.edges.size());
  for (int e = 0; e < int(mesh.edges.size()); ++e) walk[e] = e;
  Fresh fresh = absorb(all, sweep.vertices(st));
  bool first = true;
  for (;;) {
    const Fresh found = absorb(all, sweep.edges(walk, forced, st));
    ++st.rounds;
    // Cast what is new: the vertex events' surfaces with the first round's.
    SurfaceEnumeration cast = found.s;
    if (first) {
      auto join = [](auto& a, const auto& b) {
        a.insert(a.end(), b.begin(), b.end());
        std::sort(a.begin(), a.end());
        a.erase(std::unique(a.begin(), a.end()), a.end());
      };
      join(cast.light_vertex_edge, fresh.s.light_vertex_edge);
      join(cast.light_edge_vertex, fresh.s.light_edge_vertex);
      join(cast.scene_edge_vertex, fresh.s.scene_edge_vertex);
      join(cast.light_triples, fresh.s.light_triples);
      join(cast.scene_triples, fresh.s.scene_triples);
      join(cast.parallel_pairs, fresh.s.parallel_pairs);
    }
    if (cast.size() == 0 && !first) break;
    EvSurfaceList list;
    list.light_vertex_edge = &cast.light_vertex_edge;
    list.light_edge_vertex = &cast.light_edge_vertex;
    list.scene_edge_vertex = &cast.scene_edge_vertex;
    list.parallel_pairs = &cast.parallel_pairs;
    list.other_families = first;  // the families cast the reference way, once
    const auto new_ev = cast_ev_surfaces_listed(mesh, light, list, cast_stats);
    const auto new_triples = cast_eee_surfaces_listed(mesh, light, eee, cast.light_triples, cast.scene_triples, cast_stats);
    first = false;
    // Where the new surfaces cross edges: walk those edges again with the new cuts.
    std::vector<Curve> fresh_curves = new_ev;
    fresh_curves.insert(fresh_curves.end(), new_triples.begin(), new_triples.end());
    ev.insert(ev.end(), new_ev.begin(), new_ev.end());
    triples.insert(triples.end(), new_triples.begin(), new_triples.end());
    const auto cuts = sweep.crossings(by_surface(std::move(fresh_curves)));
    walk.clear();
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      if (cuts[e].empty()) continue;
      const size_t before = forced[e].size();
      forced[e].insert(forced[e].end(), cuts[e].begin(), cuts[e].end());
      std::sort(forced[e].begin(), forced[e].end());
      forced[e].erase(std::unique(forced[e].begin(), forced[e].end()), forced[e].end());
      if (forced[e].size() > before) {
        st.forced_events += long(forced[e].size() - before);
        walk.push_back(e);
      }
    }
    if (walk.empty()) break;
  }
  sort_ev(ev);
  sort_eee(triples);
  // In the order AspectGraph concatenates the reference's: EV, EEE, face crossings.
  std::vector<Curve> curves = std::move(ev);
  curves.insert(curves.end(), triples.begin(), triples.end());
  const auto crossings = cast_face_crossings(mesh, light, cast_stats);
  curves.insert(curves.end(), crossings.begin(), crossings.end());
  return curves;
}

}  // namespace penumbra
