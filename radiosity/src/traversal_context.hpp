// The scene seen from σ, precomputed once per traversal: what validating a candidate
// structure at a region's sample needs (edges per vertex and face, which faces can occlude
// or cross σ's plane, σ's edges and probe points in its plane frame, the generators a curve
// involves). Private to radiosity/src.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <utility>
#include <vector>

#include <CGAL/box_intersection_d.h>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/aspect/light_chord.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/plane_frame.hpp"
#include "penumbra/aspect/winding.hpp"
#include "traversal_cycles.hpp"

namespace penumbra::traversal {

struct Context {
  const Polyhedra& mesh;
  const LightPolygon& L;
  double scale = 1;   // σ's size
  double diag = 1;    // the scene's
  std::vector<std::vector<int>> vertex_edges, face_edges;
  std::vector<std::vector<std::pair<int, Vec3>>> edge_inward;  // (face, direction into it)
  std::vector<char> face_occludes, face_crosses;               // some part in front of σ; cut by σ's plane
  std::vector<std::array<int, 2>> light_vertex_edges;          // flattened σ vertex → its two edges
  std::vector<std::array<Vec2, 2>> light_edges;                // flattened σ edge → its end points
  std::vector<Vec2> probes;                                    // points of σ for the global check
  /// Per mesh vertex: its faces fall into several fans joined by its edges (solids sharing
  /// a corner, an edge crossing another's): one curve of it stands for several events at
  /// once, one per fan.
  std::vector<char> several_fans;
  /// Per mesh vertex: the other edges whose segments pass through it (a box's corner lying
  /// inside another box's edge, as where two solids share part of an edge). An event at the
  /// vertex is equally an event of those edges: the critical line through the vertex meets them.
  std::vector<std::vector<int>> edges_through;
  /// Per scene edge: the other edges on its line whose segments overlap it over more than a
  /// point (two solids sharing part of an edge). Seen from any point their images overlap
  /// too, and a ring edge along the overlap is held by both; its canonical label is the
  /// lower id (docs/maths.md, "Canonical labels of collinear edges"). Edges of a row of
  /// solids on one line with gaps between them are not partners: a ring edge lies along
  /// one of them only, and that one is its label. Usually empty, so that G stays small.
  std::vector<std::vector<int>> collinear_partners;
  /// The planes in which two solids' faces touch at a shared corner only (a face at a vertex
  /// of several fans with another face at that vertex in its plane): crossing one, both
  /// solids' edges in it project onto one line and a sliver of σ can open between them
  /// (opens_contact_sliver). Each with a face lying in it; a handful per crowd of boxes.
  struct ContactPlane {
    Vec3 normal;
    double offset;
    int face;
  };
  std::vector<ContactPlane> contact_planes;

