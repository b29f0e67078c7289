// A candidate structure's geometry at a region's sample q: each generator's line in σ's
// plane frame, a cycle instantiated as a 2D ring, and how a ring meets a projected occluder
// edge. Private to radiosity/src.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "traversal_context.hpp"

namespace penumbra::traversal {

// A generator's line in σ's frame at q, a·x + b·y + c with (a, b) unit, oriented so that
// the visible side is positive (`oriented` false when that could not be told).
struct Line {
  double a = 0, b = 0, c = 1;
  bool ok = false, oriented = true;
  double at(Vec2 x) const { return a * x.x + b * x.y + c; }
};

inline Line line_of(const Context& C, Generator g, Vec3 q, Vec3 n) {
  const LightPolygon& L = C.L;
  Line l;
  auto plane = [&](Vec3 m, Vec3 x0) { l.a = dot(m, L.u); l.b = dot(m, L.v); l.c = dot(m, L.origin - x0); };
  switch (g.kind) {
    case Kind::light_edge: {
      if (g.id < 0 || g.id >= int(C.light_edges.size())) return l;
      const Vec2 a = C.light_edges[g.id][0], b = C.light_edges[g.id][1];
      l.a = -(b.y - a.y); l.b = b.x - a.x; l.c = -(l.a * a.x + l.b * a.y);
      break;
    }
    case Kind::scene_edge: {
      if (g.id < 0 || g.id >= int(C.mesh.edges.size())) return l;
      const Vec3 a = C.mesh.vertices[C.mesh.edges[g.id].v0], b = C.mesh.vertices[C.mesh.edges[g.id].v1];
      const Vec3 m = cross(a - q, b - a);
      plane(m, q);
      // The occluding faces lie on one side of Π(q, e) near e; the visible side is the other.
      int side = 0;
      for (const auto& [f, inward] : C.edge_inward[g.id]) {
        const double s = dot(m, inward);
        if (std::fabs(s) <= 1e-14 * length(m) * length(inward)) continue;
        const int sg = s > 0 ? 1 : -1;
        if (side == 0) side = sg;
        else if (side != sg) return l;  // not a silhouette from q
      }
      if (side == 0) l.oriented = false;
      else if (side > 0) { l.a = -l.a; l.b = -l.b; l.c = -l.c; }
      break;
    }
    case Kind::horizon: plane(n, q); break;
    case Kind::face_in_light_plane: {
      if (g.id < 0 || g.id >= int(C.mesh.faces.size())) return l;
      const Face& f = C.mesh.faces[g.id];
      l.a = dot(f.normal, L.u); l.b = dot(f.normal, L.v); l.c = dot(f.normal, L.origin) - f.offset;
      const double hq = dot(f.normal, q) - f.offset;
      if (std::fabs(hq) <= 1e-12 * C.diag) return l;
      if (hq < 0) { l.a = -l.a; l.b = -l.b; l.c = -l.c; }
      break;
    }
    case Kind::unknown: return l;
  }
  const double len = std::hypot(l.a, l.b);
  if (!(len > 0) || !std::isfinite(len)) return l;
  l.a /= len; l.b /= len; l.c /= len;
  l.ok = true;
  return l;
}

inline bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto orient = [](Vec2 p, Vec2 q, Vec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// A candidate cycle instantiated at q: its vertices on σ's plane and its signed area.
struct Ring2 {
  std::vector<Vec2> pts;
  double area = 0;
  size_t segments = size_t(-1);  // its entries in ValidatorMemo::segments, once computed
};

// What one ring contributes to the check of one projected occluder edge: the parameters
// where it crosses the edge, and its winding number (and nearness, once asked) at the
// edge's midpoint, which is where the check looks when no ring crosses the edge.
struct SegmentHits {
  uint32_t begin = 0, count = 0;  // in ValidatorMemo::hits
  int winding = 0;
  int8_t near = -1;               // distance to the midpoint ≤ the margin; -1: not computed
};

}  // namespace penumbra::traversal
