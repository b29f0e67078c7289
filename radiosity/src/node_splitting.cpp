// The mesh from the refined triangulations: one node per fan of elements between D0 curves
// around each vertex (the light jumps across D0 curves, so each side gets its own copy), and
// one node per element at a corner of the D0 curves (see d0_corner).
#include "face_mesher.hpp"

#include <tbb/parallel_for.h>

#include <cmath>

namespace penumbra::mesher {
namespace {

// At a corner of the D0 curves — two D0 edges meeting at an angle, or three or more meeting
// (a box's footprint corner on the floor, boxes touching) — the light's limit at the vertex
// depends on the direction of approach: the body resting there hides a share of the
// hemisphere set by the angle to its faces alone, however close the point. One value per
// fan stands for none of its elements (on the Cornell box's floor, beside the short block's
// dark face, the node's value was three times the light's limit along that face), so there
// every element gets its own node, each taking the limit inside its element.
// `d0_directions` holds the directions of the D0 edges at the vertex.
bool d0_corner(const std::vector<P2>& d0_directions) {
  if (d0_directions.size() < 2) return false;  // inside a fan, or a D0 curve's free end
  if (d0_directions.size() > 2) return true;
  const P2 a = d0_directions[0], b = d0_directions[1];
  const double la = std::hypot(a.x, a.y), lb = std::hypot(b.x, b.y);
  // Straight on within 1e-6 rad: the two pieces of one D0 line.
  return !(la > 0 && lb > 0) || (a.x * b.x + a.y * b.y) / (la * lb) > -1 + 5e-13;
}

}  // namespace

DiscontinuityMesh assemble(Refiner& r, std::chrono::steady_clock::time_point t0) {
  DiscontinuityMesh out;
  const size_t nf = r.faces.size();
  std::vector<std::vector<MeshNode>> nodes(nf);
  std::vector<std::vector<MeshElement>> elements(nf);
  std::vector<size_t> duplicated(nf, 0), dropped(nf, 0);
  std::vector<double> dropped_area(nf, 0);
  tbb::parallel_for(size_t(0), nf, [&](size_t k) {
    FaceMesher& fm = r.faces[k];
    for (FaceH f : fm.domain)
      for (int i = 0; i < 3; ++i) f->info().node[i] = -1;
    auto keep = [&](FaceH f) { return f->info().in_domain() && fm.area_of(f) >= std::max(fm.area_tol, 0.0) && fm.area_of(f) > 0; };
    std::map<std::pair<double, double>, int> smooth_nodes;
    // Around each vertex, the incident in-domain faces in fans separated by D0 edges and by
    // the outside; one node per fan that holds a kept element.
    for (auto v = fm.cdt.finite_vertices_begin(); v != fm.cdt.finite_vertices_end(); ++v) {
      std::vector<FaceH> around;
      auto fc = fm.cdt.incident_faces(v), done = fc;
      do around.push_back(fc); while (++fc != done);
      const size_t m = around.size();
      std::vector<char> cut(m, 0);   // cut[j]: a separator between around[j] and around[j+1]
      bool any_cut = false, any_in = false;
      std::vector<P2> d0_directions;
      for (size_t j = 0; j < m; ++j) {
        FaceH a = around[j], b = around[(j + 1) % m];
        any_in |= a->info().in_domain();
        if (!a->info().in_domain() || !b->info().in_domain()) { cut[j] = 1; any_cut = true; continue; }
        const int iv = a->index(v);
        const int e = a->neighbor(CDTP::ccw(iv)) == b ? CDTP::ccw(iv) : CDTP::cw(iv);
        if (fm.is_d0(a, e)) {
          cut[j] = 1;
          any_cut = true;
          const P2 w = fm.pt(a, 3 - e - iv), o = approx(v->point());
          d0_directions.push_back({w.x - o.x, w.y - o.y});
        }
      }
      if (!any_in) continue;
      const bool corner = v->info().on_d0 && d0_corner(d0_directions);
      size_t start = 0;
      if (any_cut) while (!cut[(start + m - 1) % m]) ++start;  // begin right after a cut
      int node = -1, fans_with_nodes = 0;
      const P2 q = approx(v->point());
      for (size_t s = 0; s < m; ++s) {
        const size_t j = (start + s) % m;
        FaceH a = around[j];
        if (a->info().in_domain() && keep(a)) {
          if (node < 0) {
            // Two vertices a rounding apart (crossings of three curves computed from different
            // pairs) round to one position: off D0 curves the light is continuous there, so
            // they are one node.
            auto same = v->info().on_d0 ? smooth_nodes.end() : smooth_nodes.find({q.x, q.y});
            if (same != smooth_nodes.end()) {
              node = same->second;
            } else {
              node = int(nodes[k].size());
              nodes[k].push_back({fm.place(v), int(k)});
              if (!v->info().on_d0) smooth_nodes.emplace(std::pair<double, double>(q.x, q.y), node);
            }
            ++fans_with_nodes;
          }
          a->info().node[a->index(v)] = node;
        }
        if (cut[j] || corner) node = -1;
      }
      if (v->info().on_d0 && fans_with_nodes > 1) duplicated[k] += fans_with_nodes - 1;
    }
    for (FaceH f : fm.domain) {
      if (!keep(f)) { ++dropped[k]; dropped_area[k] += std::max(fm.scene_area(f), 0.0); continue; }
      // The area of the placed nodes' triangle (they tile the face, see place()).
      const std::array<int, 3> n{f->info().node[0], f->info().node[1], f->info().node[2]};
      const Vec3 a = nodes[k][n[0]].position, b = nodes[k][n[1]].position, c = nodes[k][n[2]].position;
      elements[k].push_back({n, int(k), 0.5 * dot(cross(b - a, c - a), fm.normal)});
    }
  });
  out.face_elements.resize(nf);
  for (size_t k = 0; k < nf; ++k) {
    const int base = int(out.nodes.size());
    out.nodes.insert(out.nodes.end(), nodes[k].begin(), nodes[k].end());
    for (MeshElement e : elements[k]) {
      for (int& n : e.nodes) n += base;
      out.face_elements[k].push_back(int(out.elements.size()));
      out.elements.push_back(e);
    }
    out.stats.constraint_segments += r.faces[k].constraint_segments;
    out.stats.d0_duplicated_nodes += duplicated[k];
    out.stats.refinement_steps += r.faces[k].steps;
    out.stats.light_evaluations += r.faces[k].evaluations;
    out.stats.curves_dropped += r.faces[k].curves_dropped;
    out.stats.dropped_elements += dropped[k];
    out.stats.dropped_area += dropped_area[k];
  }
  out.diagonal = r.unit;
  out.stats.nodes = out.nodes.size();
  out.stats.elements = out.elements.size();
  out.stats.seconds = seconds_since(t0);
  return out;
}

}  // namespace penumbra::mesher
