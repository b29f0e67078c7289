#include "penumbra/radiosity/link_refinement.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

#include "penumbra/radiosity/lambert.hpp"

namespace penumbra {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double angle_between(Vec3 a, Vec3 b) { return std::acos(std::clamp(dot(a, b), -1.0, 1.0)); }

// The largest and smallest cosine between a normal and directions that lie within
// `spread` of a direction at angle θ from it (clamped to [0, 1]).
double cos_max(double theta, double spread) {
  const double t = theta - spread;
  return t <= 0 ? 1.0 : t >= std::numbers::pi / 2 ? 0.0 : std::cos(t);
}
double cos_min(double theta, double spread) {
  const double t = theta + spread;
  return t >= std::numbers::pi / 2 ? 0.0 : std::cos(t);
}

struct Triangle {
  Vec3 a, b, c;
};

Triangle triangle(const DiscontinuityMesh& mesh, int e) {
  const auto& nd = mesh.elements[e].nodes;
  return {mesh.nodes[nd[0]].position, mesh.nodes[nd[1]].position, mesh.nodes[nd[2]].position};
}

// Lambert's closed form from x (normal n) to a leaf's triangle, one-sided: zero unless x is
// in front of the triangle.
double leaf_form_factor(const Hierarchy& h, const DiscontinuityMesh& mesh, Vec3 x, Vec3 n, int leaf) {
  const HierarchyNode& s = h.nodes[leaf];
  const Triangle t = triangle(mesh, s.element);
  if (dot(s.axis, x - t.a) <= 0) return 0;
  const double f = form_factor(x, n, t.a, t.b, t.c);
  return f > 0 ? f : 0;
}

double kernel_weight(Vec3 x, Vec3 n, Vec3 y, Vec3 ny) {
  const Vec3 d = y - x;
  const double r2 = dot(d, d);
  const double c = std::max(dot(n, d), 0.0) * std::max(-dot(ny, d), 0.0);
  return r2 > 0 ? c / (r2 * r2) : 0;
}

// A point of the surface below node n with its normal: the k-th of `count` area-stratified
// samples (a leaf by the area prefix, then a point of its triangle from a second,
// Kronecker-sequence coordinate pair).
struct SurfaceSample {
  Vec3 p, n;
  int leaf = -1;  ///< the hierarchy leaf it lies on
};

SurfaceSample area_sample(const Hierarchy& h, const Polyhedra& polyhedra, const DiscontinuityMesh& mesh, int node,
                          int k, int count) {
  const HierarchyNode& nd = h.nodes[node];
  const double lo = h.area_prefix[nd.begin], hi = h.area_prefix[nd.end];
  const double u = lo + (k + 0.5) / count * (hi - lo);
  auto it = std::upper_bound(h.area_prefix.begin() + nd.begin + 1, h.area_prefix.begin() + nd.end + 1, u);
  const int slot = std::min(int(it - h.area_prefix.begin()) - 1, nd.end - 1);
  const int e = h.order[slot];
  double b1 = std::fmod(0.5 + 0.7548776662466927 * (k + 1) + 0.1 * node, 1.0);
  double b2 = std::fmod(0.5 + 0.5698402909980532 * (k + 1) + 0.3 * node, 1.0);
  if (b1 + b2 > 1) { b1 = 1 - b1; b2 = 1 - b2; }
  const Triangle t = triangle(mesh, e);
  return {(1 - b1 - b2) * t.a + b1 * t.b + b2 * t.c, polyhedra.faces[mesh.elements[e].face].normal,
          h.leaf_of_element[e]};
}

// Stratified points of a triangle: centroids of its 4^level midpoint subdivisions.
void stratified_points(Vec3 a, Vec3 b, Vec3 c, int level, std::vector<Vec3>& out) {
  if (level == 0) {
    out.push_back((1.0 / 3) * (a + b + c));
    return;
  }
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  stratified_points(a, ab, ca, level - 1, out);
  stratified_points(ab, b, bc, level - 1, out);
  stratified_points(ca, bc, c, level - 1, out);
  stratified_points(ab, bc, ca, level - 1, out);
}

struct Visibility01 {
  double fraction = 1;
  bool partial = false;
  int rays = 0;
};

// The fraction of the transport F·R̄(s) that arrives: over shadow rays from points of r to
// points y of s, Σ K·R(y)·v / Σ K·R(y), K the point kernel, v 1 for a ray that arrives,
// R(y) the exitance of the leaf y lies on (the plain kernel-weighted fraction when s sends
// nothing yet). Weighting by R(y) matters for a group: R̄(s) already averages in its dark
// parts (the floor under a box), which must not count again as blocked rays (that loses
// f·(1 − f) of the light of a group a fraction f of which is hidden). Rays go from r's centroid when r is a leaf (where its gather is evaluated) or when
// `spread_origins` is false, else from 4 area samples; to s's stratified points when s is
// a leaf, else to 4 area samples.
Visibility01 link_visibility(const Hierarchy& h, const Polyhedra& polyhedra, const DiscontinuityMesh& mesh,
                             const Visibility& visibility, const std::vector<double>& exitance, int r, int s,
                             int samples, bool spread_origins) {
  const HierarchyNode &R = h.nodes[r], &S = h.nodes[s];
  const double offset = 1e-6 * polyhedra.diagonal(), lift = 1e-5 * polyhedra.diagonal();
  SurfaceSample origins[4];
  int origin_count = 0;
  if (R.leaf() || !spread_origins) {
    origins[origin_count++] = {R.centroid, R.axis};
  } else {
    for (int k = 0; k < 4; ++k) origins[origin_count++] = area_sample(h, polyhedra, mesh, r, k, 4);
  }
  std::vector<Vec3> pts;
  std::vector<Vec3> normals;
  std::vector<double> weight_r;  // R(y) / R̄(s)
  if (S.leaf()) {
    const Triangle t = triangle(mesh, S.element);
    stratified_points(t.a, t.b, t.c, samples >= 16 ? 2 : samples >= 4 ? 1 : 0, pts);
    normals.assign(pts.size(), S.axis);
    weight_r.assign(pts.size(), 1.0);
  } else {
    const double mean = exitance[s];
    for (int k = 0; k < 4; ++k) {
      const SurfaceSample q = area_sample(h, polyhedra, mesh, s, k, 4);
      pts.push_back(q.p);
      normals.push_back(q.n);
      weight_r.push_back(mean > 0 ? exitance[q.leaf] / mean : 1.0);
    }
  }
  Visibility01 out;
  double seen = 0, total = 0, plain_seen = 0, plain_total = 0;
  int hits = 0, misses = 0;
  Vec3 targets[16];
  float arrive[16];
  for (int o = 0; o < origin_count; ++o) {
    const int count = int(pts.size());
    double w[16];
    for (int i = 0; i < count; ++i) {
      w[i] = kernel_weight(origins[o].p, origins[o].n, pts[i], normals[i]);
      targets[i] = pts[i] + lift * normals[i];
    }
    visibility.visible(origins[o].p + offset * origins[o].n, targets, count, arrive);
    out.rays += count;
    for (int i = 0; i < count; ++i) {
      if (w[i] <= 0) continue;
      total += w[i] * weight_r[i];
      plain_total += w[i];
      if (arrive[i] > 0.5f) plain_seen += w[i];
      if (arrive[i] > 0.5f) {
        seen += w[i] * weight_r[i];
        ++hits;
      } else {
        ++misses;
      }
    }
  }
  out.fraction = total > 0 ? seen / total : plain_total > 0 ? plain_seen / plain_total : 1.0;
  out.partial = hits > 0 && misses > 0;
  return out;
}

struct Refiner {
  const Hierarchy& h;
  const Polyhedra& polyhedra;
  const DiscontinuityMesh& mesh;
  const std::vector<double>& exitance;
  const Visibility& visibility;
  double tau;
  int samples;
  struct Found {
    int receiver;
    Link link;
  };
  tbb::enumerable_thread_specific<std::vector<Found>> found;
  std::atomic<long long> examined{0}, rays{0};

