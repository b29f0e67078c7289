// Links of hierarchical radiosity (Hanrahan–Salzman–Aupperle 1991, with clusters in the
// manner of Smits–Arvo–Greenberg 1994): which pairs of hierarchy nodes exchange light, and
// how much. A link r ← s says: every point of r gathers `transport` × R̄(s) of irradiance,
// R̄(s) being s's mean reflected exitance; transport = F·V with F the form factor from r to s
// and V the kernel-weighted fraction of shadow rays between them that arrive.
//
// Refinement, from the root paired with itself. For a pair (r, s) at centroid distance d,
// bounding radii ρ_r + ρ_s = ρ < d, the directions between them lie within β = asin(ρ/d) of
// the centroid direction, so the kernel K = cos θ_r cos θ_s / (π r²) over the pair lies in
//   [K_min, K_max] = [c_r⁻ c_s⁻ / (π (d+ρ)²),  c_r⁺ c_s⁺ / (π (d−ρ)²)]
// where c⁺ / c⁻ are the largest / smallest cosines over that cone widened by each node's
// normal cone. The error of a link is the power it may mis-transport:
//   ε(r, s) = A_r · A_s · R̄(s) · (K_max − K_min)            (geometry)
//   ε_V(r, s) = A_r · R̄(s) · F(r, s)  if its shadow rays disagree, else 0  (visibility)
// A pair is linked when ε ≤ τ and ε_V ≤ τ (τ = link_tolerance × the reflected power),
// else the node of the larger radius is split (a leaf element never is; two leaves are
// always linked). A pair straddling a horizon (c_r⁻ = 0 or c_s⁻ = 0 while both c⁺ > 0) whose
// centroid sees nothing of it (F = 0) is split while A_r·A_s·R̄(s)·K_max > τ: linked, it
// would carry nothing of what the rest of the pair exchanges. Pairs on one face, and pairs facing away from each other (c_r⁺ ≤ 0
// or c_s⁺ ≤ 0), exchange nothing. The form factor of a link to a leaf element from a node on
// one face is Lambert's closed form at the receiver's centroid (lambert.hpp); every other
// link takes the point kernel between centroids, A_s · cos θ_r cos θ_s / (π d²), with the
// cosines of the normal-cone axes — a cluster's children have normals within its cone, so
// its error is inside the bound above.
#pragma once
#include <functional>
#include <vector>
#include "penumbra/radiosity/hierarchy.hpp"
#include "penumbra/radiosity/radiosity_solver.hpp"

namespace penumbra {

struct Link {
  int source = -1;
  float transport = 0;   ///< F·V
  float visibility = 1;  ///< V alone (a final gather at other points re-evaluates F)
};

struct LinkStats {
  long long pairs_examined = 0, links = 0, shadow_rays = 0, leaf_links = 0, cluster_links = 0;
  double tolerance = 0;  ///< τ, absolute (power)
};

/// The links, grouped by receiver node.
struct Links {
  std::vector<std::vector<Link>> by_receiver;
  LinkStats stats;
};

/// The form factor and the two error terms of a candidate link (exposed for tests).
struct LinkEstimate {
  bool exchanges = false;  ///< false: same face or facing away
  double form_factor = 0;  ///< unoccluded F from r to s
  double kernel_min = 0, kernel_max = 0;  ///< bounds of the point kernel over the pair (∞: overlapping)
  /// Part of the pair is below the other's horizon (a smallest cosine is 0): the centroid
  /// estimate may then see nothing of a pair that does exchange light (or all of one that
  /// half does), a bias of one sign, so such pairs are split down to the leaves.
  bool straddles_horizon = false;
};

LinkEstimate estimate_link(const Hierarchy& h, const DiscontinuityMesh& mesh, int receiver, int source);

/// Refines links from the root against `source_exitance` (per hierarchy node: luminance of
/// R̄, e.g. from the previous solve) with τ = tolerance × Σ_leaves A·R̄.
Links refine_links(const Hierarchy& h, const Polyhedra& polyhedra, const DiscontinuityMesh& mesh,
                   const std::vector<double>& source_exitance, const Visibility& visibility, double tolerance,
                   int visibility_samples);

/// F(x → s) for a point x (normal n) of a receiver's face: Lambert's closed form when s is a
/// leaf element, else the point kernel to s's centroid (used by the final gather).
double point_form_factor(const Hierarchy& h, const DiscontinuityMesh& mesh, Vec3 x, Vec3 n, int source);

}  // namespace penumbra
