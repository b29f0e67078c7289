// Hierarchical radiosity on the discontinuity mesh: the same equation as
// radiosity_solver.hpp, R = ρ·(E_d + E_i), with the gather E_i carried by links between
// nodes of a hierarchy (hierarchy.hpp) refined by a bound on the power each link may
// mis-transport (link_refinement.hpp), so that the number of links grows about linearly
// with the elements instead of as their square.
//
// Iteration: gather (every node sums transport × R̄ over its links), push (each node's
// gathered irradiance is added to all its descendants'), pull (a node's R̄ is the area
// mean of its children's); Jacobi, so N sweeps hold exactly N indirect bounces. The links
// are refined against the exitance twice: against ρ·E_d first, then against the solution
// of that (Hanrahan's BF refinement: a link's error scales with what its source sends).
//
// The mesh nodes' indirect light comes from a final gather through the links: a node x in
// element e gathers, over the links of e's leaf and of all its ancestors, F(x → s)·V·R̄(s)
// with F re-evaluated at x (Lambert's closed form to a leaf element, the point kernel to
// larger sources) — so the interpolant gets point values rather than the leaves'
// piecewise-constant means; every element's centroid gathers the same way, for the bubble
// term of the interpolant and the element means (RadiositySolution::centroid_indirect, as
// in the all-pairs solve). `gather_at` does the same at any point (`--method radiosity`'s
// two-pass shading mesh, final gathers at shading points).
#pragma once
#include <functional>
#include <vector>
#include "penumbra/radiosity/hierarchy.hpp"
#include "penumbra/radiosity/link_refinement.hpp"
#include "penumbra/radiosity/radiosity_solver.hpp"

namespace penumbra {

/// What a final gather needs from a hierarchical solve.
struct HierarchicalState {
  Hierarchy hierarchy;
  Links links;
  std::vector<Rgb> exitance;   ///< per hierarchy node: R̄, the reflected exitance's area mean
  std::vector<Rgb> leaf_indirect;  ///< per hierarchy node (leaves only): the gathered E_i at its centroid
};

/// Solves like solve_radiosity (same inputs, same solution per mesh node), hierarchically;
/// `state`, when given, keeps what gather_at needs.
RadiositySolution solve_hierarchical(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                     const DiscontinuityMesh& mesh,
                                     const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct,
                                     const Visibility& visibility, const RadiosityParams& params,
                                     HierarchicalState* state = nullptr,
                                     const std::vector<Rgb>& element_reflectance = {});

/// Indirect irradiance at x (normal n) inside mesh element `element`, gathered through the
/// links of its leaf and its ancestors.
Rgb gather_at(const HierarchicalState& state, const DiscontinuityMesh& mesh, int element, Vec3 x, Vec3 n);

/// One application of the hierarchical transport (gather, push) to per-leaf exitances:
/// returns per mesh element the irradiance its leaf gathers. For the invariant tests
/// (reciprocity: the transport from element j to i is the result at i for R = 1 on j).
std::vector<double> apply_transport(const HierarchicalState& state, const DiscontinuityMesh& mesh,
                                    const std::vector<double>& element_exitance);

}  // namespace penumbra
