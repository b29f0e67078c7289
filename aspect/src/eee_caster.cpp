#include "penumbra/aspect/eee_caster.hpp"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "penumbra/aspect/front_pieces.hpp"
#include "piece_tree.hpp"

namespace penumbra {
namespace {

struct Landing {
  bool valid = false;
  int face = -1;
  Vec3 point;
};

class EeeCaster {
 public:
  EeeCaster(const Polyhedra& mesh, const LightPolygon& light, const EeeParams& params)
      : mesh_(mesh), L_(light), params_(params), eps_(1e-9 * std::max(mesh.diagonal(), 1e-300)),
        convex_(convex_edges(mesh)) {
    pieces_ = front_pieces(mesh, light, eps_);
    tree_ = PieceTree(pieces_, eps_);
    // A piece edge inside its face: it generates nothing, or a mesh edge (other faces' edge:
    // the two boxes' shared edge under a face merged from their coplanar faces) that is not
    // on this face's loops. σ's plane cutting a piece is a border (face_in_light_plane).
    inner_.resize(pieces_.size());
    for (size_t i = 0; i < pieces_.size(); ++i)
      for (const Generator& g : pieces_[i].generators) {
        const bool own = g.kind == Generator::Kind::face_in_light_plane ||
                         (g.kind == Generator::Kind::scene_edge &&
                          std::count(mesh.edges[g.id].faces.begin(), mesh.edges[g.id].faces.end(), pieces_[i].face));
        inner_[i].push_back(!own);
      }
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      const Edge& E = mesh.edges[e];
      if (E.flat || !convex_[e]) continue;  // a reflex edge is never tangent to a line
      const Vec3 a = mesh.vertices[E.v0], b = mesh.vertices[E.v1];
      if (L_.height(a) <= eps_ && L_.height(b) <= eps_) continue;
      edges_.push_back(e);
    }
    for (const auto& loop : L_.loops)
      for (size_t i = 0; i < loop.size(); ++i) light_edges_.push_back({loop[i], loop[(i + 1) % loop.size()]});
  }

  void run(std::vector<Curve>& out, CastStats& stats) {
    tbb::combinable<std::vector<Curve>> curves;
    tbb::combinable<CastStats> local;
    const int ne = int(edges_.size());
    tbb::parallel_for(0, int(light_edges_.size()) * ne, [&](int i) {
      const int g = i / ne, bi = i % ne;
      for (int ci = bi + 1; ci < ne; ++ci) triple(g, edges_[bi], edges_[ci], curves.local(), local.local());
    });
    // Three scene edges: only pairs that pass the conservative σ-visibility cull.
    std::vector<std::vector<char>> ok(ne, std::vector<char>(ne, 0));
    tbb::parallel_for(0, ne, [&](int i) {
      for (int j = i + 1; j < ne; ++j) ok[i][j] = ok[j][i] = pair_can_see_sigma(edges_[i], edges_[j]);
    });
    if (params_.scene_triples)
      tbb::parallel_for(0, ne, [&](int ai) {
        for (int bi = ai + 1; bi < ne; ++bi) {
          if (!ok[ai][bi]) continue;
          for (int ci = bi + 1; ci < ne; ++ci)
            if (ok[ai][ci] && ok[bi][ci]) scene_triple(edges_[ai], edges_[bi], edges_[ci], curves.local(), local.local());
        }
      });
    finish(curves, local, out, stats);
  }

  // Only the listed triples: (σ edge, e_b, e_c) and (e_a, e_b, e_c) with ascending edge ids,
  // as run() orders them, so each is cast exactly as run() casts it.
  void run_listed(const std::vector<std::array<int, 3>>& light_triples, const std::vector<std::array<int, 3>>& scene_triples,
                  std::vector<Curve>& out, CastStats& stats) {
    tbb::combinable<std::vector<Curve>> curves;
    tbb::combinable<CastStats> local;
    tbb::parallel_for(0, int(light_triples.size()), [&](int i) {
      const auto& t = light_triples[i];
      if (castable(t[1]) && castable(t[2])) triple(t[0], t[1], t[2], curves.local(), local.local());
    });
    if (params_.scene_triples)
      tbb::parallel_for(0, int(scene_triples.size()), [&](int i) {
        const auto& t = scene_triples[i];
        if (castable(t[0]) && castable(t[1]) && castable(t[2]) && pair_can_see_sigma(t[0], t[1]) &&
            pair_can_see_sigma(t[0], t[2]) && pair_can_see_sigma(t[1], t[2]))
          scene_triple(t[0], t[1], t[2], curves.local(), local.local());
      });
    finish(curves, local, out, stats);
  }

