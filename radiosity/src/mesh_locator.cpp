// MeshLocator: per face a uniform grid over the face's 2D bounding box; each cell lists the
// elements whose bounding boxes overlap it.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "penumbra/radiosity/discontinuity_mesh.hpp"

namespace penumbra {

namespace {
struct P2 {
  double x = 0, y = 0;
};
double cross2(P2 a, P2 b, P2 c) { return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y); }
double dist2(P2 a, P2 b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }
}  // namespace

struct MeshLocator::Impl {
  struct FaceGrid {
    FaceFrame frame;
    double x0 = 0, y0 = 0, cw = 1, ch = 1;
    int nx = 0, ny = 0;
    std::vector<std::vector<int>> cells;        // local element indices
    std::vector<int> elements;                  // global ids
    std::vector<std::array<P2, 3>> tri;
  };
  std::vector<FaceGrid> faces;
};

MeshLocator::~MeshLocator() = default;
MeshLocator::MeshLocator(MeshLocator&&) noexcept = default;

MeshLocator::MeshLocator(const Polyhedra& mesh, const DiscontinuityMesh& dmesh) : impl_(std::make_unique<Impl>()) {
  impl_->faces.resize(mesh.faces.size());
  tbb::parallel_for(size_t(0), mesh.faces.size(), [&](size_t f) {
    Impl::FaceGrid& g = impl_->faces[f];
    g.frame = FaceFrame::of(mesh, int(f));
    if (f >= dmesh.face_elements.size() || dmesh.face_elements[f].empty()) return;
    g.elements = dmesh.face_elements[f];
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int e : g.elements) {
      std::array<P2, 3> t;
      for (int i = 0; i < 3; ++i) {
        const auto q = g.frame.to2(dmesh.nodes[dmesh.elements[e].nodes[i]].position);
        t[i] = {q[0], q[1]};
        lo[0] = std::min(lo[0], q[0]); lo[1] = std::min(lo[1], q[1]);
        hi[0] = std::max(hi[0], q[0]); hi[1] = std::max(hi[1], q[1]);
      }
      g.tri.push_back(t);
    }
    const double w = std::max(hi[0] - lo[0], 1e-300), hgt = std::max(hi[1] - lo[1], 1e-300);
    const double cells = std::max(1.0, double(g.elements.size()) / 2);
    const double s = std::sqrt(w * hgt / cells);
    g.nx = std::clamp(int(std::ceil(w / s)), 1, 1024);
    g.ny = std::clamp(int(std::ceil(hgt / s)), 1, 1024);
    g.x0 = lo[0]; g.y0 = lo[1];
    g.cw = w / g.nx; g.ch = hgt / g.ny;
    g.cells.resize(size_t(g.nx) * g.ny);
    for (size_t k = 0; k < g.tri.size(); ++k) {
      const auto& t = g.tri[k];
      const double ax = std::min({t[0].x, t[1].x, t[2].x}), bx = std::max({t[0].x, t[1].x, t[2].x});
      const double ay = std::min({t[0].y, t[1].y, t[2].y}), by = std::max({t[0].y, t[1].y, t[2].y});
      const int i0 = std::clamp(int((ax - g.x0) / g.cw), 0, g.nx - 1), i1 = std::clamp(int((bx - g.x0) / g.cw), 0, g.nx - 1);
      const int j0 = std::clamp(int((ay - g.y0) / g.ch), 0, g.ny - 1), j1 = std::clamp(int((by - g.y0) / g.ch), 0, g.ny - 1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) g.cells[size_t(j) * g.nx + i].push_back(int(k));
    }
  });
}

namespace {
// Barycentrics of q in t (2D).
std::array<double, 3> bary(const std::array<P2, 3>& t, P2 q) {
  const double d = cross2(t[0], t[1], t[2]);
  const double b0 = cross2(q, t[1], t[2]) / d, b1 = cross2(t[0], q, t[2]) / d;
  return {b0, b1, 1 - b0 - b1};
}
// The point of t closest to q, as barycentrics.
std::array<double, 3> closest(const std::array<P2, 3>& t, P2 q, double& d2) {
  auto b = bary(t, q);
  if (b[0] >= 0 && b[1] >= 0 && b[2] >= 0) { d2 = 0; return b; }
  d2 = INFINITY;
  std::array<double, 3> best{1, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const P2 a = t[i], c = t[(i + 1) % 3];
    const double l2 = dist2(a, c);
    const double s = l2 > 0 ? std::clamp(((q.x - a.x) * (c.x - a.x) + (q.y - a.y) * (c.y - a.y)) / l2, 0.0, 1.0) : 0.0;
    const double dd = dist2(q, {a.x + s * (c.x - a.x), a.y + s * (c.y - a.y)});
    if (dd < d2) {
      d2 = dd;
      best = {0, 0, 0};
      best[i] = 1 - s;
      best[(i + 1) % 3] = s;
    }
  }
  return best;
}
}  // namespace

int MeshLocator::locate(int face, Vec3 p, std::array<double, 3>& barycentric) const {
  if (face < 0 || face >= int(impl_->faces.size())) return -1;
  const Impl::FaceGrid& g = impl_->faces[face];
  if (g.elements.empty()) return -1;
  const auto q2 = g.frame.to2(p);
  const P2 q{q2[0], q2[1]};
  const int i = std::clamp(int(std::floor((q.x - g.x0) / g.cw)), 0, g.nx - 1);
  const int j = std::clamp(int(std::floor((q.y - g.y0) / g.ch)), 0, g.ny - 1);
  int best = -1;
  double best_min = -INFINITY;
  std::array<double, 3> best_b{};
  for (int k : g.cells[size_t(j) * g.nx + i]) {
    const auto b = bary(g.tri[k], q);
    const double mn = std::min({b[0], b[1], b[2]});
    if (mn > best_min) { best_min = mn; best = k; best_b = b; }
    if (mn >= 0) break;
  }
  if (best < 0 || best_min < -1e-9) {
    // A rounding outside (or in a dropped sliver): the nearest element, clamped.
    double best_d = INFINITY;
    for (size_t k = 0; k < g.tri.size(); ++k) {
      double d2;
      const auto b = closest(g.tri[k], q, d2);
      if (d2 < best_d) { best_d = d2; best = int(k); best_b = b; }
    }
  } else if (best_min < 0) {
    for (double& b : best_b) b = std::max(b, 0.0);
    const double s = best_b[0] + best_b[1] + best_b[2];
    for (double& b : best_b) b /= s;
  }
  barycentric = best_b;
  return g.elements[best];
}

}  // namespace penumbra
