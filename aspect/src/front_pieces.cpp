#include "penumbra/aspect/front_pieces.hpp"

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
    std::vector<std::vector<int>> convex_parts;
    if (f.convex) convex_parts.push_back(f.loops[0]);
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
