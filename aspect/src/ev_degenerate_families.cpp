// EV surfaces that exist only in degenerate position: the D1 planes of parallel edge pairs,
// convex faces seen edge-on, a face's plane through a vertex, and events in a receiver's own
// plane where its horizon cuts σ.
#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

#include "ev_fan.hpp"

namespace penumbra::ev_fan {

namespace {

// The directions from the frame's origin over a polygon in its plane: the arc [ref + lo,
// ref + hi] between its extreme vertices (angles measured from the first vertex's, so the
// arc does not wrap). hi - lo >= π when the origin lies inside or on the polygon's outline.
struct Arc {
  double ref, lo, hi;
};
Arc arc_over(const std::vector<Vec2>& polygon) {
  Arc arc{std::atan2(polygon[0].y, polygon[0].x), INFINITY, -INFINITY};
  for (const Vec2& q : polygon) {
    double a = std::atan2(q.y, q.x) - arc.ref;
    while (a > kPi) a -= 2 * kPi;
    while (a < -kPi) a += 2 * kPi;
    arc.lo = std::min(arc.lo, a);
    arc.hi = std::max(arc.hi, a);
  }
  return arc;
}

// The outline of a face that can be seen edge-on from its own plane by a grazing line from
// σ: a convex face other than σ's, wholly in front of σ's plane (nullopt otherwise).
std::optional<std::vector<Vec3>> edge_on_outline(const Polyhedra& mesh, const LightPolygon& L, double eps, int f) {
  const Face& face = mesh.faces[f];
  if (f == L.face || !face.convex) return std::nullopt;
  std::vector<Vec3> pts;
  for (int v : face.loops[0]) pts.push_back(mesh.vertices[v]);
  for (const Vec3& p : pts)
    if (L.height(p) <= eps) return std::nullopt;
  return pts;
}

}  // namespace

void Caster::parallel_pair(int e1, int e2, std::vector<Curve>& out, CastStats& st) {
  const Edge& E1 = mesh_.edges[e1];
  const Edge& E2 = mesh_.edges[e2];
  if (E1.flat || E2.flat) return;
  if (E1.v0 == E2.v0 || E1.v0 == E2.v1 || E1.v1 == E2.v0 || E1.v1 == E2.v1) return;
  Vec3 a1, b1, a2, b2;
  if (!front_edge(e1, a1, b1) || !front_edge(e2, a2, b2)) return;
  const Vec3 d1 = b1 - a1;
  if (!parallel(d1, b2 - a2)) return;
  const Vec3 m = cross(d1, a2 - a1);  // plane(e1, e2); zero when collinear
  if (length(m) <= eps_ * length(d1)) return;
  const Vec3 mn = normalize(m);
  if (!edge_tangent_in_plane(e1, m, d1) || !edge_tangent_in_plane(e2, m, b2 - a2)) return;
  if (!plane_reaches_sigma(mn, a1)) return;  // else no line of Π leaves σ
  // A fan of Π from pivot P through both edges: the edges in its frame, their faces excluded.
  auto pair_fan = [&](Mode mode, Vec3 P) {
    Fan fan;
    fan.mode = mode;
    fan.frame = Frame::through(P, m, a1 - P);
    fan.ea = fan.frame.to2(a1);
    fan.eb = fan.frame.to2(b1);
    fan.ga = fan.frame.to2(a2);
    fan.gb = fan.frame.to2(b2);
    fan.excluded_faces = E1.faces;
    fan.excluded_faces.insert(fan.excluded_faces.end(), E2.faces.begin(), E2.faces.end());
    fan.prototype.generator_count = 3;
    fan.prototype.order = Order::d1;
    return fan;
  };
  // Scene edges piercing Π: lines through the pierce point crossing both edges.
  for (int e3 = 0; e3 < int(mesh_.edges.size()); ++e3) {
    if (e3 == e1 || e3 == e2 || mesh_.edges[e3].flat || !edge_convex_[e3]) continue;
    const Edge& E3 = mesh_.edges[e3];
    const Vec3 p = mesh_.vertices[E3.v0], q = mesh_.vertices[E3.v1];
    const double s0 = dot(mn, p - a1), s1 = dot(mn, q - a1);
    if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;
    const Vec3 P = p + (s0 / (s0 - s1)) * (q - p);
    if (L_.height(P) <= eps_) continue;
    ++st.candidates[int(SurfaceKind::ev_scene)];
    Fan fan = pair_fan(Mode::scene_point_pair, P);
    fan.chords = sigma_chords(fan.frame);
    if (fan.chords.empty()) continue;
    const double up = std::atan2(dot(L_.normal, fan.frame.v), dot(L_.normal, fan.frame.u));
    fan.phi0 = up - 0.5 * kPi + 1e-12;
    fan.phi1 = up + 0.5 * kPi - 1e-12;
    fan.edge = e3;
    fan.excluded_faces.insert(fan.excluded_faces.end(), E3.faces.begin(), E3.faces.end());
    fan.prototype.kind = SurfaceKind::ev_scene;
    fan.prototype.generators = {Feature{Feature::Type::scene_edge, e3}, Feature{Feature::Type::scene_edge, e1},
                                Feature{Feature::Type::scene_edge, e2}};
    cast(fan, out, st);
  }
  for (int g = 0; g < int(light_edges_.size()); ++g) {
    const auto [G0, G1] = light_edges_[g];
    const double s0 = dot(mn, G0 - a1), s1 = dot(mn, G1 - a1);
    if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;  // g must pierce Π
    ++st.candidates[int(SurfaceKind::ev_light_vertex)];
    const Vec3 P = G0 + (s0 / (s0 - s1)) * (G1 - G0);
    Fan fan = pair_fan(Mode::light_point_pair, P);
    const auto arc1 = arc_of(fan.ea, fan.eb), arc2 = arc_of(fan.ga, fan.gb);
    const auto both = intersect_arcs(arc1, arc2);
    if (!both) continue;
    std::tie(fan.phi0, fan.phi1) = *both;
    fan.prototype.kind = SurfaceKind::ev_light_vertex;
    fan.prototype.generators = {Feature{Feature::Type::light_edge, g}, Feature{Feature::Type::scene_edge, e1},
                                Feature{Feature::Type::scene_edge, e2}};
    cast(fan, out, st);
  }
}

// A face whose plane cuts σ sees σ ∩ its half-space, a polygon with fixed vertices q on the
// cut (the same for the whole face). The projection of a scene edge e from a point w of
// the face passes through q exactly when w, q and the point r where e pierces the face's
// plane are collinear: the curve is the ray from q through r, beyond r, inside the face.
// Likewise two pierce points r₁, r₂ whose line meets the cut: the projections of both
// edges and the horizon are concurrent. These lines lie in the receiver's plane, so no
// fan in another plane can produce them.
void Caster::horizon_events(int f, std::vector<Curve>& out, CastStats& st) {
  if (f == L_.face) return;
  const Face& face = mesh_.faces[f];
  struct Cut { Vec3 q; int g; };
  std::vector<Cut> cut;
  for (int g = 0; g < int(light_edges_.size()); ++g) {
    const auto [a, b] = light_edges_[g];
    const double da = dot(face.normal, a) - face.offset, db = dot(face.normal, b) - face.offset;
    if ((da > eps_ && db < -eps_) || (da < -eps_ && db > eps_)) cut.push_back({a + (da / (da - db)) * (b - a), g});
  }
  if (cut.size() < 2) return;
  // Where an edge meets the plane: through its interior, or at an end (v) on the plane
  // when the rest of it rises in front of the face (another solid's edge from a corner
  // it shares with this face; an edge ending there and going behind is hidden by it).
  struct Pierce { Vec3 r; int e; int v; };
  std::vector<Pierce> pierces;
  for (int e = 0; e < int(mesh_.edges.size()); ++e) {
    const Edge& E = mesh_.edges[e];
    if (E.flat || !edge_convex_[e]) continue;
    if (std::find(E.faces.begin(), E.faces.end(), f) != E.faces.end()) continue;
    const Vec3 a = mesh_.vertices[E.v0], b = mesh_.vertices[E.v1];
    const double da = dot(face.normal, a) - face.offset, db = dot(face.normal, b) - face.offset;
    int v = -1;
    if (std::fabs(da) <= eps_ && db > eps_) v = E.v0;
    else if (std::fabs(db) <= eps_ && da > eps_) v = E.v1;
    else if (!((da > eps_ && db < -eps_) || (da < -eps_ && db > eps_))) continue;
    const Vec3 r = v >= 0 ? mesh_.vertices[v] : a + (da / (da - db)) * (b - a);
    if (L_.height(r) <= eps_) continue;
    pierces.push_back({r, e, v});
  }
  // The face's polygon in its plane, for clipping rays (triangles: works for any face).
  auto emit = [&](Vec3 from, Vec3 through, Curve proto, const std::vector<Pierce>& at) {
    Vec3 d = through - from;
    const double dl = length(d);
    if (dl <= eps_) return;
    d = d / dl;
    for (const Pierce& p : at) {  // tangent at each pierce: the line must not enter its solid
      if (p.v >= 0) {
        if (enters_solid_at(p.v, d)) return;
        continue;
      }
      const Edge& E = mesh_.edges[p.e];
      if (E.faces.size() == 2 &&
          dot(mesh_.faces[E.faces[0]].normal, d) * dot(mesh_.faces[E.faces[1]].normal, d) > 0) return;
    }
    // Parameter range of the ray beyond `through` inside the face: union over triangles.
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& t : face.triangles) {
      double t0 = 0, t1 = INFINITY;
      for (int k = 0; k < 3 && t0 <= t1; ++k) {
        const Vec3 a = mesh_.vertices[t[k]], b = mesh_.vertices[t[(k + 1) % 3]];
        const Vec3 inward = cross(face.normal, b - a);
        const double s0 = dot(inward, through - a), sd = dot(inward, d);
        if (sd == 0) { if (s0 < 0) t0 = INFINITY; continue; }
        const double tt = -s0 / sd;
        if (sd > 0) t0 = std::max(t0, tt); else t1 = std::min(t1, tt);
      }
      if (t0 < t1) { lo = std::min(lo, t0); hi = std::max(hi, t1); }
    }
    if (!(hi > lo + eps_)) return;
    Curve c = proto;
    c.face = f;
    c.a = through + lo * d;
    c.b = through + hi * d;
    out.push_back(c);
    ++st.curves[int(c.kind)];
    ++st.surfaces[int(c.kind)];
  };
  for (const Cut& q : cut)
    for (const Pierce& p : pierces) {
      ++st.candidates[int(SurfaceKind::ev_light_vertex)];
      Curve proto;
      proto.kind = SurfaceKind::ev_light_vertex;
      proto.generators = {Feature{Feature::Type::light_edge, q.g}, Feature{Feature::Type::scene_edge, p.e}, Feature{}};
      emit(q.q, p.r, proto, {p});
    }
  const Vec3 q0 = cut[0].q, q1 = cut[1].q;
  for (size_t i = 0; i < pierces.size(); ++i)
    for (size_t j = i + 1; j < pierces.size(); ++j) {
      // Does the line r_i r_j meet the cut [q0, q1], on the side of both pierces' σ?
      const Vec3 ri = pierces[i].r, rj = pierces[j].r;
      const Vec3 n = face.normal;
      const double si = dot(cross(q1 - q0, ri - q0), n), sj = dot(cross(q1 - q0, rj - q0), n);
      if (si * sj <= 0) continue;  // the cut must lie off the segment between them
      const Vec3 d = rj - ri;
      const double den = dot(cross(q1 - q0, d), n);
      if (den == 0) continue;
      const double u = dot(cross(ri - q0, d), n) / den;  // where the line meets q0 + u (q1 − q0)
      if (u <= 0 || u >= 1) continue;
      ++st.candidates[int(SurfaceKind::ev_scene)];
      const bool i_first = std::fabs(si) < std::fabs(sj);  // nearer the cut = nearer σ
      const Vec3 from = i_first ? ri : rj, through = i_first ? rj : ri;
      Curve proto;
      proto.kind = SurfaceKind::ev_scene;
      proto.generators = {Feature{Feature::Type::scene_edge, pierces[i].e}, Feature{Feature::Type::scene_edge, pierces[j].e},
                          Feature{}};
      emit(from, through, proto, {pierces[i], pierces[j]});
    }
}

