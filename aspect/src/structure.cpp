#include "penumbra/aspect/structure.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace penumbra {

namespace {

// One ring's generators in canonical form, its vertices (ring[i] starts edge i) known or not.
void add_cycle(Structure& s, std::vector<Generator> gens, const Ring* in_ring, double extent) {
  const double tol = 1e-9 * extent;
  // Edges of zero length (1e-9 of the ring's extent) carry no generator: where the
  // Boolean operations leave a ring touching σ's corner with a zero-area antenna along
  // the horizon (H, then σ's edge for no length, then H back), or a horizon edge between
  // two scene edges through a vertex on the receiver's plane, the structure is the
  // ring's without it, as at the points around.
  Ring ring;
  if (in_ring && gens.size() > 3) {
    std::vector<Generator> kept;
    const size_t m = gens.size();
    for (size_t i = 0; i < m; ++i)
      if (length((*in_ring)[(i + 1) % m] - (*in_ring)[i]) > tol) {
        ring.push_back((*in_ring)[i]);
        kept.push_back(gens[i]);
      }
    gens = std::move(kept);
  }
  // A ring touching itself — a vertex within that distance of an edge that does not end
  // at it — is two rings meeting at a point, and the Booleans return either form, or one
  // joined through a channel of rounding width, for the same set: where a scene vertex or
  // edge lies on the receiver's plane (its image is on the horizon), or an occluder
  // clipped at the receiver's plane has its clip edge on the horizon computed along
  // another path. The canonical form splits it there. (Only within that distance of an
  // event curve can a generic touch be mistaken for one.)
  const size_t m = gens.size();
  if (ring.size() == m && m > 3)
    for (size_t i = 0; i < m; ++i) {
      const Vec3 a = ring[i], b = ring[(i + 1) % m];
      const Vec3 ab = b - a;
      const double l2 = dot(ab, ab);
      for (size_t j = 0; j < m; ++j) {
        if (j == i || j == (i + 1) % m) continue;
        const Vec3 v = ring[j];
        const double t = l2 > 0 ? std::clamp(dot(v - a, ab) / l2, 0.0, 1.0) : 0.0;
        const Vec3 x = a + t * ab;
        if (length(v - x) > tol) continue;
        // Ring A: x → v_{i+1} → … → v_j (→ x); ring B: v_j → … → v_i → x (→ v_j). Each
        // closing edge has zero length and goes with the cleaning above, so both rings
        // are smaller than this one.
        std::vector<Generator> ga, gb;
        Ring ra, rb;
        ra.push_back(x);
        ga.push_back(gens[i]);
        for (size_t k = (i + 1) % m; k != j; k = (k + 1) % m) { ra.push_back(ring[k]); ga.push_back(gens[k]); }
        ra.push_back(v);
        ga.push_back(gens[i]);
        for (size_t k = j; k != i; k = (k + 1) % m) { rb.push_back(ring[k]); gb.push_back(gens[k]); }
        rb.push_back(ring[i]);
        gb.push_back(gens[i]);
        rb.push_back(x);
        gb.push_back(gens[i]);
        add_cycle(s, std::move(ga), &ra, extent);
        add_cycle(s, std::move(gb), &rb, extent);
        return;
      }
    }
  std::vector<Generator> cycle;
  for (const Generator& g : gens)
    if (cycle.empty() || cycle.back() != g) cycle.push_back(g);
  while (cycle.size() > 1 && cycle.front() == cycle.back()) cycle.pop_back();
  if (cycle.size() < 3) return;  // no area left
  // Where the ring starts must not matter (the smallest generator may occur twice: σ's
  // edge split by an occluder passing over its corner).
  min_rotation(cycle);
  s.push_back(std::move(cycle));
}

}  // namespace

Structure structure_of(const Backprojection& bp) {
  Structure s;
  for (size_t r = 0; r < bp.generators.size(); ++r) {
    const auto& gens = bp.generators[r];
    const Ring* ring = r < bp.rings.size() && bp.rings[r].size() == gens.size() ? &bp.rings[r] : nullptr;
    double extent = 0;
    if (ring)
      for (const Vec3& p : *ring) extent = std::max(extent, length(p - (*ring)[0]));
    add_cycle(s, gens, ring, extent);
  }
  std::sort(s.begin(), s.end());
  return s;
}

