#include "penumbra/radiosity/radiosity_solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>

#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/lambert.hpp"
#include "penumbra/aspect/seconds_since.hpp"

namespace penumbra {
namespace {

double max_channel(Rgb c) { return std::max({std::fabs(c.r), std::fabs(c.g), std::fabs(c.b)}); }

// Stratified points on a triangle: the centroids of its 4^level midpoint subdivisions
// (1, 4 or 16 points), each standing for an equal share of the area.
void stratified_points(Vec3 a, Vec3 b, Vec3 c, int level, Vec3* out, int& count) {
  if (level == 0) {
    out[count++] = (1.0 / 3) * (a + b + c);
    return;
  }
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  stratified_points(a, ab, ca, level - 1, out, count);
  stratified_points(ab, b, bc, level - 1, out, count);
  stratified_points(ca, bc, c, level - 1, out, count);
  stratified_points(ab, bc, ca, level - 1, out, count);
}

// Shadow rays start this far off the receiver and end this far in front of the element:
// Embree works in float (about 1e-7 of the scene), and a ray from a node near a corner to
// an element of the adjacent wall runs a hair above that wall all the way.
double ray_offset(const Polyhedra& p) { return 1e-6 * p.diagonal(); }
double target_lift(const Polyhedra& p) { return 1e-5 * p.diagonal(); }

// The share of the point kernel cos θ cos θ' / r² that stratified point y of an element
// carries as seen from x: the visibility fraction is weighted by it, so that a partly
// hidden element near x counts the hidden part by how much light it would have sent
// (an unweighted fraction is biased on coarse elements: 30–50% reciprocity errors).
double kernel_weight(Vec3 x, Vec3 n, Vec3 y, Vec3 ny) {
  const Vec3 d = y - x;
  const double r2 = dot(d, d);
  const double c = std::max(dot(n, d), 0.0) * std::max(-dot(ny, d), 0.0);
  return r2 > 0 ? c / (r2 * r2) : 0;
}

int subdivision_level(int samples) { return samples >= 16 ? 2 : samples >= 4 ? 1 : 0; }

// One row of the gather: the elements point x sees, each with F·V, handed to a sink
// (int element, double F·V). The visibility rays go out in packets of up to 16 (Embree's
// stream), flushed as they fill; pairs whose rays are all blocked are not handed on.
class RowBuilder {
 public:
  RowBuilder(Vec3 x, Vec3 n, const DiscontinuityMesh& mesh, const Polyhedra& polyhedra, const Visibility& visibility,
             int visibility_samples, double far_form_factor)
      : x_(x), n_(n), origin_(x + ray_offset(polyhedra) * n), lift_(target_lift(polyhedra)), mesh_(mesh),
        polyhedra_(polyhedra), visibility_(visibility),
        level_(visibility_samples <= 0 ? -1 : subdivision_level(visibility_samples)),
        far_form_factor_(far_form_factor) {}

  /// Every element not on `own_face` (a planar face does not see itself; −1: none skipped).
  template <class Sink>
  void build(int own_face, Sink&& sink) {
    for (int e = 0; e < int(mesh_.elements.size()); ++e)
      if (mesh_.elements[e].face != own_face) add(e, sink);
    flush(sink);
  }

  template <class Sink>
  void add(int e, Sink& sink) {
    ++examined;
    const MeshElement& el = mesh_.elements[e];
    const Vec3 a = mesh_.nodes[el.nodes[0]].position, b = mesh_.nodes[el.nodes[1]].position,
               c = mesh_.nodes[el.nodes[2]].position;
    const Vec3 ne = polyhedra_.faces[el.face].normal;
    // One-sided: x must be in front of the element (form_factor clips to x's horizon).
    if (dot(ne, x_ - a) <= 0) return;
    const double f = form_factor(x_, n_, a, b, c);
    if (!(f > 0)) return;
    if (level_ < 0) {  // no occlusion
      sink(e, f);
      return;
    }
    // Elements that send little (F below far_form_factor) get one ray at their centroid:
    // their visibility errors average out over the many of them, and they are most pairs.
    const int level = f < far_form_factor_ ? 0 : level_;
    if (batch_ + (1 << (2 * level)) > 16) flush(sink);
    int count = 0;
    stratified_points(a, b, c, level, targets_ + batch_, count);
    for (int i = 0; i < count; ++i) {
      weight_[batch_ + i] = kernel_weight(x_, n_, targets_[batch_ + i], ne);
      targets_[batch_ + i] += lift_ * ne;
      owner_[batch_ + i] = int(pending_.size());
    }
    batch_ += count;
    pending_.push_back({e, f});
  }