// A convex face seen edge-on: the silhouette passes from one of its edges to another where
// the receiver point crosses its plane, over the stretch where lines of that plane from σ
// graze across the face. Those lines leave σ on the chord σ ∩ plane; with the fans through
// the face's vertices, the fans from the chord's end points (where σ's edges pierce the
// plane) bound the stretch.
void Caster::light_point_face(int f, std::vector<Curve>& out, CastStats& st) {
  const Face& face = mesh_.faces[f];
  const std::optional<std::vector<Vec3>> outline = edge_on_outline(mesh_, L_, eps_, f);
  if (!outline) return;
  const std::vector<Vec3>& pts = *outline;
  for (int g = 0; g < int(light_edges_.size()); ++g) {
    const auto [G0, G1] = light_edges_[g];
    const double s0 = dot(face.normal, G0) - face.offset, s1 = dot(face.normal, G1) - face.offset;
    if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;
    ++st.candidates[int(SurfaceKind::ev_light_vertex)];
    const Vec3 P = G0 + (s0 / (s0 - s1)) * (G1 - G0);
    Fan fan;
    fan.mode = Mode::light_point_face;
    fan.frame = Frame::through(P, face.normal, pts[0] - P);
    for (const Vec3& p : pts) fan.polygon.push_back(fan.frame.to2(p));
    // Directions from P over the polygon: the arc between its extreme vertices.
    const auto [ref, lo, hi] = arc_over(fan.polygon);
    if (!(hi - lo < kPi)) continue;  // P inside or on the face's outline: degenerate
    fan.phi0 = ref + lo;
    fan.phi1 = ref + hi;
    fan.excluded_faces = {f};
    for (int v : face.loops[0])
      fan.excluded_faces.insert(fan.excluded_faces.end(), vertex_faces_[v].begin(), vertex_faces_[v].end());
    fan.prototype.kind = SurfaceKind::ev_light_vertex;
    fan.prototype.generators = {Feature{Feature::Type::light_edge, g}, Feature{Feature::Type::scene_face, f}, Feature{}};
    fan.prototype.generator_count = 2;
    fan.prototype.order = Order::d2;
    cast(fan, out, st);
  }
}