namespace {

// A line a·x + b·y + c = 0 in σ's plane frame.
struct Line2 {
  double a, b, c;
};

// The line where a plane (normal m through point x0) meets σ's plane.
Line2 plane_line(const LightPolygon& L, Vec3 m, Vec3 x0) {
  return {dot(m, L.u), dot(m, L.v), dot(m, L.origin - x0)};
}

Line2 generator_line(const Generator& g, const LightPolygon& L, const Polyhedra& mesh, Vec3 q, Vec3 n) {
  switch (g.kind) {
    case Generator::Kind::light_edge: {
      int k = g.id;
      for (const auto& loop : L.loops_2d) {
        if (k < int(loop.size())) {
          const Vec2 a = loop[k], b = loop[(k + 1) % loop.size()];
          // Through a and b: normal (−dy, dx).
          const double na = -(b.y - a.y), nb = b.x - a.x;
          return {na, nb, -(na * a.x + nb * a.y)};
        }
        k -= int(loop.size());
      }
      return {0, 0, 1};
    }
    case Generator::Kind::scene_edge: {
      const Vec3 a = mesh.vertices[mesh.edges[g.id].v0], b = mesh.vertices[mesh.edges[g.id].v1];
      return plane_line(L, cross(a - q, b - a), q);  // Π(q, e)
    }
    case Generator::Kind::horizon:
      return plane_line(L, n, q);
    case Generator::Kind::face_in_light_plane: {
      const Face& f = mesh.faces[g.id];
      return {dot(f.normal, L.u), dot(f.normal, L.v), dot(f.normal, L.origin) - f.offset};
    }
    case Generator::Kind::unknown: break;
  }
  return {0, 0, 1};
}

}  // namespace

std::vector<Ring> instantiate(const Structure& s, const LightPolygon& L, const Polyhedra& mesh, Vec3 q, Vec3 n) {
  std::vector<Ring> rings;
  for (const auto& cycle : s) {
    if (cycle.size() < 3) continue;
    std::vector<Line2> all;
    for (const Generator& g : cycle) all.push_back(generator_line(g, L, mesh, q, n));
    // Consecutive generators on one line (an occluder's edge lying on σ's edge: the flap
    // hanging from a light edge) meet nowhere: one of them stands for both. Their meet
    // was 0/0, a NaN vertex and a NaN irradiance.
    auto parallel = [](const Line2& a, const Line2& b) {
      return std::fabs(a.a * b.b - a.b * b.a) <= 1e-12 * std::hypot(a.a, a.b) * std::hypot(b.a, b.b);
    };
    std::vector<Line2> lines;
    for (size_t i = 0; i < all.size(); ++i)
      if (lines.empty() || !parallel(lines.back(), all[i])) lines.push_back(all[i]);
    while (lines.size() > 1 && parallel(lines.back(), lines.front())) lines.pop_back();
    if (lines.size() < 3) continue;
    Ring ring;
    const size_t m = lines.size();
    for (size_t i = 0; i < m; ++i) {
      // Vertex i+1 is where edge i's line meets edge i+1's (homogeneous cross product).
      const Line2 &l0 = lines[i], &l1 = lines[(i + 1) % m];
      const double w = l0.a * l1.b - l0.b * l1.a;
      const double x = (l0.b * l1.c - l0.c * l1.b) / w;
      const double y = (l0.c * l1.a - l0.a * l1.c) / w;
      ring.push_back(L.to_3d({x, y}));
    }
    // Vertex k (the start of edge k) is the meet of edges k−1 and k: rotate so ring[k]
    // starts edge k, matching the backprojection's convention.
    std::rotate(ring.rbegin(), ring.rbegin() + 1, ring.rend());
    rings.push_back(std::move(ring));
  }
  return rings;
}

std::string to_string(const Structure& s) {
  std::string out;
  for (size_t c = 0; c < s.size(); ++c) {
    if (c) out += " | ";
    for (size_t i = 0; i < s[c].size(); ++i) {
      if (i) out += ' ';
      const Generator& g = s[c][i];
      switch (g.kind) {
        case Generator::Kind::light_edge: out += "L" + std::to_string(g.id); break;
        case Generator::Kind::scene_edge: out += "S" + std::to_string(g.id); break;
        case Generator::Kind::horizon: out += "H"; break;
        case Generator::Kind::face_in_light_plane: out += "P" + std::to_string(g.id); break;
        case Generator::Kind::unknown: out += "?"; break;
      }
    }
  }
  return out;
}

void merge_repeats(std::vector<Generator>& c) {
  size_t n = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (n == 0 || c[n - 1] != c[i]) c[n++] = c[i];
  while (n > 1 && c[0] == c[n - 1]) --n;
  c.resize(n);
}

Structure canonical(Structure s) {
  Structure out;
  for (const auto& c : s) {
    std::vector<Generator> m(c.begin(), c.end());  // exactly its length: the materialized bytes as they were
    merge_repeats(m);
    if (m.empty()) continue;
    min_rotation(m);
    out.push_back(std::move(m));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return compare(a, b) < 0; });
  return out;
}

}  // namespace penumbra
