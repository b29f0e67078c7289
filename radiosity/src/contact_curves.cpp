#include "penumbra/radiosity/contact_curves.hpp"

#include <cmath>

namespace penumbra {

std::vector<Curve> contact_curves(const Polyhedra& mesh, double gap) {
  std::vector<Curve> out;
  const double diag = std::max(mesh.diagonal(), 1e-300);
  const double max_gap = gap * diag, below = 1e-9 * diag;
  for (int g = 0; g < int(mesh.faces.size()); ++g) {
    const Face& rest = mesh.faces[g];
    for (int f = 0; f < int(mesh.faces.size()); ++f) {
      if (f == g) continue;
      const Face& recv = mesh.faces[f];
      // Parallel planes, either way round: a box's bottom faces the floor, a light's back
      // faces the ceiling it hangs under.
      if (std::fabs(dot(recv.normal, rest.normal)) < 1 - 1e-9) continue;
      // Grown bounds must overlap (the resting face within the gap of the receiver's plane).
      Box3 grown = recv.bounds;
      grown.lo = grown.lo - Vec3{max_gap, max_gap, max_gap};
      grown.hi = grown.hi + Vec3{max_gap, max_gap, max_gap};
      if (!grown.overlaps(rest.bounds)) continue;
      bool near = true, in_plane = true;
      for (const auto& loop : rest.loops)
        for (int v : loop) {
          const double h = dot(recv.normal, mesh.vertices[v]) - recv.offset;
          near &= h >= -below && h <= max_gap;
          in_plane &= std::fabs(h) <= below;
        }
      if (!near) continue;
      // A face in the receiver's own plane facing the same way is beside it, not on it (the
      // bottoms of two blocks on one floor): contact needs opposite normals there. Kept, its
      // outline went into the receiver's mesh wherever the bounding boxes happened to
      // overlap — which a rotation of the scene changes (Cornell box turned about an oblique
      // axis: 20 contact curves against 28, another mesh).
      if (in_plane && dot(recv.normal, rest.normal) > 0) continue;
      for (const auto& loop : rest.loops)
        for (size_t i = 0; i < loop.size(); ++i) {
          auto onto = [&](int v) {
            const Vec3 x = mesh.vertices[v];
            return x - (dot(recv.normal, x) - recv.offset) * recv.normal;
          };
          Curve c;
          c.face = f;
          c.a = onto(loop[i]);
          c.b = onto(loop[(i + 1) % loop.size()]);
          c.kind = SurfaceKind::ev_scene;
          c.order = Order::d0;
          c.generators[0] = {Feature::Type::scene_face, g};
          c.generator_count = 1;
          out.push_back(c);
        }
    }
  }
  return out;
}

}  // namespace penumbra
