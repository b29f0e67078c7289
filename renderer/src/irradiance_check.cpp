#include "penumbra/renderer/irradiance_check.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "penumbra/renderer/monte_carlo.hpp"
#include "penumbra/renderer/surface_points.hpp"

namespace penumbra {

std::vector<CheckPoint> random_check_points(const Scene& scene, int count, uint64_t seed) {
  std::vector<CheckPoint> out;
  for (const SurfacePoint& sp : random_surface_points(scene, count, seed, {.skip_lights = true, .back_sides = false}))
    out.push_back({sp.p, sp.face});
  return out;
}

IrradianceCheck check_irradiance(const Polyhedra& mesh, const std::vector<AreaLight>& lights,
                                 const AspectIrradiance& graph, const std::vector<CheckPoint>& points,
                                 double tolerance) {
  const DirectIrradianceOracle oracle(mesh, lights);
  const size_t L = lights.size();
  IrradianceCheck out;
  out.tolerance = tolerance;
  out.graph.assign(points.size(), std::vector<double>(L, 0.0));
  out.bruteforce = out.graph;
  std::vector<std::vector<double>> full = out.graph, band(points.size(), std::vector<double>(L, 0.0));
  tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
    const Face& f = mesh.faces[points[i].face];
    const Vec3 p = points[i].p - (dot(f.normal, points[i].p) - f.offset) * f.normal;
    for (size_t k = 0; k < L; ++k) {
      out.graph[i][k] = graph.form_factor(k, p, f.normal, points[i].face);
      out.bruteforce[i][k] = oracle.form_factor(k, p, f.normal, points[i].face);
      full[i][k] = oracle.unoccluded_form_factor(k, p, f.normal);
      band[i][k] = graph.graph(k).distance_to_eee_curves(points[i].face, p) <= graph.graph(k).chord_band();
    }
  });
  bool judged = false;
  for (size_t k = 0; k < L; ++k) {
    double largest = 0;
    for (size_t i = 0; i < points.size(); ++i) largest = std::max(largest, full[i][k]);
    for (size_t i = 0; i < points.size(); ++i) {
      // Grazing points (on σ's plane or with σ at their horizon) see almost nothing even
      // unoccluded: their error is measured against 1e-6 of the light's largest F_full.
      const double denominator = std::max(full[i][k], 1e-6 * largest);
      const double diff = std::fabs(out.graph[i][k] - out.bruteforce[i][k]);
      // A non-finite graph value is the worst error there is.
      const double err = !std::isfinite(out.graph[i][k]) ? INFINITY : denominator > 0 ? diff / denominator : diff;
      ++out.points;
      if (band[i][k] != 0) {
        ++out.in_band;
        out.worst_in_band = std::max(out.worst_in_band, err);
        continue;
      }
      if (err > tolerance) ++out.over;
      if (!judged || err > out.worst) {
        judged = true;
        out.worst = err;
        out.worst_point = i;
        out.worst_light = k;
        out.worst_graph = out.graph[i][k];
        out.worst_bruteforce = out.bruteforce[i][k];
        out.worst_full = full[i][k];
      }
    }
  }
  return out;
}

int run_irradiance_check(const Scene& scene, const std::vector<CheckPoint>& points, double tolerance,
                         std::ostream* csv, std::ostream& report) {
  const auto t0 = std::chrono::steady_clock::now();
  const AspectIrradiance graph(scene.mesh, scene.lights);
  const double graph_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const IrradianceCheck c = check_irradiance(scene.mesh, scene.lights, graph, points, tolerance);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char buf[512];
  if (csv) {
    *csv << "x,y,z,face,light,F_graph,F_bruteforce\n";
    for (size_t i = 0; i < points.size(); ++i)
      for (size_t k = 0; k < scene.lights.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%d,%zu,%.17g,%.17g\n", points[i].p.x, points[i].p.y,
                      points[i].p.z, points[i].face, k, c.graph[i][k], c.bruteforce[i][k]);
        *csv << buf;
      }
  }
  std::snprintf(buf, sizeof buf,
                "check: %zu points x %zu lights: %zu within %.3g of the unoccluded form factor, %zu over, %zu in the "
                "chord band (not judged; worst there %.3g); graphs %.2f s, total %.2f s\n",
                points.size(), scene.lights.size(), c.points - c.in_band - c.over, tolerance, c.over, c.in_band,
                c.worst_in_band, graph_s, total_s);
  report << buf;
  if (c.points > c.in_band) {
    const Vec3 p = points[c.worst_point].p;
    std::snprintf(buf, sizeof buf,
                  "check: worst error %.3g at (%.17g, %.17g, %.17g) face %d light %zu: graph F = %.17g, brute force "
                  "F = %.17g, unoccluded F = %.17g\n",
                  c.worst, p.x, p.y, p.z, points[c.worst_point].face, c.worst_light, c.worst_graph,
                  c.worst_bruteforce, c.worst_full);
    report << buf;
  }
  report << (c.ok() ? "check: PASS\n" : "check: FAIL\n");
  return c.ok() ? 0 : 1;
}

}  // namespace penumbra
