// `penumbra view`: the command line of the viewer. Parses the options, loads the scene
// (bad files throw InputError to the tool's main), decides where the lit mesh comes from
// (cache or computation) and runs the window or the headless screenshot mode.
#include "penumbra/viewer/view_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/renderer/input_error.hpp"
#include "penumbra/renderer/lit_gltf.hpp"
#include "penumbra/renderer/lit_ply.hpp"
#include "penumbra/viewer/lit_mesh_cache.hpp"
#include "view_modes.hpp"

namespace penumbra {

std::string view_usage() {
  std::string s = R"(usage: penumbra view SCENE [options]

Opens a window (OpenGL 3.3 core) on the lit mesh of SCENE (.gltf or .glb): every face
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
what 'penumbra render ... --png' writes there.

options:
  --max-edge L            element edges shorter than L, in scene units
                          (default: the scene's bounding-box diagonal / 64)
  --tolerance T           merge elements back where the radiance interpolated over the larger
                          element is within T × the exact value (relative, per channel) at
                          every vertex of the uniform refinement it covers (default 0.005;
                          0: keep the uniform mesh)
  --no-curves             do not build the σ-aspect graphs (the curves overlay stays empty):
                          for scenes whose graph takes long (skew_bars: ~20 s); with
                          --bounces 0 only
  --bounces N             indirect bounces of the radiosity solution: -1 to convergence
                          (default), 0 = direct light only (no radiosity solve)
  --gi-elements N         element budget of the radiosity solve (default 4000)
  --lit LIT.ply|LIT.glb   show this baked lit mesh ('penumbra bake SCENE -o LIT.ply')
                          instead of computing one: no graph, no solve, no curves
  --cache FILE            reuse the lit mesh (and the curves) in FILE when it matches the scene
                          file (size and modification time) and the options; otherwise
                          compute it and write FILE
  --size WxH              window size (default 1280x720), or screenshot size (default 512x512)
  --shading MODE          lit (default), direct, reflectance or flat (as keys 1-4)
  --exposure STOPS        radiance × 2^STOPS before the sRGB encoding (default 0)
  --overlay LIST          overlays shown at start, comma-separated (default none):
)";
  for (const OverlayInfo& info : overlay_table()) {
    char line[160];
    std::snprintf(line, sizeof line, "                            %-10s %s\n", info.name, info.help);
    s += line;
  }
  s += R"(  --screenshot OUT.png    headless: render offscreen (an invisible window's context and a
                          framebuffer object), write OUT.png (8-bit sRGB), print the mean frame
                          time on stderr and exit; no input is read. It still needs a display
                          server: on a machine without one, run it under 'xvfb-run -a'
  --frames N              with --screenshot: frames to draw and time (default 1); in a window:
                          close after N frames (default: run until closed)
  --quiet                 no progress bar or statistics
  -h, --help              this text

mouse:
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
  2                       shading: direct light only; the same as lit for now (no indirect
                          light until the radiosity solver lands)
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

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "penumbra: %s\n\n%s", msg.c_str(), view_usage().c_str());
  std::exit(2);
}

double number_option(const std::string& name, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != 0 || !std::isfinite(v)) usage_error(name + " must be a number, not '" + value + "'");
  return v;
}

int int_option(const std::string& name, const std::string& value, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != 0 || v < lo || v > hi)
    usage_error(name + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" +
                value + "'");
  return int(v);
}

void parse_size(const std::string& value, int& w, int& h) {
  const auto x = value.find('x');
  if (x == std::string::npos) usage_error("--size must be WxH (e.g. 1280x720), not '" + value + "'");
  w = int_option("--size width", value.substr(0, x), 1, 16384);
  h = int_option("--size height", value.substr(x + 1), 1, 16384);
}

ViewOptions parse_options(int argc, char** argv) {
  // name → takes a value
  static const std::map<std::string, bool> known = {
      {"--screenshot", true}, {"--frames", true}, {"--size", true},     {"--overlay", true}, {"--exposure", true},
      {"--shading", true},    {"--max-edge", true}, {"--cache", true},  {"--quiet", false},
      {"--tolerance", true},  {"--no-curves", false}, {"--bounces", true}, {"--gi-elements", true},
      {"--lit", true}};
  ViewOptions o;
  std::vector<std::string> positional;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-h" || s == "--help") {
      std::fputs(view_usage().c_str(), stdout);
      std::exit(0);
    }
    if (s.rfind("--", 0) != 0) {
      positional.push_back(s);
      continue;
    }
    std::string value;
    const auto eq = s.find('=');
    if (eq != std::string::npos) {
      value = s.substr(eq + 1);
      s = s.substr(0, eq);
    }
    const auto it = known.find(s);
    if (it == known.end()) usage_error("unknown option '" + s + "'");
    if (it->second && eq == std::string::npos) {
      if (i + 1 >= argc) usage_error("option '" + s + "' needs a value");
      value = argv[++i];
    }
    if (s == "--screenshot") {
      if (value.empty()) usage_error("--screenshot needs a file name");
      o.screenshot = value;
    } else if (s == "--frames") {
      o.frames = int_option(s, value, 1, 1000000);
    } else if (s == "--size") {
      parse_size(value, o.width, o.height);
    } else if (s == "--overlay") {
      std::string bad;
      if (!parse_overlay_list(value, o.settings.overlays, bad)) {
        std::string names;
        for (const OverlayInfo& info : overlay_table()) names += std::string(names.empty() ? "" : ", ") + info.name;
        usage_error("unknown overlay '" + bad + "' (" + names + ")");
      }
    } else if (s == "--exposure") {
      o.settings.exposure = number_option(s, value);
    } else if (s == "--shading") {
      if (!parse_shading(value, o.settings.shading))
        usage_error("unknown --shading '" + value + "' (lit, direct, reflectance or flat)");
    } else if (s == "--max-edge") {
      o.mesh.max_edge = number_option(s, value);
      if (!(o.mesh.max_edge > 0)) usage_error("--max-edge must be positive");
    } else if (s == "--tolerance") {
      o.mesh.tolerance = number_option(s, value);
      if (!(o.mesh.tolerance >= 0)) usage_error("--tolerance must be zero or positive");
    } else if (s == "--cache") {
      if (value.empty()) usage_error("--cache needs a file name");
      o.cache = value;
    } else if (s == "--no-curves") {
      o.mesh.curves = false;
    } else if (s == "--bounces") {
      o.mesh.bounces = int_option(s, value, -1, 1000);
    } else if (s == "--gi-elements") {
      o.mesh.gi_elements = size_t(int_option(s, value, 10, 10000000));
    } else if (s == "--lit") {
      if (value.empty()) usage_error("--lit needs a file name");
      o.lit = value;
    } else if (s == "--quiet") {
      o.quiet = true;
    }
  }
  if (positional.size() != 1) usage_error(positional.empty() ? "missing SCENE" : "expected one SCENE");
  o.scene_path = positional[0];
  const bool headless = !o.screenshot.empty();
  if (o.width == 0) {
    o.width = headless ? 512 : 1280;
    o.height = headless ? 512 : 720;
  }
  o.mesh.progress = !o.quiet;
  return o;
}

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

int run_view_command(int argc, char** argv) {
  ViewOptions o = parse_options(argc, argv);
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
