#include "penumbra/radiosity/hierarchical_solver.hpp"
#include "penumbra/aspect/seconds_since.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace penumbra {
namespace {

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
double max_channel(Rgb c) { return std::max({std::fabs(c.r), std::fabs(c.g), std::fabs(c.b)}); }

// Pull: every inner node's value is the area mean of its children's (children come after
// their parent in the pre-order numbering, so a backward pass sees them first).
template <class T>
void pull(const Hierarchy& h, std::vector<T>& value) {
  for (int i = int(h.nodes.size()) - 1; i >= 0; --i) {
    const HierarchyNode& n = h.nodes[i];
    if (n.leaf()) continue;
    const HierarchyNode &a = h.nodes[n.children[0]], &b = h.nodes[n.children[1]];
    value[i] = n.area > 0 ? (a.area / n.area) * value[n.children[0]] + (b.area / n.area) * value[n.children[1]]
                          : 0.5 * (value[n.children[0]] + value[n.children[1]]);
  }
}

// Gather then push: per node the links' sum, then each node adds its ancestors' (a forward
// pass: parents first). Leaves then hold their total gathered irradiance.
template <class T>
std::vector<T> gather_push(const Hierarchy& h, const Links& links, const std::vector<T>& exitance) {
  std::vector<T> gathered(h.nodes.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, h.nodes.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      T sum{};
      for (const Link& l : links.by_receiver[i]) sum += double(l.transport) * exitance[l.source];
      gathered[i] = sum;
    }
  });
  for (size_t i = 0; i < h.nodes.size(); ++i)
    if (h.nodes[i].parent >= 0) gathered[i] += gathered[h.nodes[i].parent];
  return gathered;
}

}  // namespace

Rgb gather_at(const HierarchicalState& state, const DiscontinuityMesh& mesh, int element, Vec3 x, Vec3 n) {
  const Hierarchy& h = state.hierarchy;
  Rgb sum;
  for (int a = h.leaf_of_element[element]; a >= 0; a = h.nodes[a].parent)
    for (const Link& l : state.links.by_receiver[a])
      sum += (double(l.visibility) * point_form_factor(h, mesh, x, n, l.source)) * state.exitance[l.source];
  return sum;
}

std::vector<double> apply_transport(const HierarchicalState& state, const DiscontinuityMesh& mesh,
                                    const std::vector<double>& element_exitance) {
  const Hierarchy& h = state.hierarchy;
  std::vector<double> r(h.nodes.size(), 0.0);
  for (size_t e = 0; e < mesh.elements.size(); ++e)
    if (h.leaf_of_element[e] >= 0) r[h.leaf_of_element[e]] = element_exitance[e];
  pull(h, r);
  const std::vector<double> g = gather_push(h, state.links, r);
  std::vector<double> out(mesh.elements.size(), 0.0);
  for (size_t e = 0; e < mesh.elements.size(); ++e)
    if (h.leaf_of_element[e] >= 0) out[e] = g[h.leaf_of_element[e]];
  return out;
}

