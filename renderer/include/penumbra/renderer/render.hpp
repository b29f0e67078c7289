// Offline rendering: camera rays through Embree, stratified pixel samples with a box
// filter, pixel = emitted radiance where a light is seen, plus reflectance × E / π where
// E is the irradiance, by one of the methods below.
#pragma once
#include <string>
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/sweep.hpp"
#include "penumbra/radiosity/radiosity_solver.hpp"
#include "penumbra/renderer/image_io.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// Direct light only (`penumbra irradiance`): exact by brute force, through the σ-aspect
/// graph, or Monte Carlo light samples.
enum class DirectMethod { bruteforce, mc, aspect };
const char* to_string(DirectMethod m);
bool parse_direct_method(const std::string& s, DirectMethod& out);

/// What a render computes per camera sample:
/// - exact: direct light exact at the sample (σ-aspect graph), indirect interpolated from
///   the radiosity solution on the discontinuity mesh — shadow edges exact at any size;
/// - radiosity: the radiosity solution alone, interpolated (what a bake holds);
/// - mc: a Monte Carlo path tracer (next-event estimation on σ), the reference;
/// - aspect, bruteforce: exact direct light only (no interreflection), through the graph
///   or by the per-point oracle.
enum class RenderMethod { exact, radiosity, mc, aspect, bruteforce };
const char* to_string(RenderMethod m);
bool parse_render_method(const std::string& s, RenderMethod& out);

struct RenderParams {
  int width = 256;
  int height = 0;              ///< 0: from the camera's aspect ratio, else square
  int spp = 4;                 ///< samples per pixel (stratified)
  RenderMethod method = RenderMethod::exact;
  Construction construction = Construction::reference;  ///< of the σ-aspect graphs (aspect/sweep.hpp)
  int bounces = -1;            ///< indirect bounces: -1 to convergence, 0 direct only
  int light_samples = 1;       ///< mc: light samples per light at every path vertex
  /// exact/radiosity: element budget of the shading mesh; 0: 4000 for exact (the mesh only
  /// carries the smooth indirect light there), 20000 for radiosity (it carries everything)
  size_t elements = 0;
  size_t solve_elements = 4000;///< exact/radiosity: budget of the mesh the interreflection is solved on
  double mesh_tolerance = 0.005;///< exact/radiosity: refinement tolerance (relative light error)
  bool uniform_mesh = false;   ///< exact/radiosity: a uniform mesh instead (for comparison)
  int visibility_samples = 4;  ///< exact/radiosity: shadow rays per node–element pair
  RadiositySolver solver = RadiositySolver::all_pairs;  ///< exact/radiosity: how the gather is carried
  double link_tolerance = 1e-5;  ///< hierarchical: RadiosityParams::link_tolerance
  double point_gather_threshold = 1e-2;  ///< hierarchical: GlobalIlluminationParams::point_gather_threshold
  uint64_t seed = 1;
  bool progress = true;
  /// exact/radiosity/aspect: the N most powerful lights exact through their graphs, the rest
  /// sampled (light_split.hpp); -1: all up to kDefaultExactLights
  int exact_lights = -1;
  int sampled_light_samples = 16; ///< stratified samples per sampled light per shading point
};

struct RenderStats {
  double seconds = 0;
  long long camera_rays = 0;
  long long shading_points = 0;
  long long shadow_rays = 0;
  BackprojectionStats backprojection;
  double seconds_graph = 0;     ///< building the σ-aspect graphs (methods exact, radiosity, aspect)
  size_t regions = 0, curves = 0;
  double seconds_mesh = 0, seconds_solve = 0;  ///< exact, radiosity: meshing; direct at nodes + form factors + sweeps
  size_t elements = 0, nodes = 0;
  size_t solve_elements = 0;   ///< two passes: the elements solved on (0: one pass)
  int iterations = 0;
  double residual = 0;
  int lights_exact = 0, lights_sampled = 0;   ///< through graphs / by next-event estimation
  double exact_power_fraction = 1;            ///< of the emitted power handled exactly
  int sampled_light_samples = 0;
  /// The sampled lights' standard error over the image: √(Σ pixel variance / Σ pixel²), luminance.
  double sampled_error = 0;
  Rgb emitted_power, absorbed_power;
  size_t point_gather_elements = 0;            ///< hierarchical: elements shaded by a gather per point
  long long links = 0;                         ///< hierarchical: links (all-pairs: matrix entries)
  long long paths = 0, path_rays = 0;          ///< mc
};

/// Renders the scene. Throws InputError if the scene has no light.
Image render(const Scene& scene, const RenderParams& params, RenderStats* stats = nullptr);

}  // namespace penumbra
