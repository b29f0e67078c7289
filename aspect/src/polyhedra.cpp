#include "penumbra/aspect/polyhedra.hpp"

#include "penumbra/aspect/planar_patches.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>

namespace penumbra {
namespace {

// Welds points within `tol` of each other with a uniform grid: a point is compared only
// with the welded vertices in its own and the 26 neighbouring cells.
class Welder {
 public:
  explicit Welder(double tol) : tol_(tol), cell_(tol > 0 ? tol * 4 : 1) {}
  int insert(Vec3 p, std::vector<Vec3>& out) {
    const int64_t cx = key(p.x), cy = key(p.y), cz = key(p.z);
    if (tol_ > 0) {
      for (int64_t dx = -1; dx <= 1; ++dx)
        for (int64_t dy = -1; dy <= 1; ++dy)
          for (int64_t dz = -1; dz <= 1; ++dz) {
            auto it = grid_.find(hash(cx + dx, cy + dy, cz + dz));
            if (it == grid_.end()) continue;
            for (int v : it->second)
              if (length(out[v] - p) <= tol_) return v;
          }
    } else {
      auto it = grid_.find(hash(cx, cy, cz));
      if (it != grid_.end())
        for (int v : it->second)
          if (out[v] == p) return v;
    }
    out.push_back(p);
    grid_[hash(cx, cy, cz)].push_back(int(out.size() - 1));
    return int(out.size() - 1);
  }

