// The viewer lights a uniform refinement with exact direct light at its vertices plus the
// indirect light of the radiosity solution (what `render --method exact` shades with),
// then merges elements back wherever the light over them is linear to a tolerance (so the
// mesh is fine only near shadows and other changes of the light, which is what the
// rasteriser's time follows). Linear interpolation between vertices blurs shadow
// boundaries a little inside an element; wherever the light is smooth it matches the
// offline renderer to within the interpolation error.
//
// The σ-aspect graph of every light is built here too, for its discontinuity curves (the
// curves overlay), so that the cache holds them and a cached start needs no graph.
#include "penumbra/viewer/lit_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>

#include "penumbra/aspect/aspect_graph.hpp"
#include "penumbra/radiosity/direct_irradiance.hpp"
#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_tracer.hpp"

namespace penumbra {

double resolved_max_edge(const Scene& scene, const LitMeshParams& params) {
  return params.max_edge > 0 ? params.max_edge : scene.mesh.diagonal() / 64.0;
}

namespace {

bool finite(Rgb c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

double max_channel(Rgb c) { return std::max({c.r, c.g, c.b}); }

// Merges the uniform elements where the light is linear (LitMeshParams::tolerance).
void coarsen(const Scene& scene, const LitMeshParams& params, const std::vector<TriangleGrid>& grids, LitMesh& lit) {
  double brightest = 0;
  for (size_t v = 0; v < lit.vertex_count(); ++v) {
    if (scene.material(int(lit.mesh.vertex_face[v])).emissive()) continue;
    brightest = std::max({brightest, max_channel(lit.front[v]), max_channel(lit.back[v])});
  }
  const double tol = params.tolerance, floor = 1e-3 * brightest;
  const std::vector<Rgb>& front = lit.front;
  const std::vector<Rgb>& back = lit.back;
  auto close = [&](const std::vector<Rgb>& L, uint32_t v, uint32_t a, uint32_t b, uint32_t c, double wa, double wb,
                   double wc) {
    const Rgb x = L[v], A = L[a], B = L[b], C = L[c];
    auto ok = [&](double xv, double av, double bv, double cv) {
      return std::fabs(wa * av + wb * bv + wc * cv - xv) <= tol * std::max(std::fabs(xv), floor);
    };
    return ok(x.r, A.r, B.r, C.r) && ok(x.g, A.g, B.g, C.g) && ok(x.b, A.b, B.b, C.b);
  };
  const LinearEnough linear = [&](uint32_t v, uint32_t a, uint32_t b, uint32_t c, double wa, double wb, double wc) {
    return close(front, v, a, b, c, wa, wb, wc) && close(back, v, a, b, c, wa, wb, wc);
  };
  std::vector<uint32_t> kept;
  UniformMesh merged = coarsen_where_linear(lit.mesh, grids, linear, &kept);
  std::vector<Rgb> f(kept.size()), bk(kept.size()), d(kept.size());
  for (size_t v = 0; v < kept.size(); ++v) {
    f[v] = front[kept[v]];
    bk[v] = back[kept[v]];
    d[v] = lit.direct[kept[v]];
  }
  lit.mesh = std::move(merged);
  lit.front = std::move(f);
  lit.back = std::move(bk);
  lit.direct = std::move(d);
}

// The discontinuity curves of every light's σ-aspect graph.
void collect_curves(const AspectIrradiance& graphs, LitMesh& lit) {
  for (size_t k = 0; k < graphs.light_count(); ++k)
    for (const Curve& c : graphs.graph(k).curves()) {
      LitCurve out;
      out.a = c.a;
      out.b = c.b;
      out.light = int32_t(k);
      out.face = c.face;
      out.kind = c.kind;
      out.order = c.order;
      lit.curves.push_back(out);
    }
}

// The discontinuity curves of every light's σ-aspect graph, one graph at a time (when no
// radiosity solution needs the graphs as a whole).
void build_curves(const Scene& scene, const LitMeshParams& params, LitMeshProgress* watcher, LitMesh& lit) {
  const auto start = std::chrono::steady_clock::now();
  const int n = int(scene.lights.size());
  if (watcher) watcher->graphs_total = n;
  Progress bar("σ-aspect graphs: " + std::to_string(n) + " light(s)", n, params.progress && n > 0);
  for (int k = 0; k < n; ++k) {
    if (watcher && watcher->cancel) return;
    try {
      const AspectGraph graph(scene.mesh, scene.lights[size_t(k)].polygon);
      for (const Curve& c : graph.curves()) {
        LitCurve out;
        out.a = c.a;
        out.b = c.b;
        out.light = k;
        out.face = c.face;
        out.kind = c.kind;
        out.order = c.order;
        lit.curves.push_back(out);
      }
    } catch (const std::exception& e) {
      // The light is still right; only this light's curves are missing from the overlay.
      std::fprintf(stderr, "penumbra: warning: σ-aspect graph of light %d failed (%s): no curves for it\n", k,
                   e.what());
    }
    bar.advance();
    if (watcher) ++watcher->graphs_done;
  }
  bar.finish();
  lit.graph_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

LitMesh compute_lit_mesh(const Scene& scene, const LitMeshParams& params, LitMeshProgress* watcher) {
  const auto start = std::chrono::steady_clock::now();
  LitMesh lit;
  lit.max_edge = resolved_max_edge(scene, params);
  std::vector<TriangleGrid> grids;
  lit.mesh = refine_uniformly(scene.mesh, lit.max_edge, params.max_level, params.tolerance > 0 ? &grids : nullptr);
  lit.fine_triangles = lit.triangle_count();
  const size_t nv = lit.vertex_count();
  lit.front.assign(nv, Rgb{});
  lit.back.assign(nv, Rgb{});
  if (watcher) {
    watcher->total = (long long)nv;
    watcher->graphs_total = params.curves ? int(scene.lights.size()) : 0;
  }
  if (watcher && watcher->cancel) return lit;

  // Built once: every light's occluders, preprocessed (aspect/backprojection.hpp).
  const DirectIrradianceOracle oracle(scene.mesh, scene.lights);
  // The indirect light: the σ-aspect graphs (also the curves overlay), the mesh and the
  // radiosity solve, as `render --method exact` has them.
  SceneLight light;
  std::unique_ptr<RayTracer> tracer;
  if (params.bounces != 0 && !scene.lights.empty()) {
    tracer = std::make_unique<RayTracer>(scene.mesh);
    GlobalIlluminationParams gp;
    gp.mesh.max_elements = params.gi_elements;
    gp.solve_elements = params.gi_elements;
    gp.solve.bounces = params.bounces;
    gp.progress = params.progress;
    light = light_scene(scene, *tracer, &gp, [&] {
      if (watcher) watcher->graphs_done = int(scene.lights.size());
      return !(watcher && watcher->cancel);
    });
    lit.graph_seconds = light.seconds_graph;
    if (!light.interreflection) return lit;  // cancelled
    lit.gi_seconds = light.seconds_interreflection;
    lit.gi_elements = light.interreflection->mesh().elements.size();
  }
  const AspectIrradiance* graphs = light.direct.get();
  const GlobalIllumination* gi = light.interreflection.get();
  lit.direct.assign(nv, Rgb{});
  Progress bar("lit mesh: " + std::to_string(nv) + " vertices", (long long)nv, params.progress);
  std::atomic<int> nonfinite{0};
  const double inv_pi = 1.0 / std::numbers::pi;
  // simple_partitioner: chunks of at most 256 vertices (each costs tens of microseconds),
  // so that progress moves smoothly and a cancel takes effect within milliseconds; the
  // default partitioner hands out far larger ranges.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 256), [&](const tbb::blocked_range<size_t>& r) {
    if (watcher && watcher->cancel) return;
    for (size_t v = r.begin(); v < r.end(); ++v) {
      const int f = int(lit.mesh.vertex_face[v]);
      const Face& face = scene.mesh.faces[f];
      const Material& mat = scene.material(f);
      // On the face's plane exactly, as the offline renderer shades (welding moves
      // vertices by up to its tolerance).
      const Vec3 q = lit.mesh.positions[v];
      const Vec3 p = q - (dot(face.normal, q) - face.offset) * face.normal;
      Rgb e = scene.lights.empty() ? Rgb{} : oracle.irradiance(p, face.normal, f);
      if (!finite(e)) { e = {}; ++nonfinite; }
      lit.direct[v] = inv_pi * (mat.reflectance * e);
      if (gi) e += gi->indirect(f, p);
      lit.front[v] = inv_pi * (mat.reflectance * e);
      if (mat.emissive()) lit.front[v] += mat.emission;   // emission leaves the front only
      if (mat.double_sided && !scene.lights.empty()) {
        Rgb eb = oracle.irradiance(p, -face.normal, f);
        if (!finite(eb)) { eb = {}; ++nonfinite; }
        lit.back[v] = inv_pi * (mat.reflectance * eb);
      }
    }
    bar.advance((long long)r.size());
    if (watcher) watcher->done += (long long)r.size();
  }, tbb::simple_partitioner());
  bar.finish();
  lit.nonfinite = nonfinite;
  if (watcher && watcher->cancel) return lit;
  if (params.tolerance > 0) coarsen(scene, params, grids, lit);
  if (params.curves) {
    if (graphs) collect_curves(*graphs, lit);
    else build_curves(scene, params, watcher, lit);
  }
  lit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return lit;
}

}  // namespace penumbra
