// Where one face rests on another (a box on the floor) or hangs a hair in front of it (a
// light just under the ceiling), the receiving face sees nothing through the contact
// area: its light, direct and indirect, jumps across the outline (D0). The σ-aspect graph
// has these outlines for direct light on faces σ can light; the radiosity mesh needs them
// on every face, also where only indirect light arrives (the ceiling around a light).
#pragma once
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

/// For every face lying in front of another face, in a parallel plane at most `gap` × the
/// scene's diagonal apart, the outline of the one projected onto the other as D0 curves
/// (kind ev_scene, generator: the resting face). Curves may stick out of the receiving
/// face; the mesher clips them.
std::vector<Curve> contact_curves(const Polyhedra& mesh, double gap = 1e-3);

}  // namespace penumbra
