// Diffuse interreflection on a mesh (discontinuity_mesh.hpp) by point collocation: the
// radiosity is linear over each element, known at its nodes, and at every node
//
//   R(x) = ρ(x) · (E_d(x) + E_i(x)),   E_i(x) = Σ_E  F(x → E) · V(x, E) · R̄(E)
//
// where R is the reflected exitance, E_d the exact direct irradiance from the lights (the
// σ-aspect graph or the brute force, supplied by the caller), R̄(E) the mean of R over
// element E (the mean of its three nodes: exact for the linear interpolant), F(x → E) the
// exact point-to-triangle form factor (Lambert's closed form, lambert.hpp, horizon-clipped)
// and V(x, E) the fraction of stratified points on E that x sees (Embree shadow rays,
// through the Visibility interface). The emitters' own emission is not gathered: it reaches
// every node exactly through E_d. Jacobi iteration, so that after N sweeps the solution
// holds exactly N indirect bounces; iterated to a stated residual by default.
//
// Approximations (stated, measured in the tests): R constant at its element mean inside
// the gather integral (error O(h·|∇R|)); visibility as a sample fraction times the
// unoccluded form factor (one ray for pairs with F < far_form_factor); faces lit from
// their front side only.
#pragma once
#include <functional>
#include <string>
#include <vector>
#include "penumbra/aspect/polyhedra.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"

namespace penumbra {

/// Whether segments are unblocked: for each of `count` (≤ 16) targets, writes 1 when nothing
/// lies strictly between origin and the target, else 0. Implemented with Embree by the
/// renderer; must be thread-safe.
class Visibility {
 public:
  virtual ~Visibility() = default;
  virtual void visible(Vec3 origin, const Vec3* targets, int count, float* out) const = 0;
};

/// Per polyhedra face: its diffuse reflectance and emitted radiance.
struct SurfaceMaterial {
  Rgb reflectance;
  Rgb emission;
};

/// How the gather is carried: every node against every element (this file), or links
/// between nodes of a hierarchy refined by an error bound (hierarchical_solver.hpp).
enum class RadiositySolver { all_pairs, hierarchical };
const char* to_string(RadiositySolver s);
bool parse_radiosity_solver(const std::string& s, RadiositySolver& out);

struct RadiosityParams {
  RadiositySolver solver = RadiositySolver::all_pairs;
  int bounces = -1;             ///< -1: to convergence; 0: direct light only; N: N indirect bounces
  double tolerance = 1e-4;      ///< converged when no node's R changes by more than this × max R
  int max_iterations = 500;
  int visibility_samples = 4;   ///< shadow rays per node–element pair: 1, 4 or 16 (0: no occlusion)
  /// Pairs whose unoccluded form factor is below this get a single ray (at the element's
  /// centroid) instead of visibility_samples; 0 gives every pair the full count.
  double far_form_factor = 1e-3;
  /// hierarchical: a link may mis-transport at most this fraction of the scene's reflected
  /// power (link_refinement.hpp); refinement rounds against the exitance (1: against ρ·E_d
  /// only).
  double link_tolerance = 1e-5;
  int refinement_rounds = 2;
  /// Points per element (1, 4, 16 or 64, stratified) at which the exact direct light is
  /// averaged for the element's mean exitance — the power it sends into the gather and the
  /// power it absorbs. 0: the mean of its three nodes (the linear interpolant's mean, which
  /// misses the direct light's curvature: −1.4% of the first bounce in a closed room of
  /// 1,664 elements).
  int direct_quadrature = 16;
  /// Called with the number of nodes just finished (form factors, or a final gather), from
  /// any thread; may be empty.
  std::function<void(long long nodes)> progress;
};

struct RadiosityStats {
  size_t nodes = 0, elements = 0;
  long long pairs_examined = 0, pairs_kept = 0, shadow_rays = 0;
  size_t matrix_bytes = 0;      ///< the gather matrix, or the links and the hierarchy
  size_t hierarchy_nodes = 0;   ///< hierarchical: nodes of the hierarchy (pairs_kept: its links)
  int iterations = 0;
  double residual = 0;          ///< the last sweep's max change over max R
  double seconds_direct = 0, seconds_form_factors = 0, seconds_solve = 0;
  Rgb emitted_power;            ///< Σ over emitting elements of π·Le·A
  Rgb absorbed_power;           ///< Σ over elements of (1 − ρ)·Ē_total·A
  Rgb reflected_power;          ///< Σ over elements of R̄·A
};

struct RadiositySolution {
  std::vector<Rgb> direct;      ///< per node: direct irradiance E_d
  std::vector<Rgb> indirect;    ///< per node: indirect irradiance E_i
  std::vector<Rgb> radiosity;   ///< per node: exitance B = π·Le + ρ·(E_d + E_i)
  std::vector<Rgb> element_exitance;  ///< per element: mean reflected exitance R̄ (what it sends)
  /// Per element: E_i gathered at its centroid; empty: the indirect light is linear over
  /// each element.
  std::vector<Rgb> centroid_indirect;
  RadiosityStats stats;

