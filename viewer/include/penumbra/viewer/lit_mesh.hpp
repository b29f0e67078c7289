// The lit mesh the viewer draws: elements with a linear radiance at every vertex.
//
// STAND-IN: until the radiosity solver (discontinuity-conforming mesh + interreflection)
// lands, the lit mesh is the uniform refinement of uniform_mesh.hpp lit by *direct* light
// only: radiance = reflectance × E / π, E the exact direct irradiance of
// DirectIrradianceOracle at the vertex, plus the emission of emissive faces. When the
// radiosity solution exists, it replaces compute_lit_mesh and this value type stays.
#pragma once
#include <atomic>
#include <vector>
#include "penumbra/renderer/scene.hpp"
#include "penumbra/viewer/uniform_mesh.hpp"

namespace penumbra {

struct LitMeshParams {
  double max_edge = 0;   ///< element edge target length (scene units); 0: diagonal / 64
  int max_level = 10;    ///< subdivision levels per face at most
  bool progress = true;  ///< a progress bar on stderr
};

/// Shared with a thread that watches the computation (the window shows the percentage
/// in its title) and may cancel it (the user closed the window).
struct LitMeshProgress {
  std::atomic<long long> done{0}, total{0};
  std::atomic<bool> cancel{false};
};

struct LitMesh {
  double max_edge = 0;     ///< the resolved target edge length
  UniformMesh mesh;
  /// Per vertex, linear radiance leaving the front (the side the face normal points to)
  /// and the back. The back is black for one-sided materials, as in the offline renderer.
  std::vector<Rgb> front, back;
  double seconds = 0;      ///< time to compute (0 when loaded from a cache)
  int nonfinite = 0;       ///< vertices whose irradiance was not finite (set to 0)

  size_t vertex_count() const { return mesh.positions.size(); }
  size_t triangle_count() const { return mesh.triangles.size(); }
};

/// The target edge length the parameters resolve to for this scene.
double resolved_max_edge(const Scene& scene, const LitMeshParams& params);

/// Refines and lights the scene's faces (in parallel, TBB). If `progress` is given, its
/// counters follow the work; when its cancel flag is raised the result is incomplete and
/// must be discarded.
LitMesh compute_lit_mesh(const Scene& scene, const LitMeshParams& params, LitMeshProgress* progress = nullptr);

}  // namespace penumbra
