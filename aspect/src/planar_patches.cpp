#include "penumbra/aspect/planar_patches.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace penumbra {
namespace {

// A patch's running plane: Σ of (twice-)area-weighted normals and area-weighted centroids.
struct PatchPlane {
  Vec3 normal_sum, centroid_sum;
  double area = 0;
  Box3 bounds;
  void add(const std::array<Vec3, 3>& p) {
    const Vec3 c = cross(p[1] - p[0], p[2] - p[0]);
    const double a = 0.5 * length(c);
    normal_sum += c;
    centroid_sum += (a / 3.0) * (p[0] + p[1] + p[2]);
    area += a;
    for (const Vec3& q : p) bounds.extend(q);
  }
  Vec3 normal() const { return normalize(normal_sum); }
  double offset() const { return area > 0 ? dot(normal(), centroid_sum / area) : 0; }
};

double box_diagonal_with(Box3 b, const std::array<Vec3, 3>& p) {
  for (const Vec3& q : p) b.extend(q);
  return length(b.diagonal());
}

// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: a = V diag(w) Vᵀ.
void symmetric_eigen(double a[3][3], double w[3], double v[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j;
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::fabs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // a ← a·J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // a ← Jᵀ·a
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < 3; ++i) w[i] = a[i][i];
}

}  // namespace

std::vector<int> grow_planar_patches(const std::vector<Vec3>& vertices,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<bool>& alive, const TriangleNeighbours& neighbours,
                                     const std::vector<int>& strict_patch, double tolerance,
                                     double floor_distance) {
  const int n = int(triangles.size());
  auto corners = [&](int t) {
    return std::array<Vec3, 3>{vertices[triangles[t][0]], vertices[triangles[t][1]], vertices[triangles[t][2]]};
  };
  std::vector<int> patch(n, -1);
  int next_id = 0;
  std::vector<int> members, queue;
  for (int seed = 0; seed < n; ++seed) {
    if (!alive[seed] || patch[seed] >= 0) continue;
    const int id = next_id++;
    PatchPlane plane;
    plane.add(corners(seed));
    patch[seed] = id;
    members.assign(1, seed);
    queue.assign(1, seed);
    while (!queue.empty()) {
      const int t = queue.back();
      queue.pop_back();
      for (int u : neighbours[t]) {
        if (patch[u] >= 0 || !alive[u]) continue;
        const auto p = corners(u);
        const Vec3 nrm = plane.normal();
        const Vec3 nu = normalize(cross(p[1] - p[0], p[2] - p[0]));
        if (dot(nrm, nu) <= 0) continue;
        const double bound = std::max(tolerance * box_diagonal_with(plane.bounds, p), floor_distance);
        const double d = plane.offset();
        bool near = true;
        for (const Vec3& q : p) near = near && std::fabs(dot(nrm, q) - d) <= bound;
        if (!near) continue;
        plane.add(p);
        patch[u] = id;
        members.push_back(u);
        queue.push_back(u);
      }
    }
    // The plane moved as the patch grew: check every corner against the final one.
    const Vec3 nrm = plane.normal();
    const double d = plane.offset();
    const double bound = std::max(tolerance * length(plane.bounds.diagonal()), floor_distance);
    bool planar = true;
    for (int t : members)
      for (const Vec3& q : corners(t)) planar = planar && std::fabs(dot(nrm, q) - d) <= bound;
    if (planar || members.size() == 1) continue;
    std::unordered_map<int, int> split;  // strict component → new patch id
    for (int t : members) {
      auto [it, fresh] = split.emplace(strict_patch[t], 0);
      if (fresh) it->second = split.size() == 1 ? id : next_id++;
      patch[t] = it->second;
    }
  }
  return patch;
}

PlaneSnapStats snap_to_planes(std::vector<Vec3>& vertices, const std::vector<Plane>& planes,
                              const std::vector<std::vector<int>>& face_vertices,
                              const std::vector<double>& face_diagonal, const std::vector<bool>& snap) {
  PlaneSnapStats stats;
  std::vector<std::vector<int>> vertex_faces(vertices.size());
  std::vector<bool> moves(vertices.size(), false);
  for (size_t f = 0; f < face_vertices.size(); ++f)
    for (int v : face_vertices[f]) {
      if (vertex_faces[v].empty() || vertex_faces[v].back() != int(f)) vertex_faces[v].push_back(int(f));
      if (snap[f]) moves[v] = true;
    }
  for (size_t v = 0; v < vertices.size(); ++v) {
    if (!moves[v]) continue;
    auto& fs = vertex_faces[v];
    std::sort(fs.begin(), fs.end());
    fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
    // Minimise |δ|² subject to n_i·δ = r_i: δ = A⁺ b with A = Σ n nᵀ, b = Σ n r.
    double a[3][3] = {}, b[3] = {};
    double size = INFINITY;
    for (int f : fs) {
      const Vec3 nrm = planes[f].normal;
      const double r = planes[f].offset - dot(nrm, vertices[v]);
      for (int i = 0; i < 3; ++i) {
        b[i] += nrm[i] * r;
        for (int j = 0; j < 3; ++j) a[i][j] += nrm[i] * nrm[j];
      }
      size = std::min(size, face_diagonal[f]);
    }
    double w[3], e[3][3];
    symmetric_eigen(a, w, e);
    Vec3 delta;
    for (int k = 0; k < 3; ++k) {
      if (w[k] < 1e-4) continue;  // planes nearly parallel along this direction
      const Vec3 ek{e[0][k], e[1][k], e[2][k]};
      const double proj = ek.x * b[0] + ek.y * b[1] + ek.z * b[2];
      delta += (proj / w[k]) * ek;
    }
    const double moved = length(delta);
    if (moved == 0) continue;
    vertices[v] += delta;
    ++stats.moved_vertices;
    stats.largest_correction = std::max(stats.largest_correction, moved);
    if (size > 0) stats.largest_relative_correction = std::max(stats.largest_relative_correction, moved / size);
  }
  for (size_t f = 0; f < face_vertices.size(); ++f)
    for (int v : face_vertices[f])
      if (moves[v])
        stats.largest_residual =
            std::max(stats.largest_residual, std::fabs(dot(planes[f].normal, vertices[v]) - planes[f].offset));
  return stats;
}

}  // namespace penumbra
