// Random query points on the faces a σ-aspect graph lights (a face, then one of its
// triangles, then a uniform point in it), shared by the benchmarks so their point sets are
// drawn the same way.
#pragma once
#include <cstdint>
#include <vector>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/renderer/monte_carlo.hpp"

namespace penumbra::tools {

struct LitPoint {
  Vec3 p;
  int face;
};

inline std::vector<LitPoint> random_lit_points(const Polyhedra& mesh, const AspectGraph& g, int count, uint64_t seed) {
  Pcg32 rng(seed);
  std::vector<LitPoint> out;
  for (int tries = 0; int(out.size()) < count && tries < 100 * count; ++tries) {
    const int f = int(rng.next() % mesh.faces.size());
    if (!g.lit(f)) continue;
    const auto& t = mesh.faces[f].triangles[rng.next() % mesh.faces[f].triangles.size()];
    double b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
    out.push_back({(1 - b1 - b2) * mesh.vertices[t[0]] + b1 * mesh.vertices[t[1]] + b2 * mesh.vertices[t[2]], f});
  }
  return out;
}

}  // namespace penumbra::tools
