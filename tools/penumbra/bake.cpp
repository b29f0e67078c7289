// `penumbra bake SCENE -o LIT.ply|LIT.glb`: the radiosity solution on the discontinuity mesh
// as a PLY with vertex colours, or as glTF binary for engines.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/lit_gltf.hpp"
#include "penumbra/renderer/lit_ply.hpp"
#include "penumbra/renderer/ray_tracer.hpp"

namespace penumbra::cli {
namespace {

struct BakeOptions {
  std::string scene, output;
  bool quiet = false;
  /// The command line's defaults: 20000 baked elements, mesh tolerance 0.005.
  GlobalIlluminationParams gi = gi_params(20000, 0.005);
};

int run(const BakeOptions& o) {
  GlobalIlluminationParams gp = o.gi;
  gp.progress = !o.quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_scene(o.scene, o.quiet);
  if (scene.lights.empty()) throw InputError(o.scene + ": the scene has no emissive material, so nothing is lit");
  const RayTracer tracer(scene.mesh);
  const SceneLight light = light_scene(scene, tracer, &gp);
  const double graph_s = light.seconds_graph;
  const GlobalIllumination& gi = *light.interreflection;
  const DiscontinuityMesh& dm = gi.mesh();
  LitPly lit;
  lit.comments.push_back("penumbra bake " + o.scene);
  lit.comments.push_back(std::to_string(dm.elements.size()) + " elements, " + std::to_string(dm.nodes.size()) +
                         " nodes, " + (gp.uniform_mesh ? "uniform" : "discontinuity") + " mesh, bounces " +
                         (gp.solve.bounces < 0 ? std::string("to convergence") : std::to_string(gp.solve.bounces)));
  for (size_t v = 0; v < dm.nodes.size(); ++v) {
    const int f = dm.nodes[v].face;
    lit.positions.push_back(dm.nodes[v].position);
    lit.normals.push_back(scene.mesh.faces[f].normal);
    lit.radiance.push_back((1.0 / M_PI) * gi.solution().radiosity[v]);
    lit.face.push_back(f);
  }
  for (const MeshElement& e : dm.elements) lit.triangles.push_back(e.nodes);
  if (o.output.size() >= 4 && o.output.compare(o.output.size() - 4, 4, ".glb") == 0)
    write_lit_glb(o.output, lit);  // glTF binary for engines
  else
    write_lit_ply(o.output, lit);
  if (!o.quiet) {
    const GlobalIlluminationStats& st = gi.stats();
    std::fprintf(stderr,
                 "penumbra: %s: %zu elements, %zu nodes (%zu duplicated across D0 curves)\n"
                 "  graph %.3f s, meshes %.3f s; solved on %zu elements: direct at nodes %.3f s, form factors %.3f s "
                 "(%lld pairs kept, %lld shadow rays, %.1f MB), %d sweeps %.3f s (residual %.1e); final gather "
                 "%.3f s\n"
                 "  power emitted %.4g, absorbed %.4g (green channel), total %.3f s\n",
                 o.output.c_str(), dm.elements.size(), dm.nodes.size(), st.mesh.d0_duplicated_nodes, graph_s,
                 st.seconds_mesh, st.two_pass ? st.solve_mesh.elements : st.mesh.elements, st.solve.seconds_direct,
                 st.solve.seconds_form_factors, st.solve.pairs_kept, st.solve.shadow_rays, st.solve.matrix_bytes / 1e6,
                 st.solve.iterations, st.solve.seconds_solve, st.solve.residual, st.seconds_final_gather,
                 st.solve.emitted_power.g, st.solve.absorbed_power.g,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

}  // namespace

Command add_bake(CLI::App& app) {
  auto o = std::make_shared<BakeOptions>();
  CLI::App* cmd = add_scene_command(
      app, "bake", "the radiosity solution on the discontinuity mesh, as a PLY\nwith vertex colours (any viewer; "
          "'penumbra view --lit') or glTF\nbinary (.glb: engines; COLOR_0 linear, KHR_materials_unlit)", o->scene,
      R"(Computes the σ-aspect graph of every light, the discontinuity mesh of every face, the exact
direct light at its nodes and the diffuse interreflection (radiosity/README.md), and writes
the lit mesh as ASCII PLY: per vertex its position, normal, sRGB colour (clamped, no tone
mapping), linear radiance and face; per element three vertex indices. Vertices are
duplicated across contact (D0) curves so shadows stay sharp with per-vertex colours.
With a .glb name it writes glTF 2.0 binary instead (renderer/lit_gltf.hpp): the same mesh
as triangles, COLOR_0 the linear radiance clamped to [0, 1], KHR_materials_unlit, the
unclamped radiance and the face in _RADIANCE and _FACE.
'penumbra view SCENE --lit LIT.ply' (or LIT.glb) shows the file without recomputing.)");
  cmd->add_option("-o,--output", o->output, "output file (required)")->required()->type_name("LIT.ply|LIT.glb");
  add_gi_options(*cmd, o->gi, "20000;\nthe baked mesh gets one final gather from the solve)");
  cmd->add_flag("--quiet", o->quiet, "no progress bar or statistics");
  return {cmd, [o] { return run(*o); }};
}

}  // namespace penumbra::cli