 private:
  // An edge run() takes into its triples (edges_ holds them in ascending order).
  bool castable(int e) const { return std::binary_search(edges_.begin(), edges_.end(), e); }

  void finish(tbb::combinable<std::vector<Curve>>& curves, tbb::combinable<CastStats>& local, std::vector<Curve>& out,
              CastStats& stats) {
    curves.combine_each([&](const std::vector<Curve>& c) { out.insert(out.end(), c.begin(), c.end()); });
    local.combine_each([&](const CastStats& s) { stats.add(s); });
    std::sort(out.begin(), out.end(), [](const Curve& x, const Curve& y) {
      return std::tie(x.face, x.generators, x.a.x, x.a.y, x.a.z) < std::tie(y.face, y.generators, y.a.x, y.a.y, y.a.z);
    });
  }

  struct Triple {
    Vec3 g0, g1, b0, b1, c0, c1;  // g: σ's edge, or the first scene edge e_a
    int ea = -1, eb, ec;          // ea ≥ 0: three scene edges (the line must then hit σ)
    std::vector<int> excluded;    // faces incident to the scene edges
  };

  // The critical line through x(t), x + s·d for s > s_src, when it leaves σ, meets the
  // segments e_b and e_c beyond σ and is tangent at every scene edge — everything land()
  // tests but the faces.
  struct CriticalLine {
    bool valid = false;
    Vec3 x, d;
    double s_src = 0, s_gen = 0;  // where it leaves σ; the farthest generator
  };
  CriticalLine critical_line(const Triple& T, double t) const {
    CriticalLine out;
    const Vec3 x = T.g0 + t * (T.g1 - T.g0);
    const Vec3 db = T.b1 - T.b0, dc = T.c1 - T.c0;
    const Vec3 nb = cross(T.b0 - x, db), nc = cross(T.c0 - x, dc);
    Vec3 d = cross(nb, nc);
    const double dl = length(d);
    if (!(dl > 1e-300)) return out;
    d = d / dl;
    if (dot(L_.normal, d) < 0) d = -d;  // away from σ, into its lit half-space
    if (dot(L_.normal, d) <= 1e-12) return out;
    // Where the line meets each edge's line: x + s·d = a + u·(b − a).
    auto meet = [&](Vec3 a, Vec3 e, double& s, double& u) {
      const Vec3 w = x - a;
      const double A = dot(d, d), B = dot(d, e), C = dot(e, e), D = dot(d, w), E = dot(e, w);
      const double den = A * C - B * B;
      if (std::fabs(den) <= 1e-300) return false;
      s = (B * E - C * D) / den;
      u = (A * E - B * D) / den;
      return true;
    };
    double sb, ub, sc, uc;
    if (!meet(T.b0, db, sb, ub) || !meet(T.c0, dc, sc, uc)) return out;
    if (ub < 0 || ub > 1 || uc < 0 || uc > 1) return out;
    // Where the line leaves σ: x itself on σ's edge, or (three scene edges) where it meets
    // σ's plane, which must be inside σ.
    double s_src = 0;
    if (T.ea >= 0) {
      s_src = -L_.height(x) / dot(L_.normal, d);
      if (!L_.contains(L_.to_2d(x + s_src * d))) return out;
    }
    if (sb <= s_src + eps_ || sc <= s_src + eps_ || (T.ea >= 0 && 0 <= s_src + eps_)) return out;
    // Tangent at every scene edge: the line must not enter a solid (n₁·d, n₂·d of opposite signs).
    for (int e : {T.ea, T.eb, T.ec}) {
      if (e < 0) continue;
      const Edge& E = mesh_.edges[e];
      if (E.faces.size() != 2) continue;
      if (dot(mesh_.faces[E.faces[0]].normal, d) * dot(mesh_.faces[E.faces[1]].normal, d) > 0) return out;
    }
    out.valid = true;
    out.x = x;
    out.d = d;
    out.s_src = s_src;
    out.s_gen = std::max({sb, sc, T.ea >= 0 ? 0.0 : -INFINITY});
    return out;
  }

