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

UniformMesh refine_uniformly(const Polyhedra& poly, double max_edge, int max_level, std::vector<TriangleGrid>* grids) {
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
      TriangleGrid* grid = nullptr;
      if (grids) {
        grid = &grids->emplace_back();
        grid->face = uint32_t(f);
        grid->n = n;
        grid->ids.reserve(TriangleGrid::row_start(n, n + 1));
      }
      auto row = [&](int j, std::vector<uint32_t>& r) {
        r.resize(size_t(n - j + 1));
        for (int i = 0; i <= n - j; ++i) r[size_t(i)] = grid_vertex(fv, poly, t, n, i, j);
        if (grid) grid->ids.insert(grid->ids.end(), r.begin(), r.end());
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

namespace {

// A node of one input triangle's quadtree: corners in grid coordinates, in the winding of
// the input triangle, and its edge length in grid steps (a power of two).
struct GridPoint {
  int i = 0, j = 0;
};
GridPoint mid(GridPoint a, GridPoint b) { return {(a.i + b.i) / 2, (a.j + b.j) / 2}; }
long long cross2(GridPoint o, GridPoint a, GridPoint b) {
  return (long long)(a.i - o.i) * (b.j - o.j) - (long long)(a.j - o.j) * (b.i - o.i);
}

struct Node {
  uint32_t grid = 0;
  std::array<GridPoint, 3> c;
  int size = 1;
  // Midpoint subdivision: three corner children and the middle one, all in the parent's
  // winding.
  std::array<Node, 4> children() const {
    const GridPoint ab = mid(c[0], c[1]), bc = mid(c[1], c[2]), ca = mid(c[2], c[0]);
    const int h = size / 2;
    return {Node{grid, {c[0], ab, ca}, h}, Node{grid, {ab, c[1], bc}, h}, Node{grid, {ca, bc, c[2]}, h},
            Node{grid, {ab, bc, ca}, h}};
  }
};

// Whether the node may stand for every fine grid vertex it covers (its closure).
bool linear_over(const Node& nd, const TriangleGrid& g, const LinearEnough& ok) {
  const GridPoint a = nd.c[0], b = nd.c[1], c = nd.c[2];
  const long long area = cross2(a, b, c);   // > 0: grid triangles keep the input's winding
  const uint32_t ia = g.at(a.i, a.j), ib = g.at(b.i, b.j), ic = g.at(c.i, c.j);
  const int i0 = std::min({a.i, b.i, c.i}), i1 = std::max({a.i, b.i, c.i});
  const int j0 = std::min({a.j, b.j, c.j}), j1 = std::max({a.j, b.j, c.j});
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const GridPoint p{i, j};
      const long long wa = cross2(b, c, p), wb = cross2(c, a, p), wc = cross2(a, b, p);
      if (wa < 0 || wb < 0 || wc < 0) continue;
      if (wa == area || wb == area || wc == area) continue;   // a corner stands for itself
      if (!ok(g.at(i, j), ia, ib, ic, double(wa) / double(area), double(wb) / double(area),
              double(wc) / double(area)))
        return false;
    }
  return true;
}

}  // namespace

UniformMesh coarsen_where_linear(const UniformMesh& fine, const std::vector<TriangleGrid>& grids,
                                 const LinearEnough& ok, std::vector<uint32_t>* kept) {
  const size_t nv = fine.positions.size();
  std::vector<char> used(nv, 0);
  auto id = [&](const Node& nd, GridPoint p) { return grids[nd.grid].at(p.i, p.j); };
  auto use_corners = [&](const Node& nd) {
    for (const GridPoint& p : nd.c) used[id(nd, p)] = 1;
  };

  // 1. Each input triangle's quadtree, split wherever its linear interpolation misses a
  // fine vertex it covers.
  std::vector<Node> leaves, stack;
  for (uint32_t g = 0; g < grids.size(); ++g) {
    const int n = grids[g].n;
    stack.push_back(Node{g, {GridPoint{0, 0}, GridPoint{n, 0}, GridPoint{0, n}}, n});
    while (!stack.empty()) {
      const Node nd = stack.back();
      stack.pop_back();
      if (nd.size == 1 || linear_over(nd, grids[g], ok)) {
        leaves.push_back(nd);
        use_corners(nd);
      } else {
        for (const Node& ch : nd.children()) stack.push_back(ch);
      }
    }
  }

  // 2. Balance, close, check — until every element passes:
  //  - balance: a leaf whose edge has a used vertex at a quarter point has a neighbour two
  //    or more levels finer there; it is split until no edge carries more than its midpoint
  //    (a vertex strictly inside a leaf's edge can only be a corner of the leaves across it);
  //  - closure: a leaf whose edges' midpoints are used by its neighbours is cut through them
  //    (one: two halves; two: a corner triangle and the rest in two; three: the four
  //    children), so every edge of the result is an edge on both of its sides;
  //  - check: a cut interpolates through the midpoints' own values, not the leaf's, so the
  //    pieces are checked against `ok` again, and a leaf with a failing piece is split.
  // Splitting only adds used vertices, and a leaf of one grid step always passes, so this
  // ends.
  std::vector<std::array<GridPoint, 3>> pieces;   // of every leaf, in leaf order
  std::vector<uint32_t> piece_grid;
  auto close = [&](const Node& nd, std::vector<std::array<GridPoint, 3>>& out) {
    const GridPoint* v = nd.c.data();
    GridPoint m[3];
    bool has[3] = {false, false, false};
    int hanging = 0;
    if (nd.size >= 2)
      for (int e = 0; e < 3; ++e) {
        m[e] = mid(v[e], v[(e + 1) % 3]);
        if (used[id(nd, m[e])]) { has[e] = true; ++hanging; }
      }
    if (hanging == 0) {
      out.push_back({v[0], v[1], v[2]});
    } else if (hanging == 3) {
      out.push_back({v[0], m[0], m[2]});
      out.push_back({m[0], v[1], m[1]});
      out.push_back({m[2], m[1], v[2]});
      out.push_back({m[0], m[1], m[2]});
    } else if (hanging == 1) {
      const int e = has[0] ? 0 : (has[1] ? 1 : 2);
      const GridPoint p = v[e], q = v[(e + 1) % 3], r = v[(e + 2) % 3];
      out.push_back({p, m[e], r});
      out.push_back({m[e], q, r});
    } else {
      // Two: the edge without a midpoint is (c[e], c[e+1]); the other two meet at c[e+2].
      const int e = !has[0] ? 0 : (!has[1] ? 1 : 2);
      const GridPoint p = v[e], q = v[(e + 1) % 3], r = v[(e + 2) % 3];
      const GridPoint mq = m[(e + 1) % 3], mr = m[(e + 2) % 3];   // on (q, r) and (r, p)
      out.push_back({mq, r, mr});   // the corner triangle at r
      // The quadrilateral p, q, mq, mr, cut along its shorter diagonal.
      const Vec3 P = fine.positions[id(nd, p)], Q = fine.positions[id(nd, q)];
      const Vec3 MQ = fine.positions[id(nd, mq)], MR = fine.positions[id(nd, mr)];
      if (length(MQ - P) <= length(MR - Q)) {
        out.push_back({p, q, mq});
        out.push_back({p, mq, mr});
      } else {
        out.push_back({p, q, mr});
        out.push_back({q, mq, mr});
      }
    }
  };
  for (;;) {
    for (bool changed = true; changed;) {
      changed = false;
      std::vector<Node> next;
      next.reserve(leaves.size());
      for (const Node& nd : leaves) {
        bool split = false;
        if (nd.size >= 4)
          for (int e = 0; e < 3 && !split; ++e) {
            const GridPoint p = nd.c[e], q = nd.c[(e + 1) % 3], m = mid(p, q);
            split = used[id(nd, mid(p, m))] || used[id(nd, mid(m, q))];
          }
        if (!split) {
          next.push_back(nd);
          continue;
        }
        changed = true;
        for (const Node& ch : nd.children()) {
          next.push_back(ch);
          use_corners(ch);
        }
      }
      leaves.swap(next);
    }
    pieces.clear();
    piece_grid.clear();
    std::vector<size_t> failed;
    std::vector<std::array<GridPoint, 3>> mine;
    for (size_t l = 0; l < leaves.size(); ++l) {
      const Node& nd = leaves[l];
      mine.clear();
      close(nd, mine);
      // (Every piece, whole leaves too: a leaf made by a split was never checked itself.)
      bool pass = true;
      for (const auto& t : mine) pass = pass && linear_over(Node{nd.grid, t, nd.size}, grids[nd.grid], ok);
      if (!pass && nd.size >= 2) {
        failed.push_back(l);
        continue;
      }
      for (const auto& t : mine) {
        pieces.push_back(t);
        piece_grid.push_back(nd.grid);
      }
    }
    if (failed.empty()) break;
    std::vector<Node> next;
    next.reserve(leaves.size() + 3 * failed.size());
    size_t k = 0;
    for (size_t l = 0; l < leaves.size(); ++l) {
      if (k < failed.size() && failed[k] == l) {
        ++k;
        for (const Node& ch : leaves[l].children()) {
          next.push_back(ch);
          use_corners(ch);
        }
      } else {
        next.push_back(leaves[l]);
      }
    }
    leaves.swap(next);
  }
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> triangle_face;
  triangles.reserve(pieces.size());
  triangle_face.reserve(pieces.size());
  for (size_t i = 0; i < pieces.size(); ++i) {
    const TriangleGrid& g = grids[piece_grid[i]];
    const auto& t = pieces[i];
    triangles.push_back({g.at(t[0].i, t[0].j), g.at(t[1].i, t[1].j), g.at(t[2].i, t[2].j)});
    triangle_face.push_back(g.face);
  }

  // 4. Keep the vertices in use, renumbered in order (so each face's stay contiguous).
  UniformMesh out;
  std::vector<uint32_t> renumber(nv, UINT32_MAX);
  std::vector<uint32_t> old_of_new;
  for (uint32_t v = 0; v < nv; ++v)
    if (used[v]) {
      renumber[v] = uint32_t(old_of_new.size());
      old_of_new.push_back(v);
      out.positions.push_back(fine.positions[v]);
      out.vertex_face.push_back(fine.vertex_face[v]);
    }
  const size_t nf = fine.face_count();
  out.face_level = fine.face_level;
  out.capped_faces = fine.capped_faces;
  out.face_first_vertex.assign(nf + 1, 0);
  out.face_first_triangle.assign(nf + 1, 0);
  for (uint32_t f : out.vertex_face) ++out.face_first_vertex[f + 1];
  for (uint32_t f : triangle_face) ++out.face_first_triangle[f + 1];
  for (size_t f = 0; f < nf; ++f) {
    out.face_first_vertex[f + 1] += out.face_first_vertex[f];
    out.face_first_triangle[f + 1] += out.face_first_triangle[f];
  }
  // Triangles come grid by grid, and grids face by face: already grouped by face.
  out.triangles.reserve(triangles.size());
  for (const auto& t : triangles) out.triangles.push_back({renumber[t[0]], renumber[t[1]], renumber[t[2]]});
  if (kept) *kept = std::move(old_of_new);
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
