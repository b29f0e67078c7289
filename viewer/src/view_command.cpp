// `penumbra view`: loads the scene (bad files throw InputError to the tool's main), decides
// where the lit mesh comes from (a bake, the cache or a computation) and runs the window or
// the headless screenshot mode. The command line itself is tools/penumbra/view.cpp.
#include "penumbra/viewer/view_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/lit_gltf.hpp"
#include "penumbra/renderer/lit_ply.hpp"
#include "penumbra/viewer/lit_mesh_cache.hpp"
#include "view_modes.hpp"

namespace penumbra {

std::string view_description() {
  return R"(Opens a window (OpenGL 3.3 core) on the lit mesh of SCENE (.gltf or .glb): every face
refined into elements by midpoint subdivision until their edges are shorter than
--max-edge, the exact direct irradiance E_d computed at each vertex (in parallel, with a
progress bar) plus the indirect irradiance E_i of the radiosity solution (as 'penumbra
render --method exact' computes it), radiance = reflectance × (E_d + E_i) / π (emission on
lights); elements merged back wherever the light over them is linear to --tolerance; the
radiance interpolated linearly
across elements, scaled by 2^exposure and shown in sRGB. The σ-aspect graph of every
light is built too, for its discontinuity curves (key C).

This mesh does not follow the discontinuity curves, so a shadow boundary blurs a little
inside an element; '--lit LIT.ply' shows a baked discontinuity mesh ('penumbra bake')
instead, exactly as baked.

The view starts at the scene's camera (or a default one framing the scene) with the
offline renderer's projection: at exposure 0 a pixel where the light is smooth shows
what 'penumbra render ... --png' writes there.)";
}

std::string overlay_option_help() {
  std::string s = "overlays shown at start, comma-separated (default none):";
  for (const OverlayInfo& info : overlay_table()) {
    char line[160];
    std::snprintf(line, sizeof line, "\n  %-10s %s", info.name, info.help);
    s += line;
  }
  return s;
}

std::string view_controls_help() {
  std::string s = R"(mouse:
  left drag               orbit about the target (a turntable about +Y, glTF's up)
  right or middle drag    pan (also shift + left drag)
  wheel                   zoom toward the target
  left click              pick: prints the face id, material and area on standard output
                          and shows them in the window title

keys:
)";
  for (const OverlayInfo& info : overlay_table()) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-23s %s (toggle)\n", info.key, info.help);
    s += line;
  }
  s += R"(  1                       shading: lit (the lit mesh's radiance)
  2                       shading: direct light only (the lit mesh without its indirect
                          light)
  3                       shading: reflectance (the materials' diffuse colour, unlit)
  4                       shading: flat, one colour per face id
  +, -                    exposure up / down by half a stop ('=' and the keypad work too)
  0                       exposure back to 0
  R                       reset the camera to the start view
  P, F12                  save a screenshot, penumbra-SCENE-NNN.png (sRGB), in the current
                          directory
  H                       print this help on standard output
  Esc, Q                  quit

curves (key C, --overlay curves): every discontinuity curve of every light's σ-aspect
graph, coloured by order:
  D0 (a jump in value)               magenta (255, 0, 255)
  D1 (a jump in first derivative)    orange  (255, 128, 0)
  D2 (a jump in second derivative)   green   (0, 255, 0)
EV curves (a light or scene vertex and an edge) are solid; EEE curves (three edges) are
dashed and halfway to white: (255, 128, 255), (255, 192, 128), (128, 255, 128).

The window title shows the scene, the triangle and vertex counts, the frame time (ms to
draw a frame to completion, one frame timed every half second) and the frames per second
shown (vsync caps them at the display's refresh), the shading, the exposure and the picked
face.

exit status: 0 on success; 1 for a bad scene, no display or no OpenGL 3.3; 2 for a usage
error.
)";
  return s;
}

namespace {

// A baked lit mesh (penumbra bake) as the viewer's LitMesh: vertices and elements grouped
// by face, as UniformMesh keeps them.
LitMesh lit_mesh_from_ply(const Scene& scene, const std::string& path) {
  const LitPly ply = read_lit_mesh(path);  // .glb or PLY
  const size_t faces = scene.mesh.faces.size();
  for (size_t v = 0; v < ply.face.size(); ++v)
    if (ply.face[v] < 0 || size_t(ply.face[v]) >= faces)
      throw InputError(path + ": vertex " + std::to_string(v) + " is on face " + std::to_string(ply.face[v]) +
                       ", but " + scene.path + " has " + std::to_string(faces) +
                       " faces: the file was baked from another scene");
  for (size_t t = 0; t < ply.triangles.size(); ++t) {
    const auto& tri = ply.triangles[t];
    if (ply.face[tri[0]] != ply.face[tri[1]] || ply.face[tri[0]] != ply.face[tri[2]])
      throw InputError(path + ": element " + std::to_string(t) + " spans several faces");
  }
  LitMesh lit;
  UniformMesh& m = lit.mesh;
  std::vector<uint32_t> order(ply.positions.size()), renumber(ply.positions.size());
  for (uint32_t v = 0; v < order.size(); ++v) order[v] = v;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return ply.face[a] < ply.face[b]; });
  m.face_first_vertex.assign(faces + 1, 0);
  for (uint32_t i = 0; i < order.size(); ++i) {
    const uint32_t v = order[i];
    renumber[v] = i;
    m.positions.push_back(ply.positions[v]);
    m.vertex_face.push_back(uint32_t(ply.face[v]));
    lit.front.push_back(ply.radiance[v]);
    ++m.face_first_vertex[size_t(ply.face[v]) + 1];
  }
  std::vector<size_t> tri_order(ply.triangles.size());
  for (size_t t = 0; t < tri_order.size(); ++t) tri_order[t] = t;
  std::stable_sort(tri_order.begin(), tri_order.end(), [&](size_t a, size_t b) {
    return ply.face[ply.triangles[a][0]] < ply.face[ply.triangles[b][0]];
  });
  m.face_first_triangle.assign(faces + 1, 0);
  for (size_t t : tri_order) {
    const auto& tri = ply.triangles[t];
    m.triangles.push_back({renumber[tri[0]], renumber[tri[1]], renumber[tri[2]]});
    ++m.face_first_triangle[size_t(ply.face[tri[0]]) + 1];
  }
  for (size_t f = 0; f < faces; ++f) {
    m.face_first_vertex[f + 1] += m.face_first_vertex[f];
    m.face_first_triangle[f + 1] += m.face_first_triangle[f];
  }
  m.face_level.assign(faces, 0);
  lit.back.assign(m.positions.size(), Rgb{});
  lit.direct = lit.front;   // the bake stores the total only
  lit.fine_triangles = m.triangles.size();
  return lit;
}

