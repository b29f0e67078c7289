#include "penumbra/renderer/scene.hpp"

#include <cmath>
#include <sstream>

#include "penumbra/renderer/input_error.hpp"

namespace penumbra {

void finish_scene(Scene& scene, const TriangleSoup& soup, const std::vector<std::string>& names) {
  scene.mesh = build_polyhedra(soup);
  const Polyhedra& mesh = scene.mesh;
  if (!mesh.dropped_triangles.empty()) {
    std::ostringstream w;
    w << scene.path << ": dropped " << mesh.dropped_triangles.size() << " degenerate triangle(s), first: "
      << names[mesh.dropped_triangles.front()];
    scene.warnings.push_back(w.str());
  }
  if (mesh.faces.empty()) throw InputError(scene.path + ": every triangle is degenerate");

  // Every emissive face is one light σ: faces are planar patches (planar within
  // PolyhedraParams::planarity_tolerance), so a curved emissive mesh becomes one σ per
  // planar patch. Two emissive faces of one material back to back along an edge are a
  // winding error, not a bend.
  for (const Edge& e : mesh.edges) {
    if (e.faces.size() < 2 || e.flat) continue;
    for (size_t i = 0; i < e.faces.size(); ++i)
      for (size_t j = i + 1; j < e.faces.size(); ++j) {
        const Face& a = mesh.faces[e.faces[i]];
        const Face& b = mesh.faces[e.faces[j]];
        if (a.group != b.group || !scene.materials[a.group].emissive()) continue;
        if (dot(a.normal, b.normal) < -0.999999)
          throw InputError(scene.path + ": " + names[a.source_triangles.front()] + " and " +
                           names[b.source_triangles.front()] +
                           ": emissive triangles of one patch are wound inconsistently (they face opposite ways)");
      }
  }
  scene.face_light.assign(mesh.faces.size(), -1);
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    const Material& m = scene.materials[mesh.faces[f].group];
    if (!m.emissive()) continue;
    scene.face_light[f] = int(scene.lights.size());
    scene.lights.push_back({make_light_polygon(mesh, f), m.emission});
  }
}

Camera default_camera(const Box3& bounds) {
  Camera c;
  const Vec3 center = 0.5 * (bounds.lo + bounds.hi);
  const Vec3 d = bounds.diagonal();
  c.yfov = 40.0 * M_PI / 180.0;
  const double radius = 0.5 * length(d);
  const double dist = radius / std::sin(0.5 * c.yfov);
  c.position = center + Vec3{0, 0.35 * radius, dist};
  c.forward = normalize(center - c.position);
  c.up = {0, 1, 0};
  c.source = "default (framing the bounding box from +z)";
  return c;
}

int locate_face(const Scene& scene, Vec3 p, double tol) {
  const Polyhedra& mesh = scene.mesh;
  const double eps = tol * std::max(mesh.diagonal(), 1e-300);
  int best = -1;
  double best_dist = INFINITY;
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    const Face& face = mesh.faces[f];
    const double d = std::fabs(dot(face.normal, p) - face.offset);
    if (d > eps || d >= best_dist) continue;
    // Inside one of its triangles, with the tolerance as a margin on each edge.
    for (const auto& t : face.triangles) {
      bool inside = true;
      for (int k = 0; k < 3 && inside; ++k) {
        const Vec3 a = mesh.vertices[t[k]], b = mesh.vertices[t[(k + 1) % 3]];
        const Vec3 inward = normalize(cross(face.normal, b - a));
        inside = dot(inward, p - a) >= -eps;
      }
      if (inside) { best = f; best_dist = d; break; }
    }
  }
  return best;
}

}  // namespace penumbra