 private:
  int64_t key(double x) const { return int64_t(std::floor(x / cell_)); }
  static uint64_t hash(int64_t x, int64_t y, int64_t z) {
    return uint64_t(x) * 73856093ULL ^ uint64_t(y) * 19349663ULL * 1000003ULL ^
           uint64_t(z) * 83492791ULL * 998244353ULL;
  }
  double tol_, cell_;
  std::unordered_map<uint64_t, std::vector<int>> grid_;
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) { while (parent[a] != a) a = parent[a] = parent[parent[a]]; return a; }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Convex: no corner turns right by more than a rounding. A straight corner (a vertex where
// an edge is split, as where a box's face is merged with a coplanar face of a box sharing
// part of it) is computed with a sine of ±1e-16: such a face is convex, and with it taken
// for reflex, σ's edges crossing its plane cast no curve (ev_caster's light_point_face).
bool convex_loop(const std::vector<Vec3>& pts, Vec3 normal) {
  const size_t m = pts.size();
  for (size_t i = 0; i < m; ++i) {
    Vec3 a = pts[i], b = pts[(i + 1) % m], c = pts[(i + 2) % m];
    if (dot(cross(b - a, c - b), normal) < -1e-12 * length(b - a) * length(c - b)) return false;
  }
  return true;
}

}  // namespace

std::vector<char> convex_edges(const Polyhedra& mesh) {
  std::vector<char> convex(mesh.edges.size(), 1);
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    const Edge& E = mesh.edges[e];
    if (E.faces.size() != 2) continue;
    const Face& f1 = mesh.faces[E.faces[0]];
    const Face& f2 = mesh.faces[E.faces[1]];
    // Convex when f2 lies below f1's plane: its farthest vertex from that plane decides.
    double worst = 0;
    for (const auto& loop : f2.loops)
      for (int w : loop) {
        const double d = dot(f1.normal, mesh.vertices[w]) - f1.offset;
        if (std::fabs(d) > std::fabs(worst)) worst = d;
      }
    // Two faces in one plane with opposite normals (two solids' coincident faces back to
    // back, or a two-sided sheet): the wedge has angle 0 or 2π and `worst` is a rounding.
    // Their normals are opposite, so a line through the edge runs between them: convex (a
    // sheet's border is a silhouette seen from anywhere). Where such an edge lies inside a
    // face of the union around it, build_polyhedra marks it flat (it casts nothing).
    // Within 1e-9 × the diagonal (the weld tolerance) of f1's plane counts as in it.
    const bool coplanar_opposite = dot(f1.normal, f2.normal) < 0 && std::fabs(worst) <= 1e-9 * mesh.diagonal();
    convex[e] = coplanar_opposite || worst < 0;
  }
  return convex;
}

double signed_area(const std::vector<Vec3>& loop, Vec3 normal) {
  Vec3 s;
  for (size_t i = 0; i < loop.size(); ++i) s += cross(loop[i], loop[(i + 1) % loop.size()]);
  return 0.5 * dot(s, normal);
}

Polyhedra build_polyhedra(const TriangleSoup& soup, const PolyhedraParams& params) {
  Polyhedra out;
  const size_t nt = soup.triangles.size();
  for (const auto& t : soup.triangles)
    for (const Vec3& p : t) out.bounds.extend(p);
  const double diag = out.bounds.empty() ? 0.0 : length(out.bounds.diagonal());
  const double weld_tol = params.weld_tolerance * diag;

  // 1. Weld corners; drop triangles that are degenerate before or after welding.
  Welder welder(weld_tol);
  std::vector<std::array<int, 3>> tri(nt);
  std::vector<Vec3> tri_normal(nt);
  std::vector<bool> alive(nt, true);
  out.triangle_face.assign(nt, -1);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) tri[t][k] = welder.insert(soup.triangles[t][k], out.vertices);
    out.welded_corners += 3;
    const Vec3 c = cross(soup.triangles[t][1] - soup.triangles[t][0],
                         soup.triangles[t][2] - soup.triangles[t][0]);
    const bool repeated = tri[t][0] == tri[t][1] || tri[t][1] == tri[t][2] || tri[t][0] == tri[t][2];
    if (repeated || 0.5 * length(c) <= params.degenerate_area * diag * diag) {
      alive[t] = false;
      out.dropped_triangles.push_back(int(t));
      continue;
    }
    tri_normal[t] = normalize(c);
  }

  // Dropped triangles must not leave vertices or widen the bounds: keep only the vertices
  // live triangles use, renumbered in first-use order.
  {
    std::vector<int> remap(out.vertices.size(), -1);
    std::vector<Vec3> kept;
    for (size_t t = 0; t < nt; ++t)
      if (alive[t])
        for (int& v : tri[t]) {
          if (remap[v] < 0) { remap[v] = int(kept.size()); kept.push_back(out.vertices[v]); }
          v = remap[v];
        }
    out.vertices = std::move(kept);
    out.bounds = Box3{};
    for (const Vec3& p : out.vertices) out.bounds.extend(p);
  }

  // 2. Directed-edge table: which live triangles use each undirected edge.
  std::unordered_map<uint64_t, std::vector<int>> edge_tris;
  for (size_t t = 0; t < nt; ++t)
    if (alive[t])
      for (int k = 0; k < 3; ++k) edge_tris[edge_key(tri[t][k], tri[t][(k + 1) % 3])].push_back(int(t));

  // 3. Merge coplanar neighbours of one group (same orientation, same plane): patches
  // planar within params.planarity_tolerance of their size (planar_patches.hpp). The strict
  // test (normals within coplanar_tolerance, corners within weld_tol of each other's plane)
  // gives the components a patch falls back to when it is not planar.
  auto coplanar = [&](int a, int b) {
    const Vec3 na = tri_normal[a], nb = tri_normal[b];
    if (dot(na, nb) <= 0 || length(cross(na, nb)) > params.coplanar_tolerance) return false;
    for (int k = 0; k < 3; ++k) {
      if (std::fabs(dot(na, out.vertices[tri[b][k]] - out.vertices[tri[a][0]])) > weld_tol) return false;
      if (std::fabs(dot(nb, out.vertices[tri[a][k]] - out.vertices[tri[b][0]])) > weld_tol) return false;
    }
    return true;
  };
  UnionFind uf(nt);
  TriangleNeighbours neighbours(nt);
  auto uses = [&](int t, int a, int b) {  // does triangle t run along a → b?
    for (int k = 0; k < 3; ++k)
      if (tri[t][k] == a && tri[t][(k + 1) % 3] == b) return true;
    return false;
  };
  std::vector<uint64_t> keys;
  keys.reserve(edge_tris.size());
  for (const auto& kv : edge_tris) keys.push_back(kv.first);
  std::sort(keys.begin(), keys.end());  // patch growth order must not depend on hashing
  for (uint64_t key : keys) {
    const auto& ts = edge_tris[key];
    // Two triangles continue one surface across an edge when they traverse it in opposite
    // directions and are coplanar with the same orientation. At a non-manifold edge (a
    // two-sided sheet, touching solids) only such pairs join.
    const int a = int(key >> 32), b = int(key & 0xffffffffu);
    for (size_t i = 0; i < ts.size(); ++i)
      for (size_t j = i + 1; j < ts.size(); ++j) {
        const int s = ts[i], t = ts[j];
        const bool opposite = (uses(s, a, b) && uses(t, b, a)) || (uses(s, b, a) && uses(t, a, b));
        if (!opposite || soup.group[s] != soup.group[t]) continue;
        neighbours[s].push_back(t);
        neighbours[t].push_back(s);
        if (coplanar(s, t)) uf.unite(s, t);
      }
  }
  std::vector<int> strict(nt);
  for (size_t t = 0; t < nt; ++t) strict[t] = uf.find(int(t));
  const std::vector<int> patch =
      grow_planar_patches(out.vertices, tri, alive, neighbours, strict, params.planarity_tolerance, weld_tol);

  // 4. Faces: boundary loops of each merged group.
  std::map<int, std::vector<int>> members;
  for (size_t t = 0; t < nt; ++t)
    if (alive[t]) members[patch[t]].push_back(int(t));
  for (auto& [root, ts] : members) {
    Face f;
    f.group = soup.group[ts.front()];
    Vec3 nsum;
    for (int t : ts) {
      f.triangles.push_back(tri[t]);
      f.source_triangles.push_back(t);
      nsum += cross(out.vertices[tri[t][1]] - out.vertices[tri[t][0]],
                    out.vertices[tri[t][2]] - out.vertices[tri[t][0]]);
    }
    f.normal = normalize(nsum);
    // Boundary = directed edges of the group whose reverse is not in the group.
    std::unordered_map<uint64_t, int> directed;  // (a,b) -> count
    auto dkey = [](int a, int b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); };
    for (int t : ts)
      for (int k = 0; k < 3; ++k) directed[dkey(tri[t][k], tri[t][(k + 1) % 3])]++;
    std::unordered_map<int, std::vector<int>> next;  // boundary successor(s) of a vertex
    for (int t : ts)
      for (int k = 0; k < 3; ++k) {
        const int a = tri[t][k], b = tri[t][(k + 1) % 3];
        auto rev = directed.find(dkey(b, a));
        if (rev != directed.end() && rev->second > 0) continue;
        next[a].push_back(b);
      }
    // Chain the boundary edges into loops (at a pinch vertex any choice gives loops
    // whose signed sum is the face).
    std::vector<int> starts;
    for (auto& [a, bs] : next) starts.push_back(a);
    std::sort(starts.begin(), starts.end());
    for (int s : starts) {
      while (!next[s].empty()) {
        std::vector<int> loop;
        int a = s;
        while (true) {
          auto& bs = next[a];
          if (bs.empty()) break;
          const int b = bs.back();
          bs.pop_back();
          loop.push_back(a);
          a = b;
          if (a == s) break;
        }
        if (loop.size() >= 3) f.loops.push_back(std::move(loop));
      }
    }
    double offset = 0;
    int count = 0;
    for (const auto& loop : f.loops)
      for (int v : loop) {
        offset += dot(f.normal, out.vertices[v]);
        ++count;
      }
    f.offset = count ? offset / count : 0;
    const int id = int(out.faces.size());
    for (int t : ts) out.triangle_face[t] = id;
    out.faces.push_back(std::move(f));
  }

  // 4b. Faces planar only within the relaxed tolerance: move their vertices onto the
  // fitted planes (and onto the planes of the other faces sharing them).
  {
    std::vector<Plane> planes;
    std::vector<std::vector<int>> face_vertices;
    std::vector<double> face_diagonal;
    std::vector<bool> snap;
    for (const Face& f : out.faces) {
      planes.push_back({f.normal, f.offset});
      std::vector<int> vs;
      Box3 b;
      double deviation = 0;
      for (const auto& t : f.triangles)
        for (int v : t) {
          vs.push_back(v);
          b.extend(out.vertices[v]);
          deviation = std::max(deviation, std::fabs(dot(f.normal, out.vertices[v]) - f.offset));
        }
      face_vertices.push_back(std::move(vs));
      face_diagonal.push_back(length(b.diagonal()));
      snap.push_back(deviation > weld_tol);
      if (deviation > weld_tol) ++out.planarity.snapped_faces;
      if (face_diagonal.back() > 0)
        out.planarity.largest_deviation = std::max(out.planarity.largest_deviation, deviation / face_diagonal.back());
    }
    if (out.planarity.snapped_faces > 0) {
      const PlaneSnapStats st = snap_to_planes(out.vertices, planes, face_vertices, face_diagonal, snap);
      out.planarity.moved_vertices = st.moved_vertices;
      out.planarity.largest_correction = st.largest_correction;
      out.planarity.largest_relative_correction = st.largest_relative_correction;
      out.planarity.largest_residual = st.largest_residual;
    }
  }
  for (Face& f : out.faces) {
    for (const auto& loop : f.loops)
      for (int v : loop) f.bounds.extend(out.vertices[v]);
    for (const auto& loop : f.loops) {
      std::vector<Vec3> pts;
      for (int v : loop) pts.push_back(out.vertices[v]);
      f.area += signed_area(pts, f.normal);
    }
    if (f.loops.size() == 1) {
      std::vector<Vec3> pts;
      for (int v : f.loops[0]) pts.push_back(out.vertices[v]);
      f.convex = convex_loop(pts, f.normal);
    }
  }
  out.bounds = Box3{};
  for (const Vec3& p : out.vertices) out.bounds.extend(p);

  // 5. Edges: each undirected boundary edge once, with its faces.
  std::unordered_map<uint64_t, int> edge_id;
  for (int fi = 0; fi < int(out.faces.size()); ++fi)
    for (const auto& loop : out.faces[fi].loops)
      for (size_t k = 0; k < loop.size(); ++k) {
        const int a = loop[k], b = loop[(k + 1) % loop.size()];
        auto [it, fresh] = edge_id.emplace(edge_key(a, b), int(out.edges.size()));
        if (fresh) out.edges.push_back({std::min(a, b), std::max(a, b), {}, false});
        auto& fs = out.edges[it->second].faces;
        if (std::find(fs.begin(), fs.end(), fi) == fs.end()) fs.push_back(fi);
      }
  for (auto& e : out.edges) {
    bool flat = e.faces.size() >= 2;
    for (size_t k = 1; k < e.faces.size() && flat; ++k) {
      const Face& f0 = out.faces[e.faces[0]];
      const Face& fk = out.faces[e.faces[k]];
      flat = dot(f0.normal, fk.normal) > 0 &&
             length(cross(f0.normal, fk.normal)) <= params.coplanar_tolerance &&
             std::fabs(f0.offset - fk.offset) <= weld_tol;
    }
    e.flat = flat;
  }
  // An edge inside another face: two of that face's triangles meet along it, the face goes on
  // across it. It is an edge only of faces hidden inside the surface: two solids sharing a
  // whole face (random crowds' partners) have coincident faces back to back, joined to the
  // coplanar faces around them along the shared face's edges, while those coplanar faces
  // merge across it (their union's face). The surface is flat there: the edge casts nothing.
  // Its own two faces alone say nothing (coplanar, opposite normals: convex_edges); kept as
  // an edge, it generated EV curves along the union's faces' planes that coincide with the
  // union's real curves but name it (crowd 16 seed 4: 12 of 4032 curves).
  for (int fi = 0; fi < int(out.faces.size()); ++fi) {
    std::unordered_map<uint64_t, int> sides;  // undirected triangle side -> count
    for (const auto& t : out.faces[fi].triangles)
      for (int k = 0; k < 3; ++k) ++sides[edge_key(t[k], t[(k + 1) % 3])];
    for (const auto& [key, count] : sides) {
      const auto it = edge_id.find(key);
      if (count < 2 || it == edge_id.end()) continue;
      Edge& e = out.edges[it->second];
      if (std::find(e.faces.begin(), e.faces.end(), fi) == e.faces.end()) e.flat = true;
    }
  }
  return out;
}

}  // namespace penumbra