  // Does a line with direction d through a point of the piece side generated by `side`
  // pass through the interior of that side's solid? Yes at a reflex scene edge, and at a
  // convex one unless d runs between its two faces (n₁·d and n₂·d of opposite signs, or
  // one zero: it grazes). Sides that are no scene edge between two faces (a face's
  // triangulation, its clip by σ's plane, a sheet's border) are not decided here.
  // An edge sharing a vertex with one of the triple's edges is not decided either: where
  // the surface passes from one generator to the next at their common vertex, lines
  // within eps_ of it pass that close to the next edge too (taken as crossings, they cut
  // the curves short of the vertex and left 1e-8 gaps between its pieces on cornell).
  // An edge of two coplanar faces back to back (a face two boxes share) is convex
  // (convex_edges): its normals are opposite, so every line runs between them and it blocks
  // nothing; the union's face it lies in decides (crowd 80 seed 6: E823, in the union's side
  // face, along which the critical lines of ⟨LE0, E805, E837⟩ ran; taken as reflex by its
  // rounding, it cut their curve 8.7e-8 short).
  bool passes_into_solid(const Generator& side, Vec3 d, const Triple& T) const {
    if (side.kind != Generator::Kind::scene_edge) return false;
    const Edge& E = mesh_.edges[side.id];
    if (E.faces.size() != 2) return false;
    for (int g : {T.ea, T.eb, T.ec}) {
      if (g < 0) continue;
      const Edge& G = mesh_.edges[g];
      if (G.v0 == E.v0 || G.v0 == E.v1 || G.v1 == E.v0 || G.v1 == E.v1) return false;
    }
    if (!convex_[side.id]) return true;
    // A face the line runs in (|n·d| ≤ 1e-9 |d|, e.g. a face seen edge-on) is grazed,
    // whatever the sign of its rounding.
    auto across = [&](int f) {
      const double s = dot(mesh_.faces[f].normal, d);
      return std::fabs(s) <= 1e-6 * length(d) ? 0.0 : s;
    };
    return across(E.faces[0]) * across(E.faces[1]) > 0;
  }

  // The critical line through x(t): its landing point, or invalid.
  Landing land(const Triple& T, double t) const {
    Landing out;
    const CriticalLine line = critical_line(T, t);
    if (!line.valid) return out;
    const Vec3 x = line.x, d = line.d;
    const double s_src = line.s_src;
    const double s_gen = line.s_gen;
    double best = INFINITY;
    int best_piece = -1;
    // Only the pieces whose boxes the line meets beyond s_src, in index order (piece_tree.hpp):
    // every other piece fails the inside test below and was skipped.
    thread_local std::vector<int> near;
    tree_.along_ray(x, d, s_src, near);
    for (const int i : near) {
      const FacePiece& p = pieces_[i];
      if (std::find(T.excluded.begin(), T.excluded.end(), p.face) != T.excluded.end()) continue;
      const double den = dot(p.normal, d);
      if (den == 0) continue;
      const double s = (p.offset - dot(p.normal, x)) / den;
      if (!(s > s_src + eps_) || s >= best) continue;
      // Inside the convex piece: strictly, by the tolerance, at the face's own border (a
      // graze there passes), but up to the tolerance across an edge inside the face (a
      // diagonal of a face that goes by its triangles, front_pieces.cpp), where the face goes
      // on. Strict there too, a line through the diagonal was in neither triangle: it passed
      // through a blocker, or left a run on the face it lands on for ~2 eps_ of landing —
      // more than the arrangement's snap pixel, so the curve had a hole and the regions on
      // its two sides were one (crowd 40 seed 15: ⟨LE1, E172, E229⟩ across the hexagon
      // merged from two boxes' coplanar faces, a 2.6e-8 hole; seed 18: ⟨LE0, E171, E219⟩,
      // 2.1e-8; the snap band is 1.7e-8).
      const Vec3 q = x + s * d;
      bool inside = true, outside = false;
      int border = -1, borders = 0;  // the sides q lies on, within eps_
      const size_t m = p.points.size();
      for (size_t k = 0; k < m && !outside; ++k) {
        const Vec3 side = p.points[(k + 1) % m] - p.points[k];
        const double dist = dot(cross(side, q - p.points[k]), p.normal) / length(side);
        if (inner_[i][k]) {  // an edge inside the face: the face goes on up to eps_ across it
          if (dist < -eps_) outside = true;
          continue;
        }
        if (dist > eps_) continue;
        inside = false;
        if (dist < -eps_) outside = true;
        else { border = int(k); ++borders; }
      }
      if (outside) continue;
      if (!inside) {
        // On one side of the piece, between σ and the generators: the line passes through
        // that scene edge. It grazes the solid only where the edge is convex and the line
        // runs between the edge's two faces (n₁·d, n₂·d of opposite signs, as at the
        // generators); otherwise it passes through the solid's interior there, and is
        // blocked. (Random boxes 80 seed 1, ⟨LE0, E587, E782⟩: a line from a floor point
        // under a box's bottom face, through E587 inside that box, out of it exactly through
        // the edge of two of its faces; the brute force sees nothing of σ on either side
        // of the 2e-8-long curve it gave.) A touch at a corner of the piece (two sides) is
        // left to the faces' interiors.
        if (borders == 1 && s > s_src + eps_ && s < s_gen - eps_ && passes_into_solid(p.generators[border], d, T))
          return out;
        continue;
      }
      if (s < s_gen - eps_) return out;  // blocked between σ and the generator
      best = s;
      best_piece = i;
    }
    if (best_piece < 0) return out;
    if (dot(pieces_[best_piece].normal, d) >= 0) return out;  // lands on a back face
    out.valid = true;
    out.face = pieces_[best_piece].face;
    out.point = x + best * d;
    return out;
  }

