// The structure of a backprojection: which lines bound the visible part of σ, in which
// cyclic order. It is constant inside a region of the σ-aspect graph, and from it the
// visible polygons at any point q of the region follow in closed form (docs/maths.md,
// "Backprojections and their vertices"): every vertex is the meet of two
// consecutive generators' lines in σ's plane, each an O(1) construction at q.
#pragma once
#include <algorithm>
#include <vector>
#include "penumbra/aspect/backprojection.hpp"

namespace penumbra {

/// Cycles of generators; each cycle is a ring of the visible part (outer CCW about σ's
/// normal, holes CW). Canonical form: consecutive repeats merged (a vertex where an edge of
/// one generator is split), rings touching themselves split where they touch, each cycle
/// rotated to its lexicographically smallest rotation, cycles sorted, so two structures
/// are equal exactly when the visible parts are combinatorially the same.
using Structure = std::vector<std::vector<Generator>>;

Structure structure_of(const Backprojection& bp);

// The order of Generator's defaulted <=> (kind, then id) and the lexicographic order it
// induces on cycles, written out: std::vector's operators go
// through a synthesized three-way comparison per element that the compiler does not
// inline, and these comparisons were the walk's hottest code.
inline int compare(Generator x, Generator y) {
  if (x.kind != y.kind) return x.kind < y.kind ? -1 : 1;
  return x.id < y.id ? -1 : x.id > y.id ? 1 : 0;
}
inline int compare(const std::vector<Generator>& a, const std::vector<Generator>& b) {
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i)
    if (const int c = compare(a[i], b[i])) return c;
  return a.size() < b.size() ? -1 : a.size() > b.size() ? 1 : 0;
}

/// Rotates a cycle in place to its lexicographically smallest rotation (the canonical
/// form's; a generator may occur twice, so the smallest one alone does not decide). That
/// rotation starts at a smallest generator, so only those starts are compared, in
/// ascending order, a later one taken only when strictly smaller: the first smallest
/// rotation, as comparing every start gives it, at O(m) for a cycle with one smallest
/// generator (the walk rotates every candidate cycle it builds).
inline void min_rotation(std::vector<Generator>& c) {
  const size_t m = c.size();
  if (m < 2) return;
  Generator low = c[0];
  for (size_t i = 1; i < m; ++i)
    if (compare(c[i], low) < 0) low = c[i];
  size_t best = m;
  for (size_t r = 0; r < m; ++r) {
    if (compare(c[r], low) != 0) continue;
    if (best == m) {
      best = r;
      continue;
    }
    for (size_t i = 1; i < m; ++i)
      if (const int d = compare(c[(r + i) % m], c[(best + i) % m])) {
        if (d < 0) best = r;
        break;
      }
  }
  std::rotate(c.begin(), c.begin() + best, c.end());
}

/// Merges consecutive repeats of a generator in a cycle, cyclically (a vertex where an edge
/// of one generator is split), in place.
void merge_repeats(std::vector<Generator>& c);

/// A structure in canonical form, whatever point the oracle's rings started at: repeats
/// merged, each cycle rotated to its smallest rotation, cycles sorted. Compare retrieved
/// and brute-force structures in this form.
Structure canonical(Structure s);

/// The visible rings at q (receiver normal n) for a structure taken at another point of
/// the same region. `mesh` supplies the scene edges' endpoints.
std::vector<Ring> instantiate(const Structure& s, const LightPolygon& light, const Polyhedra& mesh, Vec3 q, Vec3 n);

/// "L3 S12 H" style text for messages and JSON: L = σ edge, S = scene edge, H = horizon,
/// P = face crossing σ's plane, ? = unknown; cycles separated by " | ".
std::string to_string(const Structure& s);

}  // namespace penumbra
