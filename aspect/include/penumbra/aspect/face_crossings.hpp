// Where one face passes through another: interpenetrating solids (two boxes pushed into
// each other, a prop sunk into the floor). On the receiver, the line where the other face
// crosses it separates points whose lines to σ leave past that face from points inside the
// other solid or under the face, whose lines to σ pass through it right at the point: the
// structure jumps (all of σ ↔ nothing, near the line) — a D0 curve that no EV or EEE
// surface gives, since the paper's polyhedra are disjoint.
#pragma once
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/aspect/ev_caster.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

/// For every ordered pair of faces (receiver f, crossing face g) that share no vertex, each
/// reaching more than 1e-9 × the scene diagonal to both sides of the other's plane (within
/// that band a face rests on the plane: contact, as contact_curves takes it), and cross
/// inside both (coplanar overlaps and meetings along either face's edge are contact, not
/// crossing): the
/// pieces of f ∩ g on f, exact (CGAL, Epeck) and rounded once, as `face_crossing` D0 curves
/// with generator g. σ's own face is neither receiver nor crossing face.
std::vector<Curve> cast_face_crossings(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats = nullptr);

/// Where σ's own plane cuts a face (a tilted light over a floor, a light hung a hair under
/// a ceiling above a wall): the face's part behind the plane sees nothing of σ, the part in
/// front sees σ ∩ the face's horizon, so the line between is a region boundary of every
/// face that σ lights. One `face_crossing` curve (generator: σ's face, order D1 — the
/// irradiance falls to 0 continuously there) per triangle of the face that the plane
/// crosses.
std::vector<Curve> cast_light_plane_cuts(const Polyhedra& mesh, const LightPolygon& light, CastStats* stats = nullptr);

}  // namespace penumbra