  // Can some line from σ meet both scene edges? Conservative: when one edge lies wholly
  // nearer σ than the other, the lines from σ through both land, on σ's plane, inside the
  // convex hull of the four projections of the farther edge's end points through the
  // nearer one's (central projection from a point maps a segment to a segment); that hull
  // must reach σ's bounding box. Overlapping height ranges are kept.
  bool pair_can_see_sigma(int e, int f) const {
    Vec3 p0 = mesh_.vertices[mesh_.edges[e].v0], p1 = mesh_.vertices[mesh_.edges[e].v1];
    Vec3 q0 = mesh_.vertices[mesh_.edges[f].v0], q1 = mesh_.vertices[mesh_.edges[f].v1];
    double pl = std::min(L_.height(p0), L_.height(p1)), ph = std::max(L_.height(p0), L_.height(p1));
    double ql = std::min(L_.height(q0), L_.height(q1)), qh = std::max(L_.height(q0), L_.height(q1));
    if (ph > ql && qh > pl) return true;          // heights overlap: keep
    if (pl >= qh) { std::swap(p0, q0); std::swap(p1, q1); std::swap(pl, ql); }  // p nearer σ
    if (pl <= eps_) return true;
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (Vec3 near : {p0, p1})
      for (Vec3 far : {q0, q1}) {
        const double hn = L_.height(near), hf = L_.height(far);
        const Vec2 s = L_.to_2d(near + (hn / (hf - hn)) * (near - far));
        x0 = std::min(x0, s.x); x1 = std::max(x1, s.x); y0 = std::min(y0, s.y); y1 = std::max(y1, s.y);
      }
    double sx0 = INFINITY, sy0 = INFINITY, sx1 = -INFINITY, sy1 = -INFINITY;
    for (const Vec2& h : L_.hull_2d) {
      sx0 = std::min(sx0, h.x); sx1 = std::max(sx1, h.x); sy0 = std::min(sy0, h.y); sy1 = std::max(sy1, h.y);
    }
    const double pad = eps_;
    return x0 <= sx1 + pad && sx0 <= x1 + pad && y0 <= sy1 + pad && sy0 <= y1 + pad;
  }

  // Douglas–Peucker: the fewest of the points whose chords stay within `tol` of the ones
  // dropped. The points (the samples, the boundaries, the refinement's) are themselves
  // within tol of the conic along their chords (refine() at half the chord tolerance), so
  // the result is within the chord tolerance; the samples alone would put a vertex every
  // 1/48 of the edge whatever the tolerance.
  static std::vector<Vec3> simplified(const std::vector<Vec3>& pts, double tol) {
    if (pts.size() <= 2) return pts;
    std::vector<char> keep(pts.size(), 0);
    keep.front() = keep.back() = 1;
    std::vector<std::pair<size_t, size_t>> todo{{0, pts.size() - 1}};
    while (!todo.empty()) {
      const auto [a, b] = todo.back();
      todo.pop_back();
      const Vec3 ab = pts[b] - pts[a];
      const double l = length(ab);
      double worst = -1;
      size_t at = a;
      for (size_t k = a + 1; k < b; ++k) {
        const double d = l > 0 ? length(cross(pts[k] - pts[a], ab)) / l : length(pts[k] - pts[a]);
        if (d > worst) { worst = d; at = k; }
      }
      if (worst > tol) {
        keep[at] = 1;
        todo.push_back({a, at});
        todo.push_back({at, b});
      }
    }
    std::vector<Vec3> out;
    for (size_t k = 0; k < pts.size(); ++k)
      if (keep[k]) out.push_back(pts[k]);
    return out;
  }

  // p projected onto the nearest edge of face f's loops when within a few eps_ of it.
  Vec3 onto_border(int f, Vec3 p) const {
    double best = 4 * eps_;
    Vec3 out = p;
    for (const auto& loop : mesh_.faces[f].loops)
      for (size_t k = 0; k < loop.size(); ++k) {
        const Vec3 a = mesh_.vertices[loop[k]], b = mesh_.vertices[loop[(k + 1) % loop.size()]];
        const Vec3 ab = b - a;
        const double t = std::clamp(dot(p - a, ab) / std::max(dot(ab, ab), 1e-300), 0.0, 1.0);
        const Vec3 q = a + t * ab;
        if (length(q - p) < best) { best = length(q - p); out = q; }
      }
    return out;
  }

