// The scene's diffuse interreflection, ready to shade with: the discontinuity mesh of every
// face (curves from all lights' σ-aspect graphs), exact direct light at its nodes from the
// graphs, the radiosity solution (radiosity_solver.hpp) and point location into it.
// `render --method exact` takes only the indirect part from here (direct stays exact per
// pixel sample); `--method radiosity` and the viewer shade with the whole interpolant.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include "penumbra/radiosity/aspect_irradiance.hpp"
#include "penumbra/radiosity/discontinuity_mesh.hpp"
#include "penumbra/radiosity/hierarchical_solver.hpp"
#include "penumbra/radiosity/radiosity_solver.hpp"
#include "penumbra/renderer/ray_tracer.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// The interreflection is solved on a mesh of solve_elements that conforms to the D0 curves
/// only (indirect light is smooth elsewhere). When mesh.max_elements > solve_elements a
/// second, finer mesh conforming to every curve (refined where the direct light varies) is
/// shaded from the solve by one final gather, its nodes getting exact direct light — it
/// resolves the shadows without the cost of iterating on it (`--method radiosity`, bake).
/// Otherwise the solve's mesh is the shading mesh (`--method exact`, which takes only the
/// indirect light from it).
struct GlobalIlluminationParams {
  MeshParams mesh;                ///< element budget (of the shading mesh) and refinement tolerance
  size_t solve_elements = 4000;   ///< element budget of the mesh the interreflection is solved on
  /// The solve mesh's grading toward the concave edges (MeshParams::grade_radius, grade_floor).
  /// kGradeRadius: elements within 0.034 × √(total face area) (4.8 cm on the Cornell box, 5%
  /// of its diagonal) of a box's foot or a room's corner aim at a size in proportion to that
  /// distance, down to half (radiosity/README, "The feet of faces": Cornell box 256², 4,000
  /// elements, `exact`, corrected relative RMS 0.948% → 0.747%). Off by default: with it the
  /// Cornell box turned about an oblique axis renders `--method radiosity` (1,500 elements)
  /// with 6.0% of its pixels beyond 2e-3 of the original (ScaleInvariance.cornell, bound 5%;
  /// 2.2% even; `exact` 0.6% against 1.1%), not yet traced.
  static constexpr double kGradeRadius = 0.034;
  double solve_grade_radius = 0;
  double solve_grade_floor = 0.5;
  RadiosityParams solve;          ///< bounces, residual, visibility samples
  bool uniform_mesh = false;      ///< a uniform mesh of mesh.max_elements instead (for comparison)
  /// Hierarchical solve, one pass: an element whose interpolated indirect light misses a
  /// final gather at its centroid by more than this fraction of the total irradiance there
  /// takes a final gather at every shading point inside it instead of the interpolation
  /// (contacts, corners); 0: every element, negative: none.
  double point_gather_threshold = 1e-2;
  bool progress = true;
  /// Direct irradiance from lights outside the graphs (sampled, light_split.hpp), added at
  /// the nodes; empty: none.
  std::function<Rgb(int face, Vec3 p, Vec3 n)> sampled_direct;
};

/// The parameters with this shading budget and refinement tolerance, the rest at their
/// defaults (the command line's defaults are 0.005, tighter than MeshParams').
inline GlobalIlluminationParams gi_params(size_t max_elements, double tolerance) {
  GlobalIlluminationParams p;
  p.mesh.max_elements = max_elements;
  p.mesh.tolerance = tolerance;
  return p;
}

struct GlobalIlluminationStats {
  double seconds_mesh = 0;        ///< both meshes
  MeshStats mesh;                 ///< the shading mesh
  MeshStats solve_mesh;           ///< the mesh solved on (the same as `mesh` in one pass)
  RadiosityStats solve;
  bool two_pass = false;
  std::string solve_constraints = "D0 curves";  ///< or "none (uniform)"
  double seconds_final_gather = 0;  ///< direct light at the shading nodes + the gather
  size_t point_gather_elements = 0; ///< elements shaded by a final gather per point
  double seconds_point_gather_test = 0;  ///< the centroid gathers that chose them
};

class GlobalIllumination {
 public:
  /// `direct` supplies the σ-aspect graphs (curves) and the exact direct light at nodes.
  GlobalIllumination(const Scene& scene, const RayTracer& tracer, const AspectIrradiance& direct,
                     const GlobalIlluminationParams& params);
  ~GlobalIllumination();

  /// Indirect irradiance at p on `face`, interpolated linearly over its element.
  Rgb indirect(int face, Vec3 p) const;
  /// Exitance B (emitted + reflected, W/m² per unit radiance) interpolated at p.
  Rgb radiosity(int face, Vec3 p) const;

  const DiscontinuityMesh& mesh() const { return mesh_; }
  const RadiositySolution& solution() const { return solution_; }
  const GlobalIlluminationStats& stats() const { return stats_; }
  /// Per element of mesh(): its mean reflectance; empty when no face's reflectance varies.
  const std::vector<Rgb>& element_reflectance() const { return element_reflectance_; }

 private:
  Rgb interpolate(const std::vector<Rgb>& values, int face, Vec3 p) const;
  DiscontinuityMesh mesh_, solve_mesh_;
  std::unique_ptr<MeshLocator> locator_;
  RadiositySolution solution_;
  std::unique_ptr<HierarchicalState> hierarchical_;  ///< the hierarchical solve's links (else null)
  std::vector<char> point_gather_;  ///< per element of mesh_: gather per shading point
  std::vector<Rgb> face_reflectance_;  ///< per face: its material's reflectance
  const Polyhedra* polyhedra_ = nullptr;
  GlobalIlluminationStats stats_;
  std::vector<Rgb> element_reflectance_;
};

/// Per-face surface properties for the solver from the scene's materials.
std::vector<SurfaceMaterial> surface_materials(const Scene& scene);

/// Per element of `mesh`: the mean reflectance over it (the texture integrated, texture.hpp);
/// empty when every face's reflectance is constant.
std::vector<Rgb> element_reflectances(const Scene& scene, const DiscontinuityMesh& mesh);

/// The scene's light as every shading path builds it (render, the viewer's lit mesh,
/// `penumbra bake`): per light the σ-aspect graph and the traversal of its regions'
/// structures (exact direct light), then, when interreflection is asked for, the meshes and
/// the radiosity solve on them.
struct SceneLight {
  std::unique_ptr<AspectIrradiance> direct;
  std::unique_ptr<GlobalIllumination> interreflection;  ///< null when not asked for or stopped
  double seconds_graph = 0;   ///< the graphs and their traversals
  double seconds_interreflection = 0;  ///< the meshes and the solve
};

/// Graph → traversal → mesh → solve, for `lights` (the ones kept exact; the rest reach the
/// solve through gi->sampled_direct) with the graphs built by `direct`. `gi` null: the
/// graphs only. `proceed`, when given, is asked once the graphs stand; false stops before
/// the solve (a cancelled viewer).
SceneLight light_scene(const Scene& scene, const RayTracer& tracer, const std::vector<AreaLight>& lights,
                       const AspectIrradianceOptions& direct, const GlobalIlluminationParams* gi,
                       const std::function<bool()>& proceed = {});
/// The same for every light of the scene, graphs by the default construction.
inline SceneLight light_scene(const Scene& scene, const RayTracer& tracer, const GlobalIlluminationParams* gi,
                              const std::function<bool()>& proceed = {}) {
  return light_scene(scene, tracer, scene.lights, AspectIrradianceOptions{}, gi, proceed);
}

}  // namespace penumbra