  void split(int r, int s) {
    const HierarchyNode &R = h.nodes[r], &S = h.nodes[s];
    const bool split_receiver = !R.leaf() && (S.leaf() || R.radius >= S.radius);
    const int size = (R.end - R.begin) + (S.end - S.begin);
    if (split_receiver) {
      if (size > 256)
        tbb::parallel_invoke([&] { refine(R.children[0], s); }, [&] { refine(R.children[1], s); });
      else {
        refine(R.children[0], s);
        refine(R.children[1], s);
      }
    } else {
      if (size > 256)
        tbb::parallel_invoke([&] { refine(r, S.children[0]); }, [&] { refine(r, S.children[1]); });
      else {
        refine(r, S.children[0]);
        refine(r, S.children[1]);
      }
    }
  }

  void refine(int r, int s) {
    ++examined;
    const LinkEstimate est = estimate_link(h, mesh, r, s);
    if (!est.exchanges) return;
    const HierarchyNode &R = h.nodes[r], &S = h.nodes[s];
    const bool can_split = !R.leaf() || !S.leaf();
    const double source = exitance[s];
    if (can_split) {
      if (!std::isfinite(est.kernel_max)) return split(r, s);
      // Straddling a horizon with nothing seen from the centroid: linked, it would be dropped
      // (below), losing what the rest of r sees of s — split while that could exceed τ (the
      // kernel's bound over the pair; splitting every such pair goes down to the leaves
      // along every face's horizon line, quadratic in the elements).
      if (est.straddles_horizon && !(est.form_factor > 0) && R.area * S.area * source * est.kernel_max > tau)
        return split(r, s);
      const double err = R.area * S.area * source * (est.kernel_max - est.kernel_min);
      if (err > tau) return split(r, s);
    }
    if (R.leaf() && S.leaf() && est.straddles_horizon && !(est.form_factor > 0)) {
      found.local().push_back({r, {s, 0.0f, 1.0f}});  // for the final gather only (visibility unknown: 1)
      return;
    }
    Visibility01 v;
    if (samples > 0) {
      // A link that carries no more than τ/10 cannot be wrong by more than that whatever
      // its visibility: rays from the receiver's centroid only (one packet) for it, from
      // points spread over the receiver otherwise.
      const double power = R.area * source * est.form_factor;
      v = link_visibility(h, polyhedra, mesh, visibility, exitance, r, s, samples, power > 0.1 * tau);
      rays += v.rays;
      if (can_split && v.partial && power > tau) return split(r, s);
    }
    if (!(est.form_factor > 0) || !(v.fraction > 0)) return;
    found.local().push_back({r, {s, float(est.form_factor * v.fraction), float(v.fraction)}});
  }
};

}  // namespace