  Context(const Polyhedra& m, const LightPolygon& l) : mesh(m), L(l) {
    scale = std::sqrt(std::max(L.area, 1e-300));
    diag = std::max(mesh.diagonal(), 1e-300);
    const double eps = 1e-9 * diag;
    vertex_edges.resize(mesh.vertices.size());
    std::unordered_map<uint64_t, int> edge_of;
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      const Edge& E = mesh.edges[e];
      vertex_edges[E.v0].push_back(e);
      vertex_edges[E.v1].push_back(e);
      edge_of[(uint64_t(std::min(E.v0, E.v1)) << 32) | uint64_t(std::max(E.v0, E.v1))] = e;
    }
    face_edges.resize(mesh.faces.size());
    face_occludes.assign(mesh.faces.size(), 0);
    face_crosses.assign(mesh.faces.size(), 0);
    edge_inward.resize(mesh.edges.size());
    for (int f = 0; f < int(mesh.faces.size()); ++f) {
      const Face& F = mesh.faces[f];
      bool above = false, below = false;
      for (const auto& loop : F.loops)
        for (int v : loop) {
          const double h = L.height(mesh.vertices[v]);
          above |= h > eps;
          below |= h < -eps;
        }
      face_occludes[f] = f != L.face && above;
      face_crosses[f] = f != L.face && above && below;
      for (const auto& loop : F.loops)
        for (size_t i = 0; i < loop.size(); ++i) {
          const int a = loop[i], b = loop[(i + 1) % loop.size()];
          auto it = edge_of.find((uint64_t(std::min(a, b)) << 32) | uint64_t(std::max(a, b)));
          if (it == edge_of.end()) continue;
          face_edges[f].push_back(it->second);
          if (face_occludes[f])
            edge_inward[it->second].push_back({f, cross(F.normal, mesh.vertices[b] - mesh.vertices[a])});
        }
    }
    several_fans.assign(mesh.vertices.size(), 0);
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      // Union-find over the faces at v, joined across each edge at v.
      std::vector<int> faces;
      for (int e : vertex_edges[v]) faces.insert(faces.end(), mesh.edges[e].faces.begin(), mesh.edges[e].faces.end());
      std::sort(faces.begin(), faces.end());
      faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
      if (faces.size() < 2) continue;
      std::vector<int> parent(faces.size());
      for (size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
      auto index = [&](int f) { return int(std::lower_bound(faces.begin(), faces.end(), f) - faces.begin()); };
      auto root = [&](int i) { while (parent[i] != i) i = parent[i] = parent[parent[i]]; return i; };
      for (int e : vertex_edges[v]) {
        const auto& fs = mesh.edges[e].faces;
        for (size_t k = 1; k < fs.size(); ++k) parent[root(index(fs[k]))] = root(index(fs[0]));
      }
      int fans = 0;
      for (size_t i = 0; i < parent.size(); ++i) fans += root(int(i)) == int(i);
      several_fans[v] = fans > 1;
    }
    edges_through = edges_through_vertices(mesh, eps);
    collinear_partners = overlapping_collinear_edges(mesh, eps);
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (!several_fans[v]) continue;
      std::vector<int> at;
      for (int e : vertex_edges[v]) at.insert(at.end(), mesh.edges[e].faces.begin(), mesh.edges[e].faces.end());
      std::sort(at.begin(), at.end());
      at.erase(std::unique(at.begin(), at.end()), at.end());
      for (int f : at)
        for (int g : at)
          if (g != f && in_plane_of(f, g) && !in_contact_plane(f))
            contact_planes.push_back({mesh.faces[f].normal, mesh.faces[f].offset, f});
    }
    int base = 0;
    for (const auto& loop : L.loops_2d) {
      const int m = int(loop.size());
      for (int i = 0; i < m; ++i) {
        light_vertex_edges.push_back({base + (i + m - 1) % m, base + i});
        light_edges.push_back({loop[i], loop[(i + 1) % m]});
      }
      base += m;
    }
    Vec2 c{0, 0};
    double w = 0;
    for (const auto& t : L.triangles) {
      const Vec2 a = L.to_2d(t[0]), b = L.to_2d(t[1]), d = L.to_2d(t[2]);
      const Vec2 g{(a.x + b.x + d.x) / 3, (a.y + b.y + d.y) / 3};
      const double area = std::fabs((b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y));
      c.x += area * g.x; c.y += area * g.y; w += area;
      if (probes.size() < 4) probes.push_back(g);
    }
    // Just inside each of σ's corners (where a corner newly seen or hidden shows first).
    for (const auto& loop : L.loops_2d)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 p = loop[(i + loop.size() - 1) % loop.size()], v = loop[i], n = loop[(i + 1) % loop.size()];
        const double lp = std::hypot(p.x - v.x, p.y - v.y), ln = std::hypot(n.x - v.x, n.y - v.y);
        if (!(lp > 0) || !(ln > 0)) continue;
        const Vec2 d{(p.x - v.x) / lp + (n.x - v.x) / ln, (p.y - v.y) / lp + (n.y - v.y) / ln};
        const double ld = std::hypot(d.x, d.y);
        if (!(ld > 0)) continue;
        const Vec2 x{v.x + 1e-7 * scale * d.x / ld, v.y + 1e-7 * scale * d.y / ld};
        if (L.contains(x)) probes.push_back(x);
      }
    if (w > 0) {
      c = {c.x / w, c.y / w};
      if (L.contains(c)) probes.push_back(c);
      for (const Vec2& h : L.hull_2d) {
        const Vec2 p{0.5 * (c.x + h.x), 0.5 * (c.y + h.y)};
        if (L.contains(p)) probes.push_back(p);
      }
    }
  }

  using EdgeBox = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;
  /// Every edge's bounding box grown by `band`, with the edge's id.
  static std::vector<EdgeBox> edge_boxes_of(const Polyhedra& mesh, double band) {
    std::vector<EdgeBox> boxes;
    boxes.reserve(mesh.edges.size());
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      const Vec3 a = mesh.vertices[mesh.edges[e].v0], b = mesh.vertices[mesh.edges[e].v1];
      double lo[3] = {std::min(a.x, b.x) - band, std::min(a.y, b.y) - band, std::min(a.z, b.z) - band};
      double hi[3] = {std::max(a.x, b.x) + band, std::max(a.y, b.y) + band, std::max(a.z, b.z) + band};
      boxes.emplace_back(lo, hi, e);
    }
    return boxes;
  }

  /// Per vertex, the edges not ending at it whose segment passes within `band` of it. Edge
  /// boxes and vertex boxes (both grown by the band) are paired by CGAL's box intersection,
  /// O((V + E) log(V + E) + pairs), and each pair's distance measured. Only candidates are
  /// chosen from these edges (the validator decides which structure holds), so one more
  /// edge costs time, not exactness: a band, not an exact incidence test, since the
  /// vertices of rotated solids lie on each other's edges only to rounding.
  static std::vector<std::vector<int>> edges_through_vertices(const Polyhedra& mesh, double band) {
    using Box = EdgeBox;
    std::vector<Box> edge_boxes = edge_boxes_of(mesh, band), vertex_boxes;
    vertex_boxes.reserve(mesh.vertices.size());
    for (int v = 0; v < int(mesh.vertices.size()); ++v) {
      const Vec3 p = mesh.vertices[v];
      double lo[3] = {p.x - band, p.y - band, p.z - band}, hi[3] = {p.x + band, p.y + band, p.z + band};
      vertex_boxes.emplace_back(lo, hi, v);
    }
    std::vector<std::vector<int>> out(mesh.vertices.size());
    CGAL::box_intersection_d(edge_boxes.begin(), edge_boxes.end(), vertex_boxes.begin(), vertex_boxes.end(),
                             [&](const Box& eb, const Box& vb) {
                               const int e = eb.info(), v = vb.info();
                               const Edge& E = mesh.edges[e];
                               if (E.v0 == v || E.v1 == v) return;
                               const Vec3 a = mesh.vertices[E.v0], d = mesh.vertices[E.v1] - a, p = mesh.vertices[v];
                               const double l2 = dot(d, d);
                               const double t = l2 > 0 ? std::clamp(dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
                               if (length(a + t * d - p) <= band) out[v].push_back(e);
                             });
    for (auto& es : out) std::sort(es.begin(), es.end());
    return out;
  }

  /// Per edge, the other edges within `band` of its line whose segments overlap it over
  /// more than `band`: pairs of edge boxes (grown by the band) from CGAL's box
  /// intersection, O(E log E + pairs), each pair measured. A band, not an exact test: the
  /// edges of rotated solids lie on one line only to rounding.
  static std::vector<std::vector<int>> overlapping_collinear_edges(const Polyhedra& mesh, double band) {
    using Box = EdgeBox;
    std::vector<Box> boxes = edge_boxes_of(mesh, band);
    std::vector<std::vector<int>> out(mesh.edges.size());
    // Whether h lies within the band of e's line and overlaps e's segment by more than it.
    auto along = [&](int e, int h) {
      const Vec3 a = mesh.vertices[mesh.edges[e].v0], d = mesh.vertices[mesh.edges[e].v1] - a;
      const double l = length(d);
      if (!(l > band)) return false;
      const Vec3 u = d / l;
      double t[2];
      int k = 0;
      for (int v : {mesh.edges[h].v0, mesh.edges[h].v1}) {
        const Vec3 w = mesh.vertices[v] - a;
        if (length(cross(u, w)) > band) return false;
        t[k++] = dot(u, w);
      }
      return std::min(std::max(t[0], t[1]), l) - std::max(std::min(t[0], t[1]), 0.0) > band;
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
      const int e = x.info(), h = y.info();
      if (e != h && along(e, h) && along(h, e)) {
        out[e].push_back(h);
        out[h].push_back(e);
      }
    });
    for (auto& es : out) {
      std::sort(es.begin(), es.end());
      es.erase(std::unique(es.begin(), es.end()), es.end());
    }
    return out;
  }

  /// Whether crossing curve c can make several changes at once: it passes through a vertex
  /// where several fans meet, or it is an EEE curve two of whose scene edges lie in one plane (edges of two
  /// solids sharing part of a face: every line meeting both passes through their lines'
  /// meet, so the curve is where four lines become concurrent).
  bool several_events(const Curve& c) const {
    std::vector<int> edges;
    for (int i = 0; i < c.generator_count; ++i) {
      const Feature& ft = c.generators[i];
      if (ft.type == Feature::Type::scene_vertex && ft.id >= 0 && several_fans[ft.id]) return true;
      // A face turning edge-on: the silhouette passes from one chain of its edges to the
      // other, several generators at once when that chain has several edges: always
      // possible beyond four edges, and for three or four where a chain's seen part has
      // two (face_trades_several).
      if (ft.type == Feature::Type::scene_face && ft.id >= 0 && ft.id != L.face &&
          (face_edges[ft.id].size() > 4 || face_trades_several(ft.id, c)))
        return true;
      if (ft.type == Feature::Type::scene_edge && ft.id >= 0) edges.push_back(ft.id);
    }
    if (c.kind != SurfaceKind::eee_light_edge && c.kind != SurfaceKind::eee_scene) return false;
    for (size_t i = 0; i < edges.size(); ++i)
      for (size_t j = i + 1; j < edges.size(); ++j) {
        const Edge &a = mesh.edges[edges[i]], &b = mesh.edges[edges[j]];
        const Vec3 p = mesh.vertices[a.v0], da = mesh.vertices[a.v1] - p, db = mesh.vertices[b.v1] - mesh.vertices[b.v0];
        const Vec3 w = mesh.vertices[b.v0] - p;
        // Coplanar: the volume they span is a rounding of the edges' lengths.
        if (std::fabs(dot(cross(da, db), w)) <= 1e-12 * length(da) * length(db) * std::max(length(w), diag)) return true;
      }
    return false;
  }

  /// Whether face f, edge-on from the points of curve c (which lie in f's plane), can trade
  /// more than one generator at once there. Seen from a point P of f's plane, f's outline
  /// splits at its two extreme vertices into a near and a far chain, and crossing the plane
  /// the silhouette passes from one chain to the other (a box's face: from the edges it
  /// shares with the faces turned away to those it shares with the faces turned towards
  /// P). Of each chain only the edges whose lines from P reach σ bound the visible part:
  /// those over the window from P to σ's chord (σ ∩ f's plane). A chain has two seen edges
  /// exactly when one of its inner vertices w (not extreme from P) lies in that window;
  /// then the event replaces one generator by two, or two by two (crowd 80 seed 4: a
  /// four-sided face's silhouette from S442 to S435 S443), which no single change makes.
  /// The points P of the plane where that holds for w form the cone at w of the lines from
  /// the chord through w (beyond w), cut by the double cone where the line Pw separates
  /// w's neighbours; true when curve c's segment meets it for some w. Half-plane tests
  /// are relaxed by 1e-9 × diagonal (a curve ending on such a line counts): a face too
  /// many only costs the two-step search. Faces not convex count as trading several.
  bool face_trades_several(int f, const Curve& c) const {
    const Face& F = mesh.faces[f];
    if (!F.convex || F.loops.size() != 1) return true;
    const std::vector<int>& loop = F.loops[0];
    const PlaneFrame fr = PlaneFrame::through(mesh.vertices[loop[0]], F.normal,
                                              mesh.vertices[loop[1]] - mesh.vertices[loop[0]]);
    // σ's chord in f's plane (of its hull: a convex σ's chord, a superset otherwise). Where
    // no line of f's plane reaches σ there is no event of f; where the plane only touches a
    // hull vertex the chord is a point and no cone below is open.
    Vec3 y0, y1;
    if (!light_chord(L, F.normal, F.offset, 0, y0, y1)) return false;
    const Vec2 c0 = fr.to2(y0), c1 = fr.to2(y1);
    const Vec2 a = fr.to2(c.a), ab = fr.to2(c.b) - a;
    const double slack = 1e-9 * diag;
    // Clips t ∈ [lo, hi] of a + t·ab to the open cone at w between directions p and q
    // (less than π apart); false when nothing is left or the cone is degenerate.
    auto clip_cone = [&](Vec2 w, Vec2 p, Vec2 q, double& lo, double& hi) {
      double turn = cross(p, q);
      if (turn < 0) std::swap(p, q), turn = -turn;
      if (!(turn > 1e-12 * std::sqrt(dot(p, p) * dot(q, q)))) return false;
      // cross(p, P - w) > 0 and cross(P - w, q) > 0, each linear in t.
      for (const auto& [e, sign] : {std::pair{p, 1.0}, std::pair{q, -1.0}}) {
        const double g0 = sign * cross(e, a - w), g1 = sign * cross(e, ab);
        const double tol = slack * std::sqrt(dot(e, e));
        // g0 + t·g1 > -tol
        if (g1 > 0) lo = std::max(lo, (-tol - g0) / g1);
        else if (g1 < 0) hi = std::min(hi, (-tol - g0) / g1);
        else if (g0 <= -tol) return false;
      }
      return lo <= hi;
    };
    const size_t m = loop.size();
    for (size_t i = 0; i < m; ++i) {
      const Vec2 u = fr.to2(mesh.vertices[loop[(i + m - 1) % m]]), w = fr.to2(mesh.vertices[loop[i]]),
                 z = fr.to2(mesh.vertices[loop[(i + 1) % m]]);
      double lo = 0, hi = 1;
      if (!clip_cone(w, w - c0, w - c1, lo, hi)) continue;  // P, w, then σ's chord on one line
      // A straight vertex (its edges on one line, two generators) is extreme from no P off it.
      if (std::fabs(cross(w - u, z - w)) <= 1e-12 * std::sqrt(dot(w - u, w - u) * dot(z - w, z - w))) return true;
      // w not extreme from P: P in the polygon's angle at w, or in its opposite.
      for (const double s : {1.0, -1.0}) {
        double l = lo, h = hi;
        if (clip_cone(w, s * (w - u), s * (w - z), l, h)) return true;
      }
    }
    return false;
  }

  /// Whether face g lies in face f's plane: parallel normals (either orientation) and g's
  /// vertices at f's offset, to the rounding of the scene's size.
  bool in_plane_of(int f, int g) const {
    const Face &F = mesh.faces[f], &G = mesh.faces[g];
    if (std::fabs(std::fabs(dot(F.normal, G.normal)) - 1) > 1e-12) return false;
    for (const auto& loop : G.loops)
      for (int w : loop)
        if (std::fabs(dot(F.normal, mesh.vertices[w]) - F.offset) > 1e-9 * diag) return false;
    return true;
  }
  /// Whether face f lies in one of the contact planes.
  bool in_contact_plane(int f) const {
    for (const ContactPlane& p : contact_planes)
      if (in_plane_of(p.face, f)) return true;
    return false;
  }

  /// Whether crossing curve c can open a sliver of σ between two solids touching at a
  /// corner: c lies in one of their contact planes (both its ends within 1e-9 × diagonal of
  /// it), on a receiver outside that plane, so a point crossing c crosses the plane. There
  /// both solids' edges in the plane project onto one line, and a sliver of σ can open
  /// between them, closed by any other occluder's edge: a piece whose generators need not
  /// be those of any one crossed curve (crowd 80 seed 4: a hole of two such edges and two
  /// other boxes' edges, born across the plane's curves of those edges, none through the
  /// shared corner), so no candidate can build it. Which curve of the plane is crossed does
  /// not matter (the face's edge-on fan at the corner, at another of its vertices, through
  /// where another edge pierces it, or an EEE of two edges in it): the event is the plane.
  bool opens_contact_sliver(const Curve& c) const {
    const double tol = 1e-9 * diag;
    for (const ContactPlane& p : contact_planes) {
      if (std::fabs(dot(p.normal, c.a) - p.offset) > tol || std::fabs(dot(p.normal, c.b) - p.offset) > tol) continue;
      if (c.face >= 0 && in_plane_of(p.face, c.face)) continue;  // a receiver in the plane does not cross it
      return true;
    }
    return false;
  }

  /// The generators a curve's features can bring into or take out of a structure.
  void generators_of(const Curve& c, std::vector<Generator>& out) const {
    const size_t first = out.size();
    add_generators(c, out);
    // A scene edge's collinear partners: a ring edge along their overlap has the lower
    // id's label whichever of the two the curve names.
    for (size_t i = first, n = out.size(); i < n; ++i)
      if (out[i].kind == Kind::scene_edge)
        for (int h : collinear_partners[out[i].id]) out.push_back({Kind::scene_edge, h});
  }

  /// The generators of c's own features (and of the edges passing through its vertices).
  void add_generators(const Curve& c, std::vector<Generator>& out) const {
    auto faces_of_edge = [&](int e) {
      for (int f : mesh.edges[e].faces)
        if (face_crosses[f]) out.push_back({Kind::face_in_light_plane, f});
    };
    for (int i = 0; i < c.generator_count; ++i) {
      const Feature& ft = c.generators[i];
      switch (ft.type) {
        case Feature::Type::light_vertex:
          if (ft.id >= 0 && ft.id < int(light_vertex_edges.size()))
            for (int k : light_vertex_edges[ft.id]) out.push_back({Kind::light_edge, k});
          break;
        case Feature::Type::light_edge: out.push_back({Kind::light_edge, ft.id}); break;
        case Feature::Type::scene_vertex:
          for (int e : vertex_edges[ft.id]) {
            out.push_back({Kind::scene_edge, e});
            faces_of_edge(e);
          }
          for (int e : edges_through[ft.id]) {
            out.push_back({Kind::scene_edge, e});
            faces_of_edge(e);
          }
          break;
        case Feature::Type::scene_edge:
          out.push_back({Kind::scene_edge, ft.id});
          faces_of_edge(ft.id);
          break;
        case Feature::Type::scene_face:
          if (face_crosses[ft.id]) out.push_back({Kind::face_in_light_plane, ft.id});
          for (int e : face_edges[ft.id]) out.push_back({Kind::scene_edge, e});
          break;
      }
    }
  }

  /// Whether the open segment q → x (x on σ's plane) passes through face f's interior,
  /// more than a margin from its boundary.
  bool blocks(int f, Vec3 q, Vec3 x) const { return block_state(f, q, x, true) > 0; }
  /// 1: through the interior; 0: within the margin of its boundary; -1: misses it. With
  /// `only_interior`, -1 also for a point outside within the margin: then a point outside
  /// (winding 0) is told without measuring its distance to every edge (a hypot each).
  int block_state(int f, Vec3 q, Vec3 x, bool only_interior = false) const {
    const Face& F = mesh.faces[f];
    const double hq = dot(F.normal, q) - F.offset, hx = dot(F.normal, x) - F.offset;
    const double tiny = 1e-12 * diag;
    if (!((hq > tiny && hx < -tiny) || (hq < -tiny && hx > tiny))) return -1;
    const Vec3 p = q + (hq / (hq - hx)) * (x - q);
    if (p.x < F.bounds.lo.x - tiny || p.x > F.bounds.hi.x + tiny || p.y < F.bounds.lo.y - tiny ||
        p.y > F.bounds.hi.y + tiny || p.z < F.bounds.lo.z - tiny || p.z > F.bounds.hi.z + tiny)
      return -1;
    // Drop the normal's dominant axis.
    const Vec3 an{std::fabs(F.normal.x), std::fabs(F.normal.y), std::fabs(F.normal.z)};
    const int axis = an.x >= an.y && an.x >= an.z ? 0 : an.y >= an.z ? 1 : 2;
    auto to2 = [axis](Vec3 v) { return axis == 0 ? Vec2{v.y, v.z} : axis == 1 ? Vec2{v.z, v.x} : Vec2{v.x, v.y}; };
    const Vec2 P = to2(p);
    if (only_interior) {
      int w = 0;
      for (const auto& loop : F.loops)
        for (size_t i = 0; i < loop.size(); ++i)
          w += winding_crossing(to2(mesh.vertices[loop[i]]), to2(mesh.vertices[loop[(i + 1) % loop.size()]]), P);
      if (w == 0) return -1;
    }
    const double margin = 1e-9 * diag;
    int winding = 0;
    for (const auto& loop : F.loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 a = to2(mesh.vertices[loop[i]]), b = to2(mesh.vertices[loop[(i + 1) % loop.size()]]);
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        double t = l2 > 0 ? ((P.x - a.x) * dx + (P.y - a.y) * dy) / l2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        const double ex = P.x - a.x - t * dx, ey = P.y - a.y - t * dy;  // (no hypot: hot)
        if (ex * ex + ey * ey <= margin * margin) return 0;
        winding += winding_crossing(a, b, P);
      }
    return winding != 0 ? 1 : -1;
  }
};

}  // namespace penumbra::traversal
