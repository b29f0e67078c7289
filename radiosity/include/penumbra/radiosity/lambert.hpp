// Lambert's closed form for the irradiance from a uniformly emitting polygon:
//   E(p) = L/2 · Σᵢ Θᵢ · n·cᵢ/|cᵢ|,  rᵢ = vᵢ − p,  cᵢ = rᵢ × rᵢ₊₁,  Θᵢ = atan2(|cᵢ|, rᵢ·rᵢ₊₁)
// (docs/maths.md, "Lambert"), for vertices counter-clockwise about the receiver normal n. Penumbra's rings
// are oriented about the *emitter's* normal (which faces p), the opposite sense, so the
// functions here take rings CCW about the emitter normal and flip the sign.
#pragma once
#include <vector>
#include "penumbra/aspect/vec3.hpp"

namespace penumbra {

/// Point-to-polygon form factor F = E/(πL) from p (unit normal n) to the region whose
/// boundary is `rings` (outer rings CCW about the emitter's normal, holes CW; the region is
/// their signed sum). Each ring is first clipped to p's tangent half-space n·(x−p) ≥ 0,
/// since the part below the horizon sends no light. Degenerate rings and zero-length
/// edges contribute zero.
double form_factor(Vec3 p, Vec3 n, const std::vector<std::vector<Vec3>>& rings);

/// The same for one ring.
double form_factor(Vec3 p, Vec3 n, const std::vector<Vec3>& ring);

/// The same for the triangle a, b, c (CCW about the emitter's normal), without allocating:
/// the inner loop of the radiosity gather.
double form_factor(Vec3 p, Vec3 n, Vec3 a, Vec3 b, Vec3 c);

/// Analytic form factor from a point to a parallel a × b rectangle at height c, the
/// point's normal through one corner of it (docs/maths.md, "Lambert"): the closed form tests check against.
double corner_rectangle_form_factor(double a, double b, double c);

}  // namespace penumbra
