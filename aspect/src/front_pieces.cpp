#include "penumbra/aspect/front_pieces.hpp"

#include <cmath>
#include <unordered_map>

namespace penumbra {

std::vector<FacePiece> front_pieces(const Polyhedra& mesh, const LightPolygon& light, double plane_eps) {
  std::vector<FacePiece> pieces;
  const Generator internal{};  // a triangle diagonal: never on a backprojection's boundary
  std::unordered_map<uint64_t, int> edge_of;
  auto key = [](int a, int b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
  };
  for (int e = 0; e < int(mesh.edges.size()); ++e) edge_of[key(mesh.edges[e].v0, mesh.edges[e].v1)] = e;
  auto generator = [&](int a, int b) {
    auto it = edge_of.find(key(a, b));
    return it == edge_of.end() ? internal : Generator{Generator::Kind::scene_edge, it->second};
  };
  for (int fi = 0; fi < int(mesh.faces.size()); ++fi) {
    if (fi == light.face) continue;
    const Face& f = mesh.faces[fi];
    // A convex face goes whole unless some corner of it is straight (where an edge is
    // split): its vertex's central projection is collinear with its neighbours' only up to
    // rounding, so the exact hull that repairs a projection can drop it, leaving an edge on
    // neither edge's line (a backprojection edge without a generator). Such faces go by
    // their triangles, as non-convex ones.
    bool straight = false;
    if (f.convex) {
      const auto& loop = f.loops[0];
      const size_t m = loop.size();
      for (size_t k = 0; k < m && !straight; ++k) {
        const Vec3 a = mesh.vertices[loop[k]], b = mesh.vertices[loop[(k + 1) % m]], c = mesh.vertices[loop[(k + 2) % m]];
        straight = std::fabs(dot(cross(b - a, c - b), f.normal)) <= 1e-12 * length(b - a) * length(c - b);
      }
    }
    std::vector<std::vector<int>> convex_parts;
    if (f.convex && !straight) convex_parts.push_back(f.loops[0]);
    else for (const auto& t : f.triangles) convex_parts.push_back({t[0], t[1], t[2]});
    for (const auto& part : convex_parts) {
      std::vector<Vec3> pts;
      std::vector<Generator> gens;
      for (size_t k = 0; k < part.size(); ++k) {
        pts.push_back(mesh.vertices[part[k]]);
        gens.push_back(generator(part[k], part[(k + 1) % part.size()]));
      }
      // Only the part strictly in front of σ can block a segment from a lit point to σ;
      // where a face crosses σ's plane, that crossing bounds it.
      clip_convex(pts, gens, [&](Vec3 x) { return light.height(x); },
                  Generator{Generator::Kind::face_in_light_plane, fi});
      if (pts.size() < 3) continue;
      double hmax = 0;
      for (const Vec3& x : pts) hmax = std::max(hmax, light.height(x));
      if (hmax <= plane_eps) continue;  // lies in σ's plane: subtends no solid angle
      FacePiece piece{std::move(pts), std::move(gens), f.normal, f.offset, fi, {}};
      for (const Vec3& x : piece.points) piece.bounds.extend(x);
      pieces.push_back(std::move(piece));
    }
  }
  return pieces;
}

}  // namespace penumbra