LinkEstimate estimate_link(const Hierarchy& h, const DiscontinuityMesh& mesh, int receiver, int source) {
  const HierarchyNode &R = h.nodes[receiver], &S = h.nodes[source];
  LinkEstimate est;
  if (R.face >= 0 && R.face == S.face) return est;  // a plane does not see itself
  const Vec3 d = S.centroid - R.centroid;
  const double dist = length(d), rho = R.radius + S.radius;
  if (R.leaf() && S.leaf()) {
    est.form_factor = leaf_form_factor(h, mesh, R.centroid, R.axis, source);
    est.kernel_max = kInf;
    est.exchanges = est.form_factor > 0;
    if (!est.exchanges) {
      // The centroid sees nothing of s, but a corner of r may (r straddles s's plane or s
      // straddles r's horizon): a link of zero transport, for the final gather at r's nodes.
      const Triangle tr = triangle(mesh, R.element), ts = triangle(mesh, S.element);
      bool r_front = false, s_above = false;
      for (Vec3 x : {tr.a, tr.b, tr.c}) r_front |= dot(S.axis, x - ts.a) > 0;
      for (Vec3 y : {ts.a, ts.b, ts.c}) s_above |= dot(R.axis, y - tr.a) > 0;
      est.exchanges = r_front && s_above;
      est.straddles_horizon = est.exchanges;
    }
    return est;
  }
  if (dist <= rho) {  // overlapping bounds: nothing known but that the pair must be split
    est.exchanges = true;
    est.kernel_max = kInf;
    return est;
  }
  const Vec3 dir = d / dist;
  const double beta = std::asin(std::min(1.0, rho / dist));
  const double theta_r = angle_between(R.axis, dir), theta_s = angle_between(S.axis, -dir);
  const double cr_max = cos_max(theta_r, beta + R.cone), cs_max = cos_max(theta_s, beta + S.cone);
  if (cr_max <= 0 || cs_max <= 0) return est;  // facing away over the whole pair
  est.exchanges = true;
  const double cr_min = cos_min(theta_r, beta + R.cone), cs_min = cos_min(theta_s, beta + S.cone);
  est.straddles_horizon = cr_min <= 0 || cs_min <= 0;
  est.kernel_max = cr_max * cs_max / (std::numbers::pi * (dist - rho) * (dist - rho));
  est.kernel_min = cr_min * cs_min / (std::numbers::pi * (dist + rho) * (dist + rho));
  if (S.leaf() && R.face >= 0)
    est.form_factor = leaf_form_factor(h, mesh, R.centroid, R.axis, source);
  else
    est.form_factor = S.area * std::max(0.0, dot(R.axis, dir)) * std::max(0.0, -dot(S.axis, dir)) /
                      (std::numbers::pi * dist * dist);
  return est;
}