  bool same(const Landing& a, const Landing& b) const { return a.valid && b.valid && a.face == b.face; }

  struct Sample {
    double t;
    Landing l;
  };

  // Bisects from t_in (landing `good`) towards t_out (not the same) to the boundary: the
  // last sample the same as `good`, and in `beyond` the nearest parameter known not to be.
  Sample boundary(const Triple& T, double t_in, Landing good, double t_out, double& beyond) const {
    double in = t_in, out = t_out;
    for (int it = 0; it < 40 && std::fabs(in - out) > 1e-12; ++it) {
      const double mid = 0.5 * (in + out);
      const Landing l = land(T, mid);
      if (same(l, good)) { in = mid; good = l; } else { out = mid; }
    }
    beyond = out;
    return {in, good};
  }

  // The samples with every transition resolved: between two neighbours that land
  // differently (another face, or nothing), the boundary of each side by bisection, and
  // when the two boundaries leave a gap, a sample inside it — a run on a third face that
  // starts and ends between two samples (the line passing over a bar's edge and down its
  // side face before it reaches the floor) — resolved in turn.
  std::vector<Sample> resolve(const Triple& T, std::vector<Sample> in) const {
    std::vector<Sample> out;
    std::vector<std::pair<Sample, Sample>> todo;
    for (size_t i = 0; i + 1 < in.size(); ++i) {
      out.push_back(in[i]);
      if (same(in[i].l, in[i + 1].l) || (!in[i].l.valid && !in[i + 1].l.valid)) continue;
      todo.assign(1, {in[i], in[i + 1]});
      std::vector<Sample> found;
      while (!todo.empty()) {
        auto [a, b] = todo.back();
        todo.pop_back();
        double lo = a.t, hi = b.t;  // the gap still unexplained
        if (a.l.valid) {
          const Sample e = boundary(T, a.t, a.l, b.t, lo);
          found.push_back(e);
          lo = std::max(lo, e.t);
        }
        if (b.l.valid) {
          const Sample e = boundary(T, b.t, b.l, a.t, hi);
          found.push_back(e);
          hi = std::min(hi, e.t);
        }
        if (hi - lo <= 4e-12 || found.size() > 64) continue;
        const Sample m{0.5 * (lo + hi), land(T, 0.5 * (lo + hi))};
        if (!m.l.valid || same(m.l, a.l) || same(m.l, b.l)) continue;
        found.push_back(m);
        todo.push_back({a, m});
        todo.push_back({m, b});
      }
      std::sort(found.begin(), found.end(), [](const Sample& x, const Sample& y) { return x.t < y.t; });
      for (const Sample& f : found)
        if (f.t > in[i].t && f.t < in[i + 1].t) out.push_back(f);
    }
    if (!in.empty()) out.push_back(in.back());
    return out;
  }

  void refine(const Triple& T, double t0, const Landing& l0, double t1, const Landing& l1, std::vector<Vec3>& poly,
              int depth) const {
    const double tm = 0.5 * (t0 + t1);
    const Landing lm = land(T, tm);
    const Vec3 chord = l1.point - l0.point;
    const double cl = length(chord);
    const double dist = same(lm, l0) ? (cl > 0 ? length(cross(lm.point - l0.point, chord)) / cl : length(lm.point - l0.point)) : 0;
    if (same(lm, l0) && dist > 0.5 * params_.chord_tolerance * mesh_.diagonal() && depth < 16) {
      refine(T, t0, l0, tm, lm, poly, depth + 1);
      refine(T, tm, lm, t1, l1, poly, depth + 1);
      return;
    }
    poly.push_back(l1.point);
  }

