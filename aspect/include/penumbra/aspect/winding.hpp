// The winding number of closed polygonal loops around a point: a loop's edge crossing the
// horizontal line through q upwards with q on its left counts +1, downwards with q on its
// right −1 (an edge's lower end point counts as on the line, its upper one not, so a vertex
// on the line is crossed once). With outer loops counter-clockwise and holes clockwise, a
// point is inside where the sum is non-zero; a point on an edge may count either way.
#pragma once
#include <cstddef>

#include "penumbra/aspect/vec2.hpp"

namespace penumbra {

/// The contribution of edge a → b to the winding number around q: +1, −1 or 0.
inline int winding_crossing(Vec2 a, Vec2 b, Vec2 q) {
  const double side = (b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y);
  if (a.y <= q.y) return b.y > q.y && side > 0 ? 1 : 0;
  return b.y <= q.y && side < 0 ? -1 : 0;
}

/// The winding number of one closed loop (a sequence of Vec2, last joined to first).
template <class Loop>
int winding_number(const Loop& loop, Vec2 q) {
  int w = 0;
  const size_t n = loop.size();
  for (size_t i = 0; i < n; ++i) w += winding_crossing(loop[i], loop[(i + 1) % n], q);
  return w;
}

/// The winding number of several loops (holes oriented against their outer loop).
template <class Loops>
int winding_number_of_loops(const Loops& loops, Vec2 q) {
  int w = 0;
  for (const auto& loop : loops) w += winding_number(loop, q);
  return w;
}

}  // namespace penumbra