// The same grazing lines from where a scene edge e3 pierces a convex face's plane. Seen
// from a point of that plane the face is edge-on, and the corner of e3's image on the face's
// line passes from one of the face's edges to another (from the face's edge to the opposite
// edge of its box, or between two edges of the face meeting at a vertex): the degenerate
// ⟨e3, e1, e2⟩ of two edges of one face, which splits into the EV plane of e3 and their
// common vertex and this fan of the face's own plane. (For two parallel edges of the face
// parallel_pair's fans are the same lines.) Only directions from σ's chords through the
// pivot that cross the face are cast.
void Caster::scene_point_face(int f, std::vector<Curve>& out, CastStats& st) {
  const Face& face = mesh_.faces[f];
  const std::optional<std::vector<Vec3>> outline = edge_on_outline(mesh_, L_, eps_, f);
  if (!outline) return;
  const std::vector<Vec3>& pts = *outline;
  if (!plane_reaches_sigma(face.normal, pts[0])) return;
  for (int e3 = 0; e3 < int(mesh_.edges.size()); ++e3) {
    const Edge& E3 = mesh_.edges[e3];
    if (E3.flat || !edge_convex_[e3]) continue;
    if (std::find(E3.faces.begin(), E3.faces.end(), f) != E3.faces.end()) continue;
    const Vec3 p = mesh_.vertices[E3.v0], q = mesh_.vertices[E3.v1];
    const double s0 = dot(face.normal, p) - face.offset, s1 = dot(face.normal, q) - face.offset;
    if (!((s0 > eps_ && s1 < -eps_) || (s0 < -eps_ && s1 > eps_))) continue;
    const Vec3 P = p + (s0 / (s0 - s1)) * (q - p);
    if (L_.height(P) <= eps_) continue;
    Fan fan;
    fan.mode = Mode::scene_point_face;
    fan.frame = Frame::through(P, face.normal, pts[0] - P);
    for (const Vec3& x : pts) fan.polygon.push_back(fan.frame.to2(x));
    // Directions from P over the polygon: the arc between its extreme vertices.
    const auto [ref, lo, hi] = arc_over(fan.polygon);
    if (!(hi - lo < kPi)) continue;  // P inside or on the face's outline: e3 passes through it
    const std::pair<double, double> beyond{ref + lo, ref + hi}, before{ref + lo + kPi, ref + hi + kPi};
    const auto chords = sigma_chords(fan.frame);
    ++st.candidates[int(SurfaceKind::ev_scene)];
    fan.edge = e3;
    fan.excluded_faces = {f};
    for (int v : face.loops[0])
      fan.excluded_faces.insert(fan.excluded_faces.end(), vertex_faces_[v].begin(), vertex_faces_[v].end());
    fan.excluded_faces.insert(fan.excluded_faces.end(), E3.faces.begin(), E3.faces.end());
    fan.prototype.kind = SurfaceKind::ev_scene;
    fan.prototype.generators = {Feature{Feature::Type::scene_edge, e3}, Feature{Feature::Type::scene_face, f}, Feature{}};
    fan.prototype.generator_count = 2;
    fan.prototype.order = Order::d2;
    for (const auto& [c0, c1] : chords) {
      // Lines from the chord through P, directed away from σ, that also cross the face.
      const auto from_sigma = arc_of({-c0.x, -c0.y}, {-c1.x, -c1.y});
      for (const auto& side : {beyond, before})
        if (const auto both = intersect_arcs(from_sigma, side)) {
          Fan fc = fan;
          std::tie(fc.phi0, fc.phi1) = *both;
          fc.chords = {{c0, c1}};
          cast(fc, out, st);
        }
    }
  }
}

