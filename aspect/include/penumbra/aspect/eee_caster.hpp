// EEE discontinuity curves with a light edge: ⟨g, e_b, e_c⟩ for σ's edges g and pairs of
// scene edges. The critical lines form a ruled quadric: through each point x(t) of g runs
// the one line meeting the lines of e_b and e_c, with direction
//   d(t) = n_b(x(t)) × n_c(x(t)),  n(x) = (a − x) × (b − a)   (docs/maths.md, "EEE surfaces"),
// valid where it meets the segments themselves, is tangent at both edges, reaches past the
// generator unobstructed, and first lands on a face seen from the front. Where it lands
// traces a conic arc on that face. Those conditions change only at critical parameters
// (the line meets a piece edge or σ's edge, lies in σ's or a generator face's plane, passes
// an edge's end or pierce point: roots of quadratics in t), so `samples` uniform values of t
// plus one between each pair of consecutive critical parameters find every run landing on
// one face;
// between two samples that land differently, each side's end is bisected in t to 1e-12 and
// what lands in the gap between them (a run on a third face) is resolved in turn; an end
// that leaves its face goes onto the face's edge. Each run is a polyline: refined until
// every chord's parameter midpoint is within half of `chord_tolerance` × the scene's
// diagonal of the conic, then simplified (Douglas–Peucker) to the other half, so the
// tolerance, not the sampling, sets the vertex count (tools/bench_chords: at 1e-6, 99.8%
// of skew_bars' points exact and faster structures than at 1e-5, whose chord bands cost
// 1% of the points).
//
// Also ⟨e_a, e_b, e_c⟩ of three scene edges (parametrised along e_a; the line must then
// meet σ's plane inside σ), over the pairs that pass a conservative cull (some line from σ
// can meet both edges). Triples with a parallel pair are planar D1 fans, cast by
// ev_caster.hpp.
#pragma once
#include <array>
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

struct EeeParams {
  int samples = 48;                ///< initial samples of t along each light edge
  double chord_tolerance = 1e-6;   ///< × scene diagonal (tools/bench_chords: the measured best)
  bool scene_triples = true;       ///< also ⟨e_a, e_b, e_c⟩ of three scene edges
};

std::vector<Curve> cast_eee_surfaces(const Polyhedra& mesh, const LightPolygon& light,
                                                const EeeParams& params = {}, CastStats* stats = nullptr);

/// Only the listed surfaces, each cast exactly as cast_eee_surfaces casts it: light
/// triples (σ edge g, e_b < e_c), scene triples (e_a < e_b < e_c), edge ids ascending,
/// each listed once (aspect/sweep.hpp finds them). Triples cast_eee_surfaces would not
/// take (an edge it skips, a scene pair its cull rejects) are skipped the same way.
std::vector<Curve> cast_eee_surfaces_listed(const Polyhedra& mesh, const LightPolygon& light, const EeeParams& params,
                                            const std::vector<std::array<int, 3>>& light_triples,
                                            const std::vector<std::array<int, 3>>& scene_triples,
                                            CastStats* stats = nullptr);

}  // namespace penumbra