  template <class Sink>
  void flush(Sink& sink) {
    if (batch_ == 0) return;
    visibility_.visible(origin_, targets_, batch_, seen_);
    rays += batch_;
    seen_weight_.assign(pending_.size(), 0);
    total_weight_.assign(pending_.size(), 0);
    for (int i = 0; i < batch_; ++i) {
      total_weight_[owner_[i]] += weight_[i];
      if (seen_[i] > 0.5f) seen_weight_[owner_[i]] += weight_[i];
    }
    for (size_t k = 0; k < pending_.size(); ++k) {
      const double fraction = total_weight_[k] > 0 ? seen_weight_[k] / total_weight_[k] : 1.0;
      if (fraction > 0) sink(pending_[k].first, pending_[k].second * fraction);
    }
    pending_.clear();
    batch_ = 0;
  }

  long long rays = 0, examined = 0;

 private:
  Vec3 x_, n_, origin_;
  double lift_;
  const DiscontinuityMesh& mesh_;
  const Polyhedra& polyhedra_;
  const Visibility& visibility_;
  int level_;
  double far_form_factor_;
  Vec3 targets_[16];
  int owner_[16];     // which pending pair a target belongs to
  float seen_[16];
  double weight_[16];
  int batch_ = 0;
  std::vector<std::pair<int, double>> pending_;  // element, unoccluded F, over the batch
  std::vector<double> seen_weight_, total_weight_;
};

}  // namespace

const char* to_string(RadiositySolver s) { return s == RadiositySolver::hierarchical ? "hierarchical" : "all-pairs"; }

bool parse_radiosity_solver(const std::string& s, RadiositySolver& out) {
  if (s == "hierarchical") { out = RadiositySolver::hierarchical; return true; }
  if (s == "all-pairs") { out = RadiositySolver::all_pairs; return true; }
  return false;
}

std::vector<Rgb> element_direct_means(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh,
                                      const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct, int points,
                                      const std::vector<Rgb>& node_direct) {
  std::vector<Rgb> out(mesh.elements.size());
  const int level = points >= 64 ? 3 : points >= 16 ? 2 : points >= 4 ? 1 : 0;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.elements.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<Vec3> pts(size_t(1) << (2 * level));
    for (size_t e = r.begin(); e < r.end(); ++e) {
      const MeshElement& el = mesh.elements[e];
      Rgb sum;
      if (points <= 0) {
        for (int v : el.nodes) sum += node_direct[v];
        out[e] = (1.0 / 3) * sum;
        continue;
      }
      int count = 0;
      const Vec3 a = mesh.nodes[el.nodes[0]].position, b = mesh.nodes[el.nodes[1]].position,
                 c = mesh.nodes[el.nodes[2]].position;
      stratified_points(a, b, c, level, pts.data(), count);
      const Vec3 n = polyhedra.faces[el.face].normal;
      for (int i = 0; i < count; ++i) sum += direct(el.face, pts[i], n);
      out[e] = (1.0 / count) * sum;
    }
  });
  return out;
}

Vec3 element_centroid(const DiscontinuityMesh& mesh, const MeshElement& e) {
  return (1.0 / 3) * (mesh.nodes[e.nodes[0]].position + mesh.nodes[e.nodes[1]].position + mesh.nodes[e.nodes[2]].position);
}

std::vector<Vec3> element_centroids(const DiscontinuityMesh& mesh) {
  std::vector<Vec3> c(mesh.elements.size());
  for (size_t e = 0; e < c.size(); ++e) c[e] = element_centroid(mesh, mesh.elements[e]);
  return c;
}