  /// The indirect light's interpolant over element `e` (index k) at barycentric b: linear in
  /// the nodes plus the cubic bubble 27·b0·b1·b2·(E_i(c) − the nodes' mean), which is zero on
  /// the element's edges (so the interpolant stays continuous) and passes through the value
  /// gathered at the centroid c. Where E_i bends inside an element (near a concave corner,
  /// a contact, under a bright spot) the linear interpolant alone misses by a bias of one
  /// sign (tests/test_indirect_reference.cpp measures it).
  Rgb indirect_at(const MeshElement& e, size_t k, const std::array<double, 3>& b) const {
    Rgb out = interpolate(indirect, e, b);
    if (!centroid_indirect.empty()) out += indirect_bubble(e, k, b);
    return out;
  }
  /// The bubble term of indirect_at alone (zero when no centroid values were gathered).
  Rgb indirect_bubble(const MeshElement& e, size_t k, const std::array<double, 3>& b) const {
    if (centroid_indirect.empty()) return {};
    return (27 * b[0] * b[1] * b[2]) * (centroid_indirect[k] + (-1.0) * node_mean(indirect, e));
  }
  /// The element's mean of E_i — what it sends on (R̄) and what enters the power balance:
  /// ¼ × the nodes' mean + ¾ × the centroid's value, the triangle rule exact for quadratics
  /// (the nodes' mean alone is exact for linear E_i only, and where E_i is concave it is
  /// low every bounce: Cornell box, 4,000 elements, indirect light against the path tracer
  /// at 500 points −0.69% with it, −0.24% with the interpolant's own mean 0.55/0.45,
  /// −0.05% with this rule).
  Rgb indirect_mean(const MeshElement& e, size_t k) const {
    const Rgb nodes = node_mean(indirect, e);
    return centroid_indirect.empty() ? nodes : 0.25 * nodes + 0.75 * centroid_indirect[k];
  }
  /// A per-node quantity's mean over an element's three nodes.
  static Rgb node_mean(const std::vector<Rgb>& values, const MeshElement& e) {
    return (1.0 / 3) * (values[e.nodes[0]] + values[e.nodes[1]] + values[e.nodes[2]]);
  }

