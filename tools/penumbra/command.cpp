#include "command.hpp"

#include <tbb/task_arena.h>

#include <cstdio>
#include <map>

#include "penumbra/renderer/gltf_loader.hpp"

namespace penumbra::cli {

void add_scene_argument(CLI::App& cmd, std::string& path) {
  cmd.add_option("SCENE", path, "the scene, glTF 2.0 (.gltf or .glb)")->required()->type_name("");
}

CLI::App* add_scene_command(CLI::App& app, const std::string& name, const std::string& summary, std::string& scene,
                            const std::string& footer) {
  CLI::App* cmd = app.add_subcommand(name, summary);
  cmd->footer(footer);
  add_scene_argument(*cmd, scene);
  return cmd;
}

Scene load_scene(const std::string& path, bool quiet) {
  Scene scene = load_gltf(path);
  if (!quiet)
    for (const auto& w : scene.warnings) std::fprintf(stderr, "penumbra: warning: %s\n", w.c_str());
  return scene;
}

int cores() { return tbb::this_task_arena::max_concurrency(); }

void add_gi_options(CLI::App& cmd, GlobalIlluminationParams& g, const std::string& elements_help) {
  cmd.add_option("--bounces", g.solve.bounces, "indirect bounces: 0 = direct light only, -1 = to convergence\n(default -1)")
      ->type_name("N")
      ->check(CLI::Range(-1, 1000));
  cmd.add_option("--elements", g.mesh.max_elements, "element budget of the shading mesh (default: " + elements_help)
      ->type_name("N")
      ->check(CLI::Range(size_t(10), size_t(10000000)));
  cmd.add_option("--solve-elements", g.solve_elements,
                 "element budget of the mesh the interreflection is solved on\n(default 4000); a finer shading mesh "
                 "gets one final gather")
      ->type_name("N")
      ->check(CLI::Range(size_t(10), size_t(10000000)));
  cmd.add_option("--solve-grade", g.solve_grade_radius,
                 "grade the solve mesh toward concave edges (a box's foot, a room's\ncorner): elements within R x "
                 "sqrt(total face area) of one aim at a\nsize in proportion to that distance, down to half; "
                 "0: off\n(default); 0.034 measured best on the Cornell box")
      ->type_name("R")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--mesh-tolerance", g.mesh.tolerance,
                 "refine the mesh until linear interpolation of the direct light\nis within T of its maximum "
                 "(default 0.005)")
      ->type_name("T")
      ->check(CLI::Range(1e-6, 1.0));
  cmd.add_flag("--uniform-mesh", g.uniform_mesh,
               "a uniform mesh of the same budget instead of the discontinuity\nmesh (for comparison)");
  cmd.add_option("--visibility-samples", g.solve.visibility_samples,
                 "shadow rays per node-element pair in the form factors: 1, 4, 16\n(default 4)")
      ->type_name("N")
      ->check(CLI::IsMember({1, 4, 16}));
  static const std::map<std::string, RadiositySolver> solvers{{"all-pairs", RadiositySolver::all_pairs},
                                                              {"hierarchical", RadiositySolver::hierarchical}};
  cmd.add_option("--solver", g.solve.solver,
                 "interreflection: all-pairs (every node against every element,\ndefault) or hierarchical (links "
                 "refined by an error bound)")
      ->type_name("S")
      ->transform(CLI::CheckedTransformer(solvers));
  cmd.add_option("--link-tolerance", g.solve.link_tolerance,
                 "hierarchical: the power a link may mis-transport, relative to\nthe scene's reflected power "
                 "(default 1e-5)")
      ->type_name("T")
      ->check(CLI::Range(1e-9, 1.0));
  cmd.add_option("--point-gather", g.point_gather_threshold,
                 "hierarchical, one pass: elements whose interpolated indirect light\nmisses a gather at their "
                 "centroid by more than T of the total\nirradiance are shaded by a gather per point (default "
                 "0.01;\n0: everywhere, -1: nowhere)")
      ->type_name("T")
      ->check(CLI::Range(-1.0, 1.0));
}

}  // namespace penumbra::cli