// The lit mesh: a baked file, or from the cache when it is valid, else computed (and
// written to the cache).
LitMesh obtain_lit_mesh(const Scene& scene, const ViewOptions& o, LitMeshProgress* progress) {
  const auto start = std::chrono::steady_clock::now();
  if (!o.lit.empty()) {
    LitMesh lit = lit_mesh_from_ply(scene, o.lit);
    if (!o.quiet)
      std::fprintf(stderr, "penumbra: view: lit mesh baked in %s: %zu triangles, %zu vertices (%.3f s)\n",
                   o.lit.c_str(), lit.triangle_count(), lit.vertex_count(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return lit;
  }
  LitMeshCacheKey key;
  if (!o.cache.empty()) {
    key = lit_mesh_cache_key(scene, o.mesh);
    LitMesh cached;
    std::string why;
    const CacheStatus status = load_lit_mesh_cache(o.cache, key, cached, &why);
    if (status == CacheStatus::loaded) {
      if (!o.quiet)
        std::fprintf(stderr,
                     "penumbra: view: lit mesh from cache %s: %zu triangles, %zu vertices, %zu curves (%.3f s)\n",
                     o.cache.c_str(), cached.triangle_count(), cached.vertex_count(), cached.curves.size(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      return cached;
    }
    if (status != CacheStatus::missing)
      std::fprintf(stderr, "penumbra: view: cache %s is %s (%s): recomputing\n", o.cache.c_str(), to_string(status),
                   why.c_str());
  }
  LitMesh lit = compute_lit_mesh(scene, o.mesh, progress);
  if (progress && progress->cancel) return lit;   // incomplete: never cached
  if (!o.quiet) {
    std::fprintf(stderr,
                 "penumbra: view: lit mesh: %zu triangles (%zu before merging where the light is linear to %g), "
                 "%zu vertices, max edge %.4g (%s), in %.3f s\n",
                 lit.triangle_count(), lit.fine_triangles, o.mesh.tolerance, lit.vertex_count(), lit.max_edge,
                 o.mesh.max_edge > 0 ? "--max-edge" : "diagonal / 64", lit.seconds);
    if (o.mesh.curves)
      std::fprintf(stderr, "penumbra: view: %zu discontinuity curves of %zu σ-aspect graph(s) in %.3f s\n",
                   lit.curves.size(), scene.lights.size(), lit.graph_seconds);
    if (lit.gi_elements)
      std::fprintf(stderr, "penumbra: view: indirect light from a radiosity solution on %zu elements in %.3f s\n",
                   lit.gi_elements, lit.gi_seconds);
  }
  if (lit.mesh.capped_faces)
    std::fprintf(stderr, "penumbra: warning: %d face(s) reached %d subdivision levels with edges still longer than %g\n",
                 lit.mesh.capped_faces, o.mesh.max_level, lit.max_edge);
  if (lit.nonfinite)
    std::fprintf(stderr, "penumbra: warning: %d vertex irradiance value(s) were not finite and were set to 0\n",
                 lit.nonfinite);
  if (!o.cache.empty()) {
    try {
      save_lit_mesh_cache(o.cache, key, lit);
      if (!o.quiet) std::fprintf(stderr, "penumbra: view: wrote cache %s\n", o.cache.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "penumbra: warning: %s\n", e.what());
    }
  }
  return lit;
}

}  // namespace

int run_view(ViewOptions o) {
  const bool headless = !o.screenshot.empty();
  if (o.width == 0) {
    o.width = headless ? 512 : 1280;
    o.height = headless ? 512 : 720;
  }
  o.mesh.progress = !o.quiet;
  const auto start = std::chrono::steady_clock::now();
  const Scene scene = load_gltf(o.scene_path);
  o.scene_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.quiet) {
    for (const auto& w : scene.warnings) std::fprintf(stderr, "penumbra: warning: %s\n", w.c_str());
    if (scene.lights.empty())
      std::fprintf(stderr, "penumbra: warning: %s has no emissive material: lit shading is black (try --shading "
                           "reflectance, or key 3)\n",
                   o.scene_path.c_str());
  }
  if (!o.mesh.curves && o.settings.overlays[size_t(Overlay::curves)])
    std::fprintf(stderr, "penumbra: warning: --overlay curves with --no-curves: there are no curves to show\n");
  const LitMeshSource source = [&](LitMeshProgress* p) { return obtain_lit_mesh(scene, o, p); };
  return o.screenshot.empty() ? run_interactive(o, scene, source) : run_headless(o, scene, source);
}

}  // namespace penumbra