std::vector<Vec3> node_evaluation_points(const DiscontinuityMesh& mesh) {
  std::vector<Vec3> points(mesh.nodes.size());
  std::vector<char> done(mesh.nodes.size(), 0);
  for (size_t e = 0; e < mesh.elements.size(); ++e)
    for (int i = 0; i < 3; ++i) {
      const int v = mesh.elements[e].nodes[i];
      if (!done[v]) points[v] = node_sample_point(mesh, int(e), i);
      done[v] = 1;
    }
  for (size_t v = 0; v < points.size(); ++v)
    if (!done[v]) points[v] = mesh.nodes[v].position;
  return points;
}

// A contact outline (contact_curves) with the gap h its face hangs in front of the
// receiver: the largest distance of the face's vertices from the receiver's plane.
struct ContactOutline {
  int face;  // the receiver
  Vec3 a, b;
  double gap;
};

static std::vector<ContactOutline> contact_outlines(const Polyhedra& polyhedra) {
  std::vector<ContactOutline> out;
  for (const Curve& c : contact_curves(polyhedra)) {
    const Face& recv = polyhedra.faces[c.face];
    double gap = 0;
    for (const auto& loop : polyhedra.faces[c.generators[0].id].loops)
      for (int v : loop) gap = std::max(gap, std::fabs(dot(recv.normal, polyhedra.vertices[v]) - recv.offset));
    out.push_back({c.face, c.a, c.b, gap});
  }
  return out;
}

std::vector<Vec3> indirect_evaluation_points(const Polyhedra& polyhedra, const DiscontinuityMesh& mesh) {
  // (At the ends of touching contact outlines every element has its own node, node_splitting.cpp,
  // so node_evaluation_points already takes each element's own limit there.)
  std::vector<Vec3> points = node_evaluation_points(mesh);
  const std::vector<ContactOutline> contacts = contact_outlines(polyhedra);
  // The contact outlines whose face hangs a positive gap h in front of the receiver, per
  // receiving face.
  std::vector<std::vector<ContactOutline>> outlines(polyhedra.faces.size());
  const double touching = 1e-9 * polyhedra.diagonal();
  bool any = false;
  for (const ContactOutline& c : contacts) {
    if (c.gap <= touching) continue;
    outlines[c.face].push_back(c);
    any = true;
  }
  if (!any) return points;
  auto distance_to_segment = [](Vec3 p, Vec3 a, Vec3 b) {
    const Vec3 ab = b - a;
    const double l2 = dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    return length(p - (a + t * ab));
  };
  std::vector<char> done(mesh.nodes.size(), 0);
  for (const MeshElement& e : mesh.elements) {
    const Vec3 centroid = element_centroid(mesh, e);
    for (int v : e.nodes) {
      if (done[v]) continue;
      done[v] = 1;
      const Vec3 x = mesh.nodes[v].position;
      double shift = 0;
      for (const ContactOutline& o : outlines[mesh.nodes[v].face])
        if (distance_to_segment(x, o.a, o.b) < kGapShift * o.gap) shift = std::max(shift, kGapShift * o.gap);
      const double to_centroid = length(centroid - x);
      if (shift > 0 && to_centroid > 0) points[v] = x + std::min(0.5, shift / to_centroid) * (centroid - x);
    }
  }
  return points;
}

double element_form_factor(Vec3 x, Vec3 n, const DiscontinuityMesh& mesh, const Polyhedra& polyhedra,
                           int element, const Visibility& visibility, int visibility_samples) {
  RowBuilder rb(x, n, mesh, polyhedra, visibility, visibility_samples, 0.0);
  double out = 0;
  auto sink = [&](int, double fv) { out = fv; };
  rb.add(element, sink);
  rb.flush(sink);
  return out;
}

std::vector<Rgb> node_reflectance(const DiscontinuityMesh& mesh, const std::vector<Rgb>& element_reflectance) {
  std::vector<Rgb> sum(mesh.nodes.size());
  std::vector<double> area(mesh.nodes.size(), 0.0);
  for (size_t e = 0; e < mesh.elements.size(); ++e)
    for (int v : mesh.elements[e].nodes) {
      sum[v] += mesh.elements[e].area * element_reflectance[e];
      area[v] += mesh.elements[e].area;
    }
  for (size_t v = 0; v < sum.size(); ++v)
    if (area[v] > 0) sum[v] = (1.0 / area[v]) * sum[v];
  return sum;
}

