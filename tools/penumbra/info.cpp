// `penumbra info SCENE`: the scene after welding and merging, and its lights.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "penumbra/renderer/scene_report.hpp"

namespace penumbra::cli {
namespace {

int run(const std::string& path) {
  const Scene scene = load_scene(path, false);
  const Polyhedra& m = scene.mesh;
  size_t flat = 0, boundary = 0, loops = 0, holes = 0, nonconvex = 0;
  for (const Edge& e : m.edges) {
    flat += e.flat;
    boundary += e.faces.size() == 1;
  }
  for (const Face& f : m.faces) {
    loops += f.loops.size();
    for (const auto& l : f.loops) {
      std::vector<Vec3> pts;
      for (int v : l) pts.push_back(m.vertices[v]);
      holes += signed_area(pts, f.normal) < 0;
    }
    nonconvex += !f.convex;
  }
  std::printf("scene        %s\n", path.c_str());
  std::printf("triangles    %zu input, %zu degenerate dropped\n", scene.input_triangles, m.dropped_triangles.size());
  std::printf("vertices     %zu (welded from %d corners)\n", m.vertices.size(), m.welded_corners);
  std::printf("faces        %zu (%zu loops, %zu holes, %zu non-convex)\n", m.faces.size(), loops, holes, nonconvex);
  std::printf("edges        %zu (%zu between coplanar faces, cast nothing; %zu on one face only)\n", m.edges.size(),
              flat, boundary);
  std::printf("materials    %zu\n", scene.materials.size() - 1);
  std::printf("lights       %zu\n", scene.lights.size());
  for (size_t k = 0; k < scene.lights.size(); ++k) {
    const AreaLight& L = scene.lights[k];
    std::printf("  light %zu: face %d, %zu vertices, area %.6g m², radiance (%g, %g, %g), normal (%.4g, %.4g, %.4g)\n",
                k, L.polygon.face, L.polygon.loops[0].size(), L.polygon.area, L.radiance.r, L.radiance.g,
                L.radiance.b, L.polygon.normal.x, L.polygon.normal.y, L.polygon.normal.z);
  }
  print_scene_report(scene, stdout);
  std::printf("bounds       (%.6g, %.6g, %.6g) – (%.6g, %.6g, %.6g)\n", m.bounds.lo.x, m.bounds.lo.y, m.bounds.lo.z,
              m.bounds.hi.x, m.bounds.hi.y, m.bounds.hi.z);
  const Camera& c = scene.camera;
  std::printf("camera       %s: position (%.4g, %.4g, %.4g), forward (%.4g, %.4g, %.4g), yfov %.4g°\n",
              c.source.c_str(), c.position.x, c.position.y, c.position.z, c.forward.x, c.forward.y, c.forward.z,
              c.yfov * 180 / M_PI);
  return 0;
}

}  // namespace

Command add_info(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = add_scene_command(app, "info", "faces, edges, vertices, lights, bounds after welding/merging", *path,
      R"(Prints the scene after welding split vertices and merging coplanar adjacent triangles of
one material into polygonal faces: counts of input triangles, vertices, faces, edges, and
each light's area, radiance and polygon; the faces made planar within export precision
(docs/planarity.md: largest deviation and vertex correction), the textures and their
sizes, the largest deviation of an emissive texture from its light's mean, the lights
ranked by emitted power π·A·L; the bounding box and the camera.)");
  return {cmd, [path] { return run(*path); }};
}

}  // namespace penumbra::cli