void Caster::face_plane_vertex(int f, int v, std::vector<Curve>& out, CastStats& st) {
  if (f == L_.face) return;
  const Face& face = mesh_.faces[f];
  const Vec3 V = mesh_.vertices[v];
  if (L_.height(V) < -eps_) return;
  const bool on_sigma = L_.height(V) <= eps_;
  if (on_sigma) {
    // A vertex lying on σ (an occluder touching the light's plane inside σ) sends critical
    // lines straight from σ: every direction of the face's plane into σ's front.
    if (!L_.contains(L_.to_2d(V))) return;
  }
  bool pos = false, neg = false;
  for (const Vec3& s : L_.hull) {
    const double d = dot(face.normal, s) - face.offset;
    pos |= d > eps_;
    neg |= d < -eps_;
  }
  if (!pos || !neg) return;  // the face's plane must cut σ
  ++st.candidates[int(SurfaceKind::ev_scene)];
  // Lines through v in the face's plane graze its solid (a convex vertex's solid lies on
  // one side of each of its faces' planes); at a reflex vertex a line may enter the solid,
  // and then lands on a back face and is dropped.
  const Vec3 along = std::fabs(face.normal.y) < 0.9 ? cross(face.normal, Vec3{0, 1, 0}) : cross(face.normal, Vec3{1, 0, 0});
  const Frame frame = Frame::through(V, face.normal, along);
  Fan fan;
  fan.mode = Mode::vertex_only;
  fan.frame = frame;
  fan.excluded_faces = vertex_faces_[v];
  fan.vertex = v;
  fan.prototype.kind = SurfaceKind::ev_scene;
  fan.prototype.generators = {Feature{Feature::Type::scene_face, f}, Feature{Feature::Type::scene_vertex, v}, Feature{}};
  fan.prototype.order = Order::d2;
  if (on_sigma) {
    const double up = std::atan2(dot(L_.normal, frame.v), dot(L_.normal, frame.u));
    fan.source_at_pivot = true;
    fan.phi0 = up - 0.5 * kPi + 1e-12;
    fan.phi1 = up + 0.5 * kPi - 1e-12;
    cast(fan, out, st);
    return;
  }
  for (const auto& [c0, c1] : sigma_chords(frame)) {
    Fan fc = fan;
    std::tie(fc.phi0, fc.phi1) = arc_of({-c0.x, -c0.y}, {-c1.x, -c1.y});
    cast(fc, out, st);
  }
}

}  // namespace penumbra::ev_fan