RadiositySolution solve_radiosity(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                  const DiscontinuityMesh& mesh,
                                  const std::function<Rgb(int face, Vec3 p, Vec3 n)>& direct,
                                  const Visibility& visibility, const RadiosityParams& params,
                                  const std::vector<Rgb>& element_reflectance) {
  RadiositySolution sol;
  RadiosityStats& st = sol.stats;
  const size_t N = mesh.nodes.size(), M = mesh.elements.size();
  st.nodes = N;
  st.elements = M;
  const std::vector<Vec3> points = node_evaluation_points(mesh);
  auto normal = [&](size_t v) { return polyhedra.faces[mesh.nodes[v].face].normal; };
  const bool per_element = !element_reflectance.empty();
  const std::vector<Rgb> node_rho = per_element ? node_reflectance(mesh, element_reflectance) : std::vector<Rgb>{};
  auto rho = [&](size_t v) { return per_element ? node_rho[v] : materials[mesh.nodes[v].face].reflectance; };
  // An element's mean reflectance (a texture integrated over it), else its face's.
  auto element_rho = [&](size_t e) {
    return per_element ? element_reflectance[e] : materials[mesh.elements[e].face].reflectance;
  };

  // Direct light at every node, exact.
  auto t0 = std::chrono::steady_clock::now();
  sol.direct.assign(N, Rgb{});
  tbb::parallel_for(size_t(0), N, [&](size_t v) { sol.direct[v] = direct(mesh.nodes[v].face, points[v], normal(v)); });
  st.seconds_direct = seconds_since(t0);

  // The gather matrix, one compressed row per node and per element centroid.
  t0 = std::chrono::steady_clock::now();
  // Rows 0..N−1 gather at the nodes, rows N..N+M−1 at the elements' centroids (the bubble
  // term of the indirect light's interpolant, radiosity_solver.hpp).
  const std::vector<Vec3> centroids = element_centroids(mesh);
  const std::vector<Vec3> gather_points = indirect_evaluation_points(polyhedra, mesh);
  std::vector<std::vector<std::pair<int, float>>> rows(N + M);
  std::atomic<long long> rays{0}, examined{0};
  if (params.bounces != 0)
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N + M, 16), [&](const tbb::blocked_range<size_t>& r) {
      long long local_rays = 0, local_examined = 0;
      for (size_t v = r.begin(); v < r.end(); ++v) {
        const int face = v < N ? mesh.nodes[v].face : mesh.elements[v - N].face;
        RowBuilder rb(v < N ? gather_points[v] : centroids[v - N], polyhedra.faces[face].normal, mesh, polyhedra,
                      visibility, params.visibility_samples, params.far_form_factor);
        rb.build(face, [&](int e, double fv) { rows[v].push_back({e, float(fv)}); });
        local_rays += rb.rays;
        local_examined += rb.examined;
      }
      rays += local_rays;
      examined += local_examined;
      if (params.progress) params.progress((long long)std::min(r.end(), N) - (long long)std::min(r.begin(), N));
    });
  st.shadow_rays = rays;
  st.pairs_examined = examined;
  for (const auto& row : rows) st.pairs_kept += (long long)row.size();
  st.matrix_bytes = size_t(st.pairs_kept) * sizeof(std::pair<int, float>);
  st.seconds_form_factors = seconds_since(t0);

  // Jacobi sweeps on the reflected exitance R = ρ (E_d + Σ F V R̄). An element's mean R̄
  // takes the direct light's exact mean over the element (element_direct_means) and the
  // indirect light's mean from its nodes and its centroid (RadiositySolution::indirect_mean).
  t0 = std::chrono::steady_clock::now();
  const std::vector<Rgb> direct_mean = element_direct_means(polyhedra, mesh, direct, params.direct_quadrature, sol.direct);
  std::vector<Rgb> R(N), element_mean(M);
  for (size_t v = 0; v < N; ++v) R[v] = rho(v) * sol.direct[v];
  sol.indirect.assign(N, Rgb{});
  sol.centroid_indirect.assign(M, Rgb{});
  const int max_sweeps = params.bounces < 0 ? params.max_iterations : params.bounces;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    for (size_t e = 0; e < M; ++e)
      element_mean[e] = element_rho(e) * (direct_mean[e] + sol.indirect_mean(mesh.elements[e], e));
    std::vector<Rgb> next(N);
    tbb::parallel_for(size_t(0), N + M, [&](size_t v) {
      Rgb gathered;
      for (const auto& [e, f] : rows[v]) gathered += double(f) * element_mean[e];
      if (v >= N) {
        sol.centroid_indirect[v - N] = gathered;
        return;
      }
      sol.indirect[v] = gathered;
      next[v] = rho(v) * (sol.direct[v] + gathered);
    });
    double change = 0, scale = 0;
    for (size_t v = 0; v < N; ++v) {
      change = std::max(change, max_channel(Rgb{next[v].r - R[v].r, next[v].g - R[v].g, next[v].b - R[v].b}));
      scale = std::max(scale, max_channel(next[v]));
    }
    R.swap(next);
    st.iterations = sweep + 1;
    st.residual = scale > 0 ? change / scale : 0;
    if (params.bounces < 0 && st.residual <= params.tolerance) break;
  }
  st.seconds_solve = seconds_since(t0);

  sol.radiosity.resize(N);
  for (size_t v = 0; v < N; ++v)
    sol.radiosity[v] = std::numbers::pi * materials[mesh.nodes[v].face].emission + R[v];
  finish_element_means(materials, mesh, direct_mean, element_reflectance, sol);
  return sol;
}