double point_form_factor(const Hierarchy& h, const DiscontinuityMesh& mesh, Vec3 x, Vec3 n, int source) {
  const HierarchyNode& S = h.nodes[source];
  if (S.leaf()) return leaf_form_factor(h, mesh, x, n, source);
  const Vec3 d = S.centroid - x;
  const double r2 = dot(d, d);
  if (!(r2 > 0)) return 0;
  const Vec3 dir = d / std::sqrt(r2);
  return S.area * std::max(0.0, dot(n, dir)) * std::max(0.0, -dot(S.axis, dir)) / (std::numbers::pi * r2);
}

Links refine_links(const Hierarchy& h, const Polyhedra& polyhedra, const DiscontinuityMesh& mesh,
                   const std::vector<double>& source_exitance, const Visibility& visibility, double tolerance,
                   int visibility_samples) {
  Links out;
  out.by_receiver.assign(h.nodes.size(), {});
  if (h.root < 0) return out;
  double total = 0;
  for (int e : h.order) total += mesh.elements[e].area * source_exitance[h.leaf_of_element[e]];
  Refiner refiner{h, polyhedra, mesh, source_exitance, visibility, tolerance * total, visibility_samples, {}};
  refiner.refine(h.root, h.root);
  for (auto& local : refiner.found)
    for (const auto& f : local) {
      out.by_receiver[f.receiver].push_back(f.link);
      ++out.stats.links;
      const bool leaves = h.nodes[f.receiver].leaf() && h.nodes[f.link.source].leaf();
      out.stats.leaf_links += leaves;
      out.stats.cluster_links += h.nodes[f.receiver].face < 0 || h.nodes[f.link.source].face < 0;
    }
  // Deterministic order within each receiver (threads append in any order).
  for (auto& links : out.by_receiver)
    std::sort(links.begin(), links.end(), [](const Link& a, const Link& b) { return a.source < b.source; });
  out.stats.pairs_examined = refiner.examined;
  out.stats.shadow_rays = refiner.rays;
  out.stats.tolerance = tolerance * total;
  return out;
}

}  // namespace penumbra
