// The concave edges of the scene, per face: where two faces meet each in front of the other
// (a box standing on the floor, a room's corners). There the indirect light varies fastest:
// a point at height h above the foot of a face standing on another sees the lower face at its
// foot as half its hemisphere, each piece of it by angle (the form factor from that point to
// a wedge of the lower face at the foot is the same for every h), so its light follows the
// lower face's light along the foot and changes within a few h; and the lower face next to
// the foot is darkened by the standing face over a band as wide as the face is high.
#include "face_mesher.hpp"

namespace penumbra::mesher {
namespace {

// p (in the plane of g) inside one of g's triangles, either winding.
bool inside_face(const Polyhedra& mesh, const Face& g, Vec3 p) {
  for (const auto& t : g.triangles) {
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const double s0 = dot(cross(b - a, p - a), g.normal), s1 = dot(cross(c - b, p - b), g.normal),
                 s2 = dot(cross(a - c, p - c), g.normal);
    if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return true;
  }
  return false;
}

}  // namespace

// An edge ab of face f is concave against face g when both its ends lie in g's plane (within
// 1e-9 × diagonal, the contact curves' in-plane tolerance), f rises from it on g's front side
// (f's inward direction at ab has a positive component along g's normal) and g lies on f's
// front side beside it (a step from ab's midpoint along f's normal, projected into g's plane,
// lands inside g). The step is 1e-6 × diagonal, far below any face and far above the
// roundings. A convex edge (a box's top edge: its side goes down from the top) fails the
// first test, a face beside the edge but behind f the second.
std::vector<std::vector<std::pair<Vec3, Vec3>>> concave_edges(const Polyhedra& mesh) {
  const size_t nf = mesh.faces.size();
  std::vector<std::vector<std::pair<Vec3, Vec3>>> out(nf);
  const double diag = std::max(mesh.diagonal(), 1e-300);
  const double tol = 1e-9 * diag, step = 1e-6 * diag;
  for (size_t f = 0; f < nf; ++f) {
    const Face& face = mesh.faces[f];
    Box3 grown = face.bounds;
    grown.lo = grown.lo - Vec3{tol, tol, tol};
    grown.hi = grown.hi + Vec3{tol, tol, tol};
    for (const auto& loop : face.loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec3 a = mesh.vertices[loop[i]], b = mesh.vertices[loop[(i + 1) % loop.size()]];
        const Vec3 ab = b - a;
        if (!(length(ab) > 0)) continue;
        const Vec3 mid = 0.5 * (a + b);
        Vec3 inward = normalize(cross(face.normal, ab));
        if (!inside_face(mesh, face, mid + step * inward)) inward = -1.0 * inward;
        if (!inside_face(mesh, face, mid + step * inward)) continue;
        for (size_t g = 0; g < nf; ++g) {
          if (g == f) continue;
          const Face& other = mesh.faces[g];
          if (!grown.overlaps(other.bounds)) continue;
          if (std::fabs(dot(face.normal, other.normal)) > 1 - 1e-9) continue;
          if (std::fabs(dot(other.normal, a) - other.offset) > tol || std::fabs(dot(other.normal, b) - other.offset) > tol)
            continue;
          if (!(dot(other.normal, inward) > 1e-9)) continue;
          const Vec3 into = normalize(face.normal - dot(face.normal, other.normal) * other.normal);
          if (!inside_face(mesh, other, mid + step * into)) continue;
          out[f].push_back({a, b});
          out[g].push_back({a, b});
        }
      }
  }
  return out;
}

}  // namespace penumbra::mesher