RadiositySolution solve_hierarchical(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                     const DiscontinuityMesh& mesh,
                                     const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct,
                                     const Visibility& visibility, const RadiosityParams& params,
                                     HierarchicalState* keep, const std::vector<Rgb>& element_reflectance) {
  RadiositySolution sol;
  RadiosityStats& st = sol.stats;
  const size_t N = mesh.nodes.size(), M = mesh.elements.size();
  // An element's mean reflectance (a texture integrated over it), else its face's.
  const bool per_element = !element_reflectance.empty();
  auto element_rho = [&](size_t e) {
    return per_element ? element_reflectance[e] : materials[mesh.elements[e].face].reflectance;
  };
  st.nodes = N;
  st.elements = M;
  const std::vector<Vec3> points = node_evaluation_points(mesh);
  auto normal = [&](int face) { return polyhedra.faces[face].normal; };

  auto t0 = std::chrono::steady_clock::now();
  sol.direct.assign(N, Rgb{});
  tbb::parallel_for(size_t(0), N, [&](size_t v) {
    sol.direct[v] = direct(mesh.nodes[v].face, points[v], normal(mesh.nodes[v].face));
  });
  st.seconds_direct = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  HierarchicalState local;
  HierarchicalState& hs = keep ? *keep : local;
  hs.hierarchy = build_hierarchy(polyhedra, mesh);
  const Hierarchy& h = hs.hierarchy;
  const size_t H = h.nodes.size();
  st.hierarchy_nodes = H;

  // Per leaf: its direct irradiance's mean (the linear interpolant's, the mean of its nodes)
  // and reflectance.
  const std::vector<Rgb> direct_mean = element_direct_means(polyhedra, mesh, direct, params.direct_quadrature, sol.direct);
  std::vector<Rgb> leaf_direct(H), rho(H);
  for (size_t i = 0; i < H; ++i) {
    const HierarchyNode& n = h.nodes[i];
    if (!n.leaf()) continue;
    leaf_direct[i] = direct_mean[n.element];
    rho[i] = element_rho(n.element);
  }
  std::vector<Rgb>& R = hs.exitance;
  R.assign(H, Rgb{});
  for (size_t i = 0; i < H; ++i)
    if (h.nodes[i].leaf()) R[i] = rho[i] * leaf_direct[i];
  pull(h, R);
  const std::vector<Rgb> first_reflection = R;
  std::vector<Rgb> gathered(H);

  const int rounds = params.bounces == 0 ? 0 : std::max(1, params.refinement_rounds);
  // The final gather at the nodes is itself a bounce: N indirect bounces take N − 1 sweeps.
  const int max_sweeps = params.bounces < 0 ? params.max_iterations : params.bounces - 1;
  double seconds_links = 0, seconds_sweeps = 0;
  for (int round = 0; round < rounds; ++round) {
    const auto tl = std::chrono::steady_clock::now();
    std::vector<double> lum(H);
    for (size_t i = 0; i < H; ++i) lum[i] = luminance(R[i]);
    hs.links = refine_links(h, polyhedra, mesh, lum, visibility, params.link_tolerance, params.visibility_samples);
    seconds_links += seconds_since(tl);
    if (params.progress) params.progress((long long)(N / rounds));
    const auto ts = std::chrono::steady_clock::now();
    R = first_reflection;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      gathered = gather_push(h, hs.links, R);
      std::vector<Rgb> next(H);
      double change = 0, scale = 0;
      for (size_t i = 0; i < H; ++i) {
        if (!h.nodes[i].leaf()) continue;
        next[i] = rho[i] * (leaf_direct[i] + gathered[i]);
        change = std::max(change, max_channel(Rgb{next[i].r - R[i].r, next[i].g - R[i].g, next[i].b - R[i].b}));
        scale = std::max(scale, max_channel(next[i]));
      }
      pull(h, next);
      R.swap(next);
      st.iterations = sweep + 1;
      st.residual = scale > 0 ? change / scale : 0;
      if (params.bounces < 0 && st.residual <= params.tolerance) break;
    }
    seconds_sweeps += seconds_since(ts);
  }
  hs.leaf_indirect = gathered;
  st.pairs_examined = hs.links.stats.pairs_examined;
  st.pairs_kept = hs.links.stats.links;
  st.shadow_rays = hs.links.stats.shadow_rays;
  st.matrix_bytes = size_t(hs.links.stats.links) * sizeof(Link) + H * sizeof(HierarchyNode);
  st.seconds_form_factors = seconds_links;

  // The mesh nodes: a final gather through the links at each node's evaluation point, in
  // the element that point lies in (the one node_evaluation_points moved it towards).
  const auto tg = std::chrono::steady_clock::now();
  std::vector<int> element_of(N, -1);
  for (size_t e = 0; e < M; ++e)
    for (int v : mesh.elements[e].nodes)
      if (element_of[v] < 0) element_of[v] = int(e);
  const std::vector<Vec3> gather_points = indirect_evaluation_points(polyhedra, mesh);
  sol.indirect.assign(N, Rgb{});
  if (rounds > 0)
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 64), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t v = r.begin(); v < r.end(); ++v) {
        const int e = element_of[v];
        if (e < 0 || h.leaf_of_element[e] < 0) continue;
        sol.indirect[v] = gather_at(hs, mesh, e, gather_points[v], normal(mesh.nodes[v].face));
      }
    });
  // No centroid values (RadiositySolution::centroid_indirect): the links' gather at a point
  // is low by ~0.5% (group sources by their centroid's point kernel), which the bubble
  // would carry into the interpolant (Cornell, 4,000 elements: −0.66% against −0.24%).
  st.seconds_solve = seconds_sweeps + seconds_since(tg);

  sol.radiosity.resize(N);
  const std::vector<Rgb> node_rho = per_element ? node_reflectance(mesh, element_reflectance) : std::vector<Rgb>{};
  for (size_t v = 0; v < N; ++v) {
    const SurfaceMaterial& m = materials[mesh.nodes[v].face];
    const Rgb rho_v = per_element ? node_rho[v] : m.reflectance;
    sol.radiosity[v] = std::numbers::pi * m.emission + rho_v * (sol.direct[v] + sol.indirect[v]);
  }
  finish_element_means(materials, mesh, direct_mean, element_reflectance, sol);
  return sol;
}

}  // namespace penumbra
