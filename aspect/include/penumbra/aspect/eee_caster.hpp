// EEE discontinuity curves with a light edge: ⟨g, e_b, e_c⟩ for σ's edges g and pairs of
// scene edges. The critical lines form a ruled quadric: through each point x(t) of g runs
// the one line meeting the lines of e_b and e_c, with direction
//   d(t) = n_b(x(t)) × n_c(x(t)),  n(x) = (a − x) × (b − a)   (MATH.md),
// valid where it meets the segments themselves, is tangent at both edges, reaches past the
// generator unobstructed, and first lands on a face seen from the front. Where it lands
// traces a conic arc on that face; it is represented as a polyline whose chord error
// against the exact curve (evaluated at every chord's parameter midpoint) is below
// `chord_tolerance` × the scene's diagonal, and whose end points are located by bisection
// in t to 1e-12.
//
// Not cast yet: EEE surfaces of three scene edges, and the D1 fans where two of the three
// edges are parallel (their critical lines lie in the plane of the parallel pair).
#pragma once
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct EeeParams {
  int samples = 48;                ///< initial samples of t along each light edge
  double chord_tolerance = 1e-5;   ///< × scene diagonal
};

std::vector<Curve> cast_eee_light_edge_surfaces(const Polyhedra& mesh, const LightPolygon& light,
                                                const EeeParams& params = {}, CastStats* stats = nullptr);

}  // namespace penumbra
