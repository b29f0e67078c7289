// The lit mesh the viewer draws: elements with a linear radiance at every vertex, and the
// discontinuity curves of every light's σ-aspect graph (the curves overlay).
//
// The light is what `penumbra render --method exact` computes, per vertex: radiance =
// reflectance × (E_d + E_i) / π + emission, E_d the exact direct irradiance (brute-force
// oracle) at the vertex and E_i the indirect irradiance interpolated from the radiosity
// solution (renderer/global_illumination.hpp, solved on a discontinuity mesh of
// `gi_elements`). The vertices come from the uniform refinement of uniform_mesh.hpp,
// merged back into larger elements wherever linear interpolation reproduces the fine
// vertices' light (coarsen_where_linear). `penumbra view --lit` shows a baked
// radiosity mesh instead (lit_ply.hpp).
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>
#include "penumbra/aspect/discontinuity.hpp"
#include "penumbra/renderer/scene.hpp"
#include "penumbra/viewer/uniform_mesh.hpp"

namespace penumbra {

struct LitMeshParams {
  double max_edge = 0;   ///< element edge target length (scene units); 0: diagonal / 64
  int max_level = 10;    ///< subdivision levels per face at most
  /// Elements of the uniform refinement merge (coarsen_where_linear) where the radiance
  /// interpolated over the larger element is within `tolerance` × max(value, floor) of
  /// every fine vertex's, per channel, front and back; the floor is 1e-3 × the brightest
  /// reflected radiance of the scene. 0: keep the uniform mesh.
  double tolerance = 0.005;
  bool curves = true;    ///< build the σ-aspect graphs for the curves overlay
  int bounces = -1;      ///< indirect bounces (-1: to convergence, 0: direct light only)
  size_t gi_elements = 4000;  ///< element budget of the radiosity solve (as render --method exact)
  bool progress = true;  ///< a progress bar on stderr
};

/// Shared with a thread that watches the computation (the window shows the percentage
/// in its title) and may cancel it (the user closed the window). `done`/`total` count
/// vertices, then `graphs_done`/`graphs_total` the lights whose σ-aspect graph is built.
struct LitMeshProgress {
  std::atomic<long long> done{0}, total{0};
  std::atomic<int> graphs_done{0}, graphs_total{0};
  std::atomic<bool> cancel{false};
};

/// One piece of a discontinuity curve of light `light`'s σ-aspect graph (Curve of
/// aspect/discontinuity.hpp without its generators): a segment on face `face`. Plain
/// bytes, as the cache stores them.
struct LitCurve {
  Vec3 a, b;
  int32_t light = -1, face = -1;
  SurfaceKind kind = SurfaceKind::ev_scene;
  Order order = Order::d2;
  uint8_t reserved[6] = {};
};
static_assert(sizeof(LitCurve) == 64);

/// Whether a curve kind is an EEE one (drawn dashed, in a lighter shade).
constexpr bool is_eee(SurfaceKind k) { return k == SurfaceKind::eee_light_edge || k == SurfaceKind::eee_scene; }

struct LitMesh {
  double max_edge = 0;     ///< the resolved target edge length
  UniformMesh mesh;
  /// Per vertex, linear radiance leaving the front (the side the face normal points to)
  /// and the back. The back is black for one-sided materials, as in the offline renderer.
  std::vector<Rgb> front, back;
  /// Per vertex, the direct part of `front` (shading mode "direct").
  std::vector<Rgb> direct;
  /// Every light's discontinuity curves, light by light, in the order of its graph's
  /// curves() (empty when params.curves is false or the scene has no light).
  std::vector<LitCurve> curves;
  size_t fine_triangles = 0;   ///< elements of the uniform refinement before merging
  double seconds = 0;      ///< time to compute (0 when loaded from a cache)
  double graph_seconds = 0;   ///< of which building the σ-aspect graphs
  double gi_seconds = 0;      ///< of which the radiosity solution (mesh + solve)
  size_t gi_elements = 0;     ///< elements of the radiosity solve (0: direct light only)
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