  // Where land(t) can change, in t ∈ [0, 1]: each condition it tests changes sign only
  // when the critical line
  //   - lies in a plane: σ's (d·N), or a face's at a generator edge (the tangency test):
  //     d(t) = n_b × n_c, n_e(x) = (e₀ − x) × (e₁ − e₀), is quadratic in t, so d·n is;
  //   - passes through a fixed point: an end of e_b or e_c (the segments' ends), where e_b
  //     or e_c pierces σ's plane (the order of the source and the generators along the
  //     line) or a face (a blocker's hit passes the generator point): x(t) is then in the
  //     plane through the point and the other edge's line; or e_a pierces σ's plane;
  //   - meets a further line: σ's edge, for three scene edges (the line leaves σ or enters
  //     it), or a piece's edge (the first face hit, or a blocker, changes). The lines
  //     meeting g, b, c and d: x(t) with det(n_b, n_c, n_d)(x(t)) = 0; each n_e is affine
  //     in t and the cubic term det(dg×db, dg×dc, dg×dd) vanishes (three vectors normal
  //     to dg), so a quadratic in t.
  // The first three (and σ's edges) bound the stretches where critical_line() is valid;
  // piece edges count only inside those, where the line meets the segment itself beyond
  // σ. Between two consecutive roots the landing face and validity are constant, so a
  // sample there finds the run; the roots are floating point (a run narrower than their
  // rounding, ~1e-12 in t, can still be missed). Empty when no stretch is valid.
  std::vector<double> critical_parameters(const Triple& T) const {
    const Vec3 dg = T.g1 - T.g0, db = T.b1 - T.b0, dc = T.c1 - T.c0;
    // n_e(t) = P + t·Q with P = (e₀ − g₀) × de and Q = −dg × de.
    const Vec3 Pb = cross(T.b0 - T.g0, db), Qb = -cross(dg, db);
    const Vec3 Pc = cross(T.c0 - T.g0, dc), Qc = -cross(dg, dc);
    auto det = [](Vec3 a, Vec3 b, Vec3 c) { return dot(a, cross(b, c)); };
    std::vector<double> out{0.0, 1.0};
    auto roots = [&](double A, double B, double C, auto accept) {
      const double scale = std::max({std::fabs(A), std::fabs(B), std::fabs(C)});
      if (!(scale > 0)) return;
      A /= scale; B /= scale; C /= scale;
      auto keep = [&](double t) {
        if (t > -1e-9 && t < 1 + 1e-9 && accept(t)) out.push_back(std::clamp(t, 0.0, 1.0));
      };
      if (std::fabs(A) <= 1e-14) {
        if (std::fabs(B) > 1e-14) keep(-C / B);
        return;
      }
      const double disc = B * B - 4 * A * C;
      if (disc < 0) {
        if (disc > -1e-12) keep(-B / (2 * A));  // a double root, rounded below zero
        return;
      }
      const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      keep(q / A);
      if (q != 0) keep(C / q);
    };
    auto any = [](double) { return true; };
    // Roots where the critical line meets the line d₀d₁, accepted by `where`.
    auto line = [&](Vec3 d0, Vec3 d1, auto where) {
      const Vec3 dd = d1 - d0;
      const Vec3 Pd = cross(d0 - T.g0, dd), Qd = -cross(dg, dd);
      roots(det(Qb, Qc, Pd) + det(Qb, Pc, Qd) + det(Pb, Qc, Qd),
            det(Qb, Pc, Pd) + det(Pb, Qc, Pd) + det(Pb, Pc, Qd), det(Pb, Pc, Pd), where);
    };
    const Vec3 D0 = cross(Pb, Pc), D1 = cross(Qb, Pc) + cross(Pb, Qc), D2 = cross(Qb, Qc);
    auto plane = [&](Vec3 n) { roots(dot(D2, n), dot(D1, n), dot(D0, n), any); };
    auto through = [&](Vec3 p, Vec3 e0, Vec3 de) {  // x(t) in the plane through p and line e
      const Vec3 n = cross(e0 - p, de);
      const double den = dot(n, dg);
      if (std::fabs(den) > 1e-300) roots(0, den, dot(n, T.g0 - p), any);
    };
    plane(L_.normal);
    for (int e : {T.ea, T.eb, T.ec})
      if (e >= 0)
        for (int f : mesh_.edges[e].faces) plane(mesh_.faces[f].normal);
    for (Vec3 v : {T.b0, T.b1}) through(v, T.c0, dc);
    for (Vec3 v : {T.c0, T.c1}) through(v, T.b0, db);
    if (T.ea >= 0) {
      for (auto [e0, de, o0, od] : {std::tuple{T.b0, db, T.c0, dc}, std::tuple{T.c0, dc, T.b0, db}}) {
        const double den = dot(L_.normal, de);
        if (den != 0) through(e0 - (L_.height(e0) / den) * de, o0, od);
      }
      const double h0 = L_.height(T.g0), h1 = L_.height(T.g1);
      if (h0 != h1) roots(0, h1 - h0, h0, any);
      for (const auto& [a, b] : light_edges_) line(a, b, any);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    // The stretches where the line itself is valid.
    std::vector<std::pair<double, double>> valid;
    for (size_t i = 0; i + 1 < out.size(); ++i)
      if (critical_line(T, 0.5 * (out[i] + out[i + 1])).valid) {
        if (!valid.empty() && valid.back().second == out[i]) valid.back().second = out[i + 1];
        else valid.push_back({out[i], out[i + 1]});
      }
    if (valid.empty()) return {};
    auto inside = [&](double t) {
      for (const auto& [lo, hi] : valid)
        if (t >= lo - 1e-9 && t <= hi + 1e-9) return true;
      return false;
    };
    // A piece edge's root counts where the critical line meets the segment d₀d₁ itself
    // (within a margin for the roots' rounding) beyond σ, inside a valid stretch.
    auto on_segment = [&](Vec3 d0, Vec3 d1) {
      return [&, d0, d1](double t) {
        if (!inside(t)) return false;
        const Vec3 x = T.g0 + t * dg;
        Vec3 d = cross(cross(T.b0 - x, db), cross(T.c0 - x, dc));
        if (dot(L_.normal, d) < 0) d = -d;
        const Vec3 dd = d1 - d0, w = x - d0;
        const double A = dot(d, d), B = dot(d, dd), C = dot(dd, dd), D = dot(d, w), E = dot(dd, w);
        const double den = A * C - B * B;
        if (!(std::fabs(den) > 1e-300 * A * C)) return true;
        const double u = (A * E - B * D) / den, sd = (B * E - C * D) / den;
        const double s_src = T.ea >= 0 && dot(L_.normal, d) > 0 ? -L_.height(x) / dot(L_.normal, d) : 0.0;
        return u > -1e-6 && u < 1 + 1e-6 && sd * std::sqrt(A) > s_src * std::sqrt(A) - 1e-6 * mesh_.diagonal();
      };
    };
    for (const FacePiece& p : pieces_) {
      if (std::find(T.excluded.begin(), T.excluded.end(), p.face) != T.excluded.end()) continue;
      const size_t m = p.points.size();
      for (size_t k = 0; k < m; ++k)
        if (p.generators[k].kind != Generator::Kind::unknown) line(p.points[k], p.points[(k + 1) % m], on_segment(p.points[k], p.points[(k + 1) % m]));
      // Where e_b, e_c pierce the piece.
      for (auto [e0, de, o0, od] : {std::tuple{T.b0, db, T.c0, dc}, std::tuple{T.c0, dc, T.b0, db}}) {
        const double den = dot(p.normal, de);
        if (den == 0) continue;
        const double u = (p.offset - dot(p.normal, e0)) / den;
        if (u < 0 || u > 1) continue;
        const Vec3 q = e0 + u * de;
        bool in = true;
        for (size_t k = 0; k < m && in; ++k)
          in = dot(cross(p.points[(k + 1) % m] - p.points[k], q - p.points[k]), p.normal) >= -eps_;
        if (in) through(q, o0, od);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  void scene_triple(int ea, int eb, int ec, std::vector<Curve>& out, CastStats& st) const {
    const Edge& A = mesh_.edges[ea];
    for (int e : {eb, ec}) {
      const Edge& E = mesh_.edges[e];
      if (A.v0 == E.v0 || A.v0 == E.v1 || A.v1 == E.v0 || A.v1 == E.v1) return;  // an EV surface
    }
    triple(-1, eb, ec, out, st, ea);
  }

  void triple(int g, int eb, int ec, std::vector<Curve>& out, CastStats& st, int ea = -1) const {
    const Edge& B = mesh_.edges[eb];
    const Edge& C = mesh_.edges[ec];
    // Sharing a vertex: the lines meeting both pass through it — an EV surface ⟨g, v⟩.
    if (B.v0 == C.v0 || B.v0 == C.v1 || B.v1 == C.v0 || B.v1 == C.v1) return;
    Triple T;
    T.ea = ea;
    if (ea >= 0) {
      T.g0 = mesh_.vertices[mesh_.edges[ea].v0];
      T.g1 = mesh_.vertices[mesh_.edges[ea].v1];
    } else {
      std::tie(T.g0, T.g1) = light_edges_[g];
    }
    T.b0 = mesh_.vertices[B.v0]; T.b1 = mesh_.vertices[B.v1];
    T.c0 = mesh_.vertices[C.v0]; T.c1 = mesh_.vertices[C.v1];
    T.eb = eb; T.ec = ec;
    const Vec3 dg = T.g1 - T.g0, db = T.b1 - T.b0, dc = T.c1 - T.c0;
    // Plücker side products: zero when two lines are coplanar (meet or parallel), which
    // degenerates the quadric into planes (EV or D1 cases, cast elsewhere).
    auto side = [](Vec3 a0, Vec3 da, Vec3 b0, Vec3 dbb) { return dot(da, cross(b0, b0 + dbb)) + dot(dbb, cross(a0, a0 + da)); };
    const double scale = length(dg) * length(db) * length(dc) * std::max(mesh_.diagonal(), 1e-300);
    if (std::fabs(side(T.b0, db, T.c0, dc)) <= 1e-12 * scale || std::fabs(side(T.g0, dg, T.b0, db)) <= 1e-12 * scale ||
        std::fabs(side(T.g0, dg, T.c0, dc)) <= 1e-12 * scale)
      return;
    const SurfaceKind kind = ea >= 0 ? SurfaceKind::eee_scene : SurfaceKind::eee_light_edge;
    ++st.candidates[int(kind)];
    T.excluded = B.faces;
    T.excluded.insert(T.excluded.end(), C.faces.begin(), C.faces.end());
    if (ea >= 0) T.excluded.insert(T.excluded.end(), mesh_.edges[ea].faces.begin(), mesh_.edges[ea].faces.end());
    // Samples: the uniform ones (they seed the polylines' refinement) and one inside each
    // interval between consecutive critical parameters, where the landing cannot change
    // (critical_parameters), so that no run is missed however narrow.
    const int K = params_.samples;
    std::vector<double> ts(K + 1);
    for (int i = 0; i <= K; ++i) ts[i] = double(i) / K;
    std::vector<double> crit = critical_parameters(T);
    if (crit.empty()) return;  // the line is valid nowhere
    st.critical_parameters += crit.size();
    for (size_t i = 0; i + 1 < crit.size(); ++i) ts.push_back(0.5 * (crit[i] + crit[i + 1]));
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    std::vector<Sample> samples(ts.size());
    bool any = false;
    for (size_t i = 0; i < ts.size(); ++i) {
      samples[i] = {ts[i], land(T, ts[i])};
      any |= samples[i].l.valid;
    }
    if (!any) return;
    samples = resolve(T, std::move(samples));
    Curve proto;
    proto.kind = kind;
    proto.order = Order::d2;
    proto.generators = {ea >= 0 ? Feature{Feature::Type::scene_edge, ea} : Feature{Feature::Type::light_edge, g},
                        Feature{Feature::Type::scene_edge, eb}, Feature{Feature::Type::scene_edge, ec}};
    proto.generator_count = 3;
    bool produced = false;
    size_t i = 0;
    while (i < samples.size()) {
      if (!samples[i].l.valid) { ++i; continue; }
      // A run of samples landing on one face, [i, j], its ends on the boundaries.
      size_t j = i;
      while (j + 1 < samples.size() && same(samples[j + 1].l, samples[i].l)) ++j;
      std::vector<Vec3> poly{samples[i].l.point};
      for (size_t k = i; k < j; ++k) refine(T, samples[k].t, samples[k].l, samples[k + 1].t, samples[k + 1].l, poly, 0);
      // A run that leaves its face ends where the landing test stops accepting it: eps_
      // inside the face's border (grazes pass), which is more than the arrangement's snap
      // pixel — the curve would end a hair short of the edge, and the regions on its two
      // sides would join around its end. Such ends go onto the edge.
      if (i > 0) poly.front() = onto_border(samples[i].l.face, poly.front());
      if (j + 1 < samples.size()) poly.back() = onto_border(samples[i].l.face, poly.back());
      poly = simplified(poly, 0.5 * params_.chord_tolerance * mesh_.diagonal());
      for (size_t k = 0; k + 1 < poly.size(); ++k) {
        if (length(poly[k + 1] - poly[k]) <= eps_) continue;
        Curve c = proto;
        c.face = samples[i].l.face;
        c.a = poly[k];
        c.b = poly[k + 1];
        out.push_back(c);
        ++st.curves[int(kind)];
        produced = true;
      }
      i = j + 1;
    }
    if (produced) ++st.surfaces[int(kind)];
  }

  const Polyhedra& mesh_;
  const LightPolygon& L_;
  EeeParams params_;
  double eps_;
  std::vector<char> convex_;
  std::vector<FacePiece> pieces_;
  PieceTree tree_;  // over pieces_
  std::vector<std::vector<char>> inner_;  // per piece and edge: inside its face (not its border)
  std::vector<int> edges_;
  std::vector<std::pair<Vec3, Vec3>> light_edges_;
};

}  // namespace

std::vector<Curve> cast_eee_surfaces(const Polyhedra& mesh, const LightPolygon& light,
                                                const EeeParams& params, CastStats* stats) {
  std::vector<Curve> curves;
  CastStats st;
  EeeCaster(mesh, light, params).run(curves, st);
  if (stats) stats->add(st);
  return curves;
}

std::vector<Curve> cast_eee_surfaces_listed(const Polyhedra& mesh, const LightPolygon& light, const EeeParams& params,
                                            const std::vector<std::array<int, 3>>& light_triples,
                                            const std::vector<std::array<int, 3>>& scene_triples, CastStats* stats) {
  std::vector<Curve> curves;
  CastStats st;
  EeeCaster(mesh, light, params).run_listed(light_triples, scene_triples, curves, st);
  if (stats) stats->add(st);
  return curves;
}

}  // namespace penumbra