  /// A per-node quantity interpolated linearly at barycentric coordinates in an element.
  static Rgb interpolate(const std::vector<Rgb>& values, const MeshElement& e, const std::array<double, 3>& b) {
    return b[0] * values[e.nodes[0]] + b[1] * values[e.nodes[1]] + b[2] * values[e.nodes[2]];
  }
};

/// Per element, the mean of the exact direct irradiance over `points` stratified points
/// (the centroids of its 4^k midpoint subdivisions, `points` = 4^k), in parallel; `points`
/// 0 gives the mean of the values at its three nodes (`node_direct`).
std::vector<Rgb> element_direct_means(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh,
                                      const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct, int points,
                                      const std::vector<Rgb>& node_direct);

/// Fills sol.element_exitance (each element's reflected exitance: its reflectance × the
/// mean of the direct light, `direct_mean`, plus sol.indirect_mean) and
/// the power balance in sol.stats (emitted, absorbed, reflected) over those means.
/// `element_reflectance` empty: each face's material reflectance. Both solvers end so.
void finish_element_means(const std::vector<SurfaceMaterial>& materials, const DiscontinuityMesh& mesh,
                          const std::vector<Rgb>& direct_mean, const std::vector<Rgb>& element_reflectance,
                          RadiositySolution& sol);

/// The centroid of one element.
Vec3 element_centroid(const DiscontinuityMesh& mesh, const MeshElement& e);
/// The point at which node i's values are evaluated: its position moved just inside one of
/// its elements (node_sample_point, discontinuity_mesh.hpp). On a face's boundary the limit
/// from inside differs from the value on the boundary line (a point on the line where a
/// wall meets the floor sees the wall edge-on, F = 0, while every point of the floor next
/// to it sees the wall with F → ½), and across a D0 curve each duplicated node takes its
/// own side's limit.
std::vector<Vec3> node_evaluation_points(const DiscontinuityMesh& mesh);
/// The points at which the nodes' indirect light is gathered: node_evaluation_points, except
/// near the outline of a face hanging a gap h > 0 in front of another (a light under the
/// ceiling, contact_curves.hpp). There the hanging face hides from a receiver point at
/// distance δ from its outline the directions below elevation atan(h/δ) on its side: the
/// indirect light dips in a band of width ~h (Cornell box, h = 1e-4 m: a node 1e-6 m off the
/// light's outline gathers 0.08 against 0.34 a millimetre away), far narrower than any
/// element, so a node there would pull its whole element down (the ceiling near the light
/// −20% to −50% over 2 cm). Such a node gathers kGapShift·h further in, towards the centroid
/// of its first element (at most half-way), where the hidden fraction is
/// ½·h²/(h² + δ²) ≤ 1.2e-3 of the hemisphere; the band's own area is negligible.
/// Touching contacts (h = 0, a box on the floor) keep the limit: there the dip spans the
/// resting body's height and the mesh resolves it. At a corner of the D0 curves (the box's
/// footprint corner) the limit depends on the direction of approach; there every element
/// has its own node (node_splitting.cpp), so each takes its own element's limit.
inline constexpr double kGapShift = 20;
std::vector<Vec3> indirect_evaluation_points(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh);
/// Per element: its centroid.
std::vector<Vec3> element_centroids(const DiscontinuityMesh& mesh);

/// F(x → E)·V(x, E) from point x (normal n) to element e of `mesh`, with the visibility
/// sampling of `visibility_samples`.
double element_form_factor(Vec3 x, Vec3 n, const DiscontinuityMesh& mesh, const Polyhedra& polyhedra,
                           int element, const Visibility& visibility, int visibility_samples);

/// Solves the interreflection. `direct(face, p, n)` is the exact direct irradiance (called
/// in parallel, once per node, at node_evaluation_points). `element_reflectance`, when not
/// empty, is each element's mean reflectance (a textured face's varies over it): a node then
/// reflects with the area-weighted mean of its elements'.
RadiositySolution solve_radiosity(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                  const DiscontinuityMesh& mesh,
                                  const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct,
                                  const Visibility& visibility, const RadiosityParams& params,
                                  const std::vector<Rgb>& element_reflectance = {});

/// Per node: the area-weighted mean of its elements' reflectances.
std::vector<Rgb> node_reflectance(const DiscontinuityMesh& mesh, const std::vector<Rgb>& element_reflectance);

/// A final gather (two-pass radiosity): the indirect irradiance at every node of `target`
/// from the converged reflected exitance that `solution` holds on `source` — so that a fine
/// mesh is shaded from a coarse solve at the cost of one N_target × M_source pass instead
/// of iterating N_target × M_target. Same form factors and visibility as the solve.
std::vector<Rgb> gather_indirect(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                 const DiscontinuityMesh& source, const RadiositySolution& solution,
                                 const DiscontinuityMesh& target, const Visibility& visibility,
                                 const RadiosityParams& params);

}  // namespace penumbra
