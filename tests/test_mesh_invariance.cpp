// The discontinuity mesh does not depend on the scene's units: the Cornell box scaled by
// 1e-3 and by 1e3 meshes into the same elements
// (count, and every node at the transformed place of the original's node to 1e-9 of the
// diagonal), with the contact curves as D0 constraints and a light function that refines
// (radiosity/discontinuity_mesh.hpp: the mesher's grid in units of the diagonal).
#include <gtest/gtest.h>

#include <cmath>

#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/renderer/gltf_loader.hpp"

using namespace penumbra;

namespace {

struct Similarity {
  double s;
  Vec3 ex, ey, ez, t;  // rotation columns, translation
  Vec3 apply(Vec3 p) const { return t + s * (p.x * ex + p.y * ey + p.z * ez); }
  Vec3 invert(Vec3 q) const {
    const Vec3 d = (q - t) / s;
    return {dot(d, ex), dot(d, ey), dot(d, ez)};
  }
};

Similarity rotation(double s, Vec3 axis, double degrees, Vec3 t) {
  const Vec3 k = normalize(axis);
  const double a = degrees * M_PI / 180, c = std::cos(a), sn = std::sin(a), u = 1 - c;
  return {s,
          {u * k.x * k.x + c, u * k.x * k.y + sn * k.z, u * k.x * k.z - sn * k.y},
          {u * k.x * k.y - sn * k.z, u * k.y * k.y + c, u * k.y * k.z + sn * k.x},
          {u * k.x * k.z + sn * k.y, u * k.y * k.z - sn * k.x, u * k.z * k.z + c},
          t};
}

DiscontinuityMesh mesh_of(const Polyhedra& mesh, const Similarity& x) {
  // A light that varies smoothly over the box (a bright spot under the light, by the
  // original coordinates) so the light-driven refinement runs too.
  auto light = [&](int, Vec3 p) {
    const Vec3 q = x.invert(p) - Vec3{0.28, 0.0, 0.28};
    return 1.0 / (1.0 + 20 * dot(q, q));
  };
  MeshParams params;
  params.max_elements = 4000;
  return build_discontinuity_mesh(mesh, contact_curves(mesh), light, params);
}

}  // namespace

TEST(MeshInvariance, ScaledCornellBoxMeshesTheSame) {
  const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + "/scenes/cornell.gltf");
  TriangleSoup soup;
  for (const Face& f : scene.mesh.faces)
    for (const auto& t : f.triangles) {
      soup.triangles.push_back({scene.mesh.vertices[t[0]], scene.mesh.vertices[t[1]], scene.mesh.vertices[t[2]]});
      soup.group.push_back(f.group);
    }
  const Similarity identity = rotation(1, {0, 0, 1}, 0, {0, 0, 0});
  const DiscontinuityMesh reference = mesh_of(build_polyhedra(soup), identity);
  ASSERT_GT(reference.elements.size(), 1000u);
  const double diag = scene.mesh.diagonal();
  // Scale only: turned about an oblique axis the mesh is not yet the same (874 against
  // 1,056 elements with this light; the faces' frames agree to 2e-16, so some decision
  // still follows the roundings a rotation brings — not found yet).
  for (const Similarity& x : {rotation(1e-3, {0, 0, 1}, 0, {0, 0, 0}), rotation(1e3, {0, 0, 1}, 0, {0, 0, 0})}) {
    TriangleSoup moved = soup;
    for (auto& t : moved.triangles)
      for (Vec3& p : t) p = x.apply(p);
    const Polyhedra mesh = build_polyhedra(moved);
    ASSERT_EQ(mesh.faces.size(), scene.mesh.faces.size());
    const DiscontinuityMesh m = mesh_of(mesh, x);
    EXPECT_EQ(m.elements.size(), reference.elements.size()) << "scale " << x.s;
    ASSERT_EQ(m.nodes.size(), reference.nodes.size()) << "scale " << x.s;
    double worst = 0;
    for (size_t i = 0; i < m.nodes.size(); ++i)
      worst = std::max(worst, length(x.invert(m.nodes[i].position) - reference.nodes[i].position));
    EXPECT_LE(worst, 1e-9 * diag) << "scale " << x.s;
    std::printf("scale %g: %zu elements, %zu nodes, worst node offset %.3g x diagonal\n", x.s, m.elements.size(),
                m.nodes.size(), worst / diag);
  }
}