void finish_element_means(const std::vector<SurfaceMaterial>& materials, const DiscontinuityMesh& mesh,
                          const std::vector<Rgb>& direct_mean, const std::vector<Rgb>& element_reflectance,
                          RadiositySolution& sol) {
  // Power balance over the elements' means: the direct light's by quadrature, the indirect
  // light's of the nodes (the linear interpolant's).
  RadiosityStats& st = sol.stats;
  sol.element_exitance.assign(mesh.elements.size(), Rgb{});
  for (size_t k = 0; k < mesh.elements.size(); ++k) {
    const MeshElement& e = mesh.elements[k];
    const SurfaceMaterial& m = materials[e.face];
    const Rgb rho_e = element_reflectance.empty() ? m.reflectance : element_reflectance[k];
    const Rgb total = direct_mean[k] + sol.indirect_mean(e, k);
    const Rgb refl = rho_e * total;
    sol.element_exitance[k] = refl;
    st.emitted_power += (std::numbers::pi * e.area) * m.emission;
    st.absorbed_power += e.area * (Rgb{1 - rho_e.r, 1 - rho_e.g, 1 - rho_e.b} * total);
    st.reflected_power += e.area * refl;
  }
}

std::vector<Rgb> gather_indirect(const Polyhedra& polyhedra, const std::vector<SurfaceMaterial>& materials,
                                 const DiscontinuityMesh& source, const RadiositySolution& solution,
                                 const DiscontinuityMesh& target, const Visibility& visibility,
                                 const RadiosityParams& params) {
  std::vector<Rgb> element_mean(source.elements.size());
  if (solution.element_exitance.size() == source.elements.size()) element_mean = solution.element_exitance;
  else for (size_t e = 0; e < source.elements.size(); ++e) {
    const auto& nd = source.elements[e].nodes;
    const Rgb emitted = std::numbers::pi * materials[source.elements[e].face].emission;
    Rgb sum;
    for (int v : nd) sum += solution.radiosity[v];
    element_mean[e] = (1.0 / 3) * sum + (-1.0) * emitted;  // reflected exitance only
  }
  const std::vector<Vec3> points = indirect_evaluation_points(polyhedra, target);
  std::vector<Rgb> out(target.nodes.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, target.nodes.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      RowBuilder rb(points[v], polyhedra.faces[target.nodes[v].face].normal, source, polyhedra, visibility,
                    params.visibility_samples, params.far_form_factor);
      Rgb gathered;
      rb.build(target.nodes[v].face, [&](int e, double fv) { gathered += fv * element_mean[e]; });
      out[v] = gathered;
    }
    if (params.progress) params.progress((long long)(r.end() - r.begin()));
  });
  return out;
}

}  // namespace penumbra
