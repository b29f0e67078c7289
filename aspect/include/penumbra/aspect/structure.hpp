// The structure of a backprojection: which lines bound the visible part of σ, in which
// cyclic order. It is constant inside a region of the σ-aspect graph, and from it the
// visible polygons at any point q of the region follow in closed form (MATH.md,
// "Instantiating a backprojection at a point"): every vertex is the meet of two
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

/// Rotates a cycle in place to its lexicographically smallest rotation (the canonical
/// form's; a generator may occur twice, so the smallest one alone does not decide).
inline void min_rotation(std::vector<Generator>& c) {
  const size_t m = c.size();
  size_t best = 0;
  for (size_t r = 1; r < m; ++r)
    for (size_t i = 0; i < m; ++i) {
      const Generator &x = c[(r + i) % m], &y = c[(best + i) % m];
      if (x != y) {
        if (x < y) best = r;
        break;
      }
    }
  std::rotate(c.begin(), c.begin() + best, c.end());
}

/// The visible rings at q (receiver normal n) for a structure taken at another point of
/// the same region. `mesh` supplies the scene edges' endpoints.
std::vector<Ring> instantiate(const Structure& s, const LightPolygon& light, const Polyhedra& mesh, Vec3 q, Vec3 n);

/// "L3 S12 H" style text for messages and JSON: L = σ edge, S = scene edge, H = horizon,
/// P = face crossing σ's plane, ? = unknown; cycles separated by " | ".
std::string to_string(const Structure& s);

}  // namespace penumbra
