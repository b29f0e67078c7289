#include "penumbra/viewer/uniform_mesh.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace penumbra {
namespace {

// Vertices of one face: its welded corners and the grid points on its triangles' edges are
// looked up so that triangles sharing an edge share the points on it. An edge's points are
// always computed from its lower welded id to its higher one, so both triangles get the
// same bits whatever their winding.
class FaceVertices {
 public:
  FaceVertices(const Polyhedra& poly, uint32_t face, int n, UniformMesh& out)
      : poly_(poly), face_(face), n_(n), out_(out) {}

  uint32_t corner(int v) {
    auto [it, fresh] = corners_.try_emplace(v, 0);
    if (fresh) it->second = add(poly_.vertices[v]);
    return it->second;
  }

  // Point t of n along the edge from welded vertex a to b (0 < t < n).
  uint32_t on_edge(int a, int b, int t) {
    if (a > b) { std::swap(a, b); t = n_ - t; }
    auto [it, fresh] = edges_.try_emplace({a, b});
    if (fresh) it->second.assign(size_t(n_ + 1), UINT32_MAX);
    uint32_t& id = it->second[size_t(t)];
    if (id == UINT32_MAX) {
      const Vec3 pa = poly_.vertices[a], pb = poly_.vertices[b];
      id = add(pa + (double(t) / n_) * (pb - pa));
    }
    return id;
  }

  uint32_t add(Vec3 p) {
    out_.positions.push_back(p);
    out_.vertex_face.push_back(face_);
    if (out_.positions.size() >= UINT32_MAX) throw std::runtime_error("lit mesh: more than 2^32 vertices");
    return uint32_t(out_.positions.size() - 1);
  }

 private:
  const Polyhedra& poly_;
  uint32_t face_;
  int n_;
  UniformMesh& out_;
  std::unordered_map<int, uint32_t> corners_;
  std::map<std::pair<int, int>, std::vector<uint32_t>> edges_;
};

// The grid point (i, j) of triangle (a, b, c) at resolution n: barycentric
// ((n − i − j) a + i b + j c) / n. Corners and edge points go through the shared tables.
uint32_t grid_vertex(FaceVertices& fv, const Polyhedra& poly, const std::array<int, 3>& t, int n, int i, int j) {
  const int k = n - i - j;
  if (i == 0 && j == 0) return fv.corner(t[0]);
  if (i == n) return fv.corner(t[1]);
  if (j == n) return fv.corner(t[2]);
  if (j == 0) return fv.on_edge(t[0], t[1], i);
  if (i == 0) return fv.on_edge(t[0], t[2], j);
  if (k == 0) return fv.on_edge(t[1], t[2], j);
  const Vec3 a = poly.vertices[t[0]], b = poly.vertices[t[1]], c = poly.vertices[t[2]];
  return fv.add((double(k) * a + double(i) * b + double(j) * c) / double(n));
}

}  // namespace

UniformMesh refine_uniformly(const Polyhedra& poly, double max_edge, int max_level) {
  if (!(max_edge > 0)) throw std::invalid_argument("refine_uniformly: max_edge must be positive");
  UniformMesh out;
  const size_t nf = poly.faces.size();
  out.face_first_vertex.reserve(nf + 1);
  out.face_first_triangle.reserve(nf + 1);
  out.face_level.reserve(nf);
  for (size_t f = 0; f < nf; ++f) {
    const Face& face = poly.faces[f];
    double longest = 0;
    for (const auto& t : face.triangles)
      for (int e = 0; e < 3; ++e)
        longest = std::max(longest, length(poly.vertices[t[(e + 1) % 3]] - poly.vertices[t[e]]));
    // The smallest level whose edges (longest / 2^level) are shorter than the target.
    int level = 0;
    while (level < max_level && longest / double(1 << level) >= max_edge) ++level;
    if (longest / double(1 << level) >= max_edge) ++out.capped_faces;
    const int n = 1 << level;

    out.face_first_vertex.push_back(uint32_t(out.positions.size()));
    out.face_first_triangle.push_back(uint32_t(out.triangles.size()));
    out.face_level.push_back(level);
    FaceVertices fv(poly, uint32_t(f), n, out);
    std::vector<uint32_t> row0, row1;   // grid rows j and j + 1 of one triangle
    for (const auto& t : face.triangles) {
      auto row = [&](int j, std::vector<uint32_t>& r) {
        r.resize(size_t(n - j + 1));
        for (int i = 0; i <= n - j; ++i) r[size_t(i)] = grid_vertex(fv, poly, t, n, i, j);
      };
      row(0, row0);
      for (int j = 0; j < n; ++j) {
        row(j + 1, row1);
        // Cell (i, j): (i,j) (i+1,j) (i,j+1) and, below the hypotenuse, (i+1,j) (i+1,j+1)
        // (i,j+1); both keep the winding of (a, b, c).
        for (int i = 0; i < n - j; ++i) {
          out.triangles.push_back({row0[size_t(i)], row0[size_t(i + 1)], row1[size_t(i)]});
          if (i + 1 < n - j) out.triangles.push_back({row0[size_t(i + 1)], row1[size_t(i + 1)], row1[size_t(i)]});
        }
        std::swap(row0, row1);
      }
    }
  }
  out.face_first_vertex.push_back(uint32_t(out.positions.size()));
  out.face_first_triangle.push_back(uint32_t(out.triangles.size()));
  return out;
}

std::vector<std::array<uint32_t, 2>> element_edges(const UniformMesh& mesh) {
  std::vector<std::array<uint32_t, 2>> edges;
  edges.reserve(mesh.triangles.size() * 3 / 2 + 16);
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[e], b = t[(e + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace penumbra
