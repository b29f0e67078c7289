#include "penumbra/renderer/global_illumination.hpp"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>

#include "penumbra/radiosity/contact_curves.hpp"
#include "penumbra/renderer/progress.hpp"
#include "penumbra/renderer/ray_visibility.hpp"
#include "penumbra/renderer/texture.hpp"

namespace penumbra {

std::vector<SurfaceMaterial> surface_materials(const Scene& scene) {
  std::vector<SurfaceMaterial> m;
  m.reserve(scene.mesh.faces.size());
  for (int f = 0; f < int(scene.mesh.faces.size()); ++f)
    m.push_back({scene.material(f).reflectance, scene.material(f).emission});
  return m;
}

std::vector<Rgb> element_reflectances(const Scene& scene, const DiscontinuityMesh& mesh) {
  bool varies = false;
  for (int f = 0; f < int(scene.mesh.faces.size()) && !varies; ++f) varies = reflectance_varies(scene, f);
  if (!varies) return {};
  std::vector<Rgb> rho(mesh.elements.size());
  tbb::parallel_for(size_t(0), mesh.elements.size(), [&](size_t e) {
    const MeshElement& el = mesh.elements[e];
    rho[e] = reflectance_varies(scene, el.face)
                 ? mean_reflectance(scene, el.face,
                                    {mesh.nodes[el.nodes[0]].position, mesh.nodes[el.nodes[1]].position,
                                     mesh.nodes[el.nodes[2]].position})
                 : scene.material(el.face).reflectance;
  });
  return rho;
}

GlobalIllumination::~GlobalIllumination() = default;

GlobalIllumination::GlobalIllumination(const Scene& scene, const RayTracer& tracer, const AspectIrradiance& direct,
                                       const GlobalIlluminationParams& params) {
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Curve> curves;
  for (size_t k = 0; k < direct.light_count(); ++k)
    curves.insert(curves.end(), direct.graph(k).curves().begin(), direct.graph(k).curves().end());
  const std::vector<Curve> contacts = contact_curves(scene.mesh);
  curves.insert(curves.end(), contacts.begin(), contacts.end());
  // The mesh the interreflection is solved on. Indirect light is smooth except where
  // surfaces touch (D0: a box on the floor, a light under the ceiling), so it conforms to
  // the D0 curves only and spreads its budget evenly — longest elements split first — rather
  // than into the direct light's penumbrae, which the shading takes exactly anyway
  // (Cornell box, 4,000 elements, RMS image error against the path tracer: 4.4% with the
  // direct light's refinement, 1.7% this way; the reference's own noise is 1.4%). It can be
  // graded toward the concave edges (solve_grade_radius), where the indirect light varies fastest.
  std::vector<Curve> d0;
  for (const Curve& c : curves)
    if (c.order == Order::d0) d0.push_back(c);
  auto build_solve = [&](size_t budget) {
    if (params.uniform_mesh) return build_uniform_mesh(scene.mesh, budget);
    MeshParams mp = params.mesh;
    mp.max_elements = budget;
    mp.base_budget = 1.0;
    mp.base_edge = 1e-4;  // below any element: the budget stops the even splitting
    mp.grade_radius = params.solve_grade_radius;
    mp.grade_floor = params.solve_grade_floor;
    return build_discontinuity_mesh(scene.mesh, d0, {}, mp);
  };
  const bool two_pass = params.mesh.max_elements > params.solve_elements;
  stats_.two_pass = two_pass;
  const size_t solve_budget = two_pass ? params.solve_elements : params.mesh.max_elements;
  solve_mesh_ = build_solve(solve_budget);
  if (!params.uniform_mesh && solve_mesh_.elements.size() > 2 * solve_budget) {
    // The contacts alone exceed the budget many times over: no constraints then.
    solve_mesh_ = build_uniform_mesh(scene.mesh, solve_budget);
    stats_.solve_constraints = "none (uniform)";
  }
  if (two_pass) {
    // The shading mesh follows every curve, refined by the luminance of the exact direct light.
    auto light = [&](int face, Vec3 p) {
      const Rgb e = direct.irradiance(p, scene.mesh.faces[face].normal, face);
      return 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b;
    };
    mesh_ = params.uniform_mesh ? build_uniform_mesh(scene.mesh, params.mesh.max_elements)
                                : build_discontinuity_mesh(scene.mesh, curves, light, params.mesh);
  }
  stats_.seconds_mesh = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stats_.solve_mesh = solve_mesh_.stats;

  RadiosityParams solve = params.solve;
  const std::vector<SurfaceMaterial> materials = surface_materials(scene);
  for (const SurfaceMaterial& m : materials) face_reflectance_.push_back(m.reflectance);
  // A textured (or vertex-coloured) face reflects with each element's mean reflectance.
  const std::vector<Rgb> solve_rho = element_reflectances(scene, solve_mesh_);
  const RayVisibility visibility(tracer);
  auto direct_at = [&](int face, Vec3 p, Vec3 n) {
    Rgb e = direct.irradiance(p, n, face);
    if (params.sampled_direct) e += params.sampled_direct(face, p, n);
    return e;
  };
  {
    Progress progress("radiosity form factors", (long long)solve_mesh_.nodes.size(),
                      params.progress && solve.bounces != 0);
    solve.progress = [&](long long nodes) { progress.advance(nodes); };
    if (solve.solver == RadiositySolver::hierarchical) {
      hierarchical_ = std::make_unique<HierarchicalState>();
      solution_ = solve_hierarchical(scene.mesh, materials, solve_mesh_, direct_at, visibility, solve,
                                     hierarchical_.get(), solve_rho);
    } else {
      solution_ = solve_radiosity(scene.mesh, materials, solve_mesh_, direct_at, visibility, solve, solve_rho);
    }
    progress.finish();
  }
  stats_.solve = solution_.stats;
  if (!two_pass) {
    mesh_ = std::move(solve_mesh_);
    solve_mesh_ = {};
    element_reflectance_ = solve_rho;
  } else {
    element_reflectance_ = element_reflectances(scene, mesh_);
    const std::vector<Rgb> fine_rho =
        element_reflectance_.empty() ? std::vector<Rgb>{} : node_reflectance(mesh_, element_reflectance_);
    // The shading mesh: exact direct light at its nodes, indirect by one gather from the
    // solution, then B = π·Le + ρ·(E_d + E_i).
    t0 = std::chrono::steady_clock::now();
    RadiositySolution fine;
    const std::vector<Vec3> points = node_evaluation_points(mesh_);
    fine.direct.resize(mesh_.nodes.size());
    tbb::parallel_for(size_t(0), mesh_.nodes.size(), [&](size_t v) {
      const int f = mesh_.nodes[v].face;
      fine.direct[v] = direct_at(f, points[v], scene.mesh.faces[f].normal);
    });
    if (solve.bounces != 0) {
      Progress progress("radiosity final gather", (long long)mesh_.nodes.size(), params.progress);
      solve.progress = [&](long long nodes) { progress.advance(nodes); };
      if (hierarchical_) {
        // Each shading node gathers through the links of the solve mesh's element it lies in.
        const MeshLocator solve_locator(scene.mesh, solve_mesh_);
        const std::vector<Vec3> gather_points = indirect_evaluation_points(scene.mesh, mesh_);
        fine.indirect.assign(mesh_.nodes.size(), Rgb{});
        tbb::parallel_for(size_t(0), mesh_.nodes.size(), [&](size_t v) {
          const int f = mesh_.nodes[v].face;
          std::array<double, 3> b;
          const int e = solve_locator.locate(f, gather_points[v], b);
          if (e >= 0)
            fine.indirect[v] = gather_at(*hierarchical_, solve_mesh_, e, gather_points[v], scene.mesh.faces[f].normal);
        });
      } else {
        fine.indirect = gather_indirect(scene.mesh, materials, solve_mesh_, solution_, mesh_, visibility, solve);
      }
      progress.finish();
    } else {
      fine.indirect.assign(mesh_.nodes.size(), Rgb{});
    }
    fine.radiosity.resize(mesh_.nodes.size());
    for (size_t v = 0; v < mesh_.nodes.size(); ++v) {
      const SurfaceMaterial& m = materials[mesh_.nodes[v].face];
      const Rgb rho = fine_rho.empty() ? m.reflectance : fine_rho[v];
      fine.radiosity[v] = M_PI * m.emission + rho * (fine.direct[v] + fine.indirect[v]);
    }
    fine.stats = solution_.stats;
    solution_ = std::move(fine);
    stats_.seconds_final_gather = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  stats_.mesh = mesh_.stats;
  locator_ = std::make_unique<MeshLocator>(scene.mesh, mesh_);
  polyhedra_ = &scene.mesh;
  if (hierarchical_ && !two_pass && params.point_gather_threshold >= 0 && solve.bounces != 0) {
    // Where linear interpolation of the indirect light is worst (contacts, concave corners:
    // it varies fastest there), shade by a final gather per point. The test: the gather at
    // the element's centroid against the interpolant there, relative to the total
    // irradiance (what the pixel shows).
    t0 = std::chrono::steady_clock::now();
    point_gather_.assign(mesh_.elements.size(), 0);
    auto lum = [](Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; };
    tbb::parallel_for(size_t(0), mesh_.elements.size(), [&](size_t e) {
      const MeshElement& el = mesh_.elements[e];
      const Vec3 c = element_centroid(mesh_, el);
      const std::array<double, 3> third{1.0 / 3, 1.0 / 3, 1.0 / 3};
      const double interpolated = lum(RadiositySolution::interpolate(solution_.indirect, el, third));
      const double gathered = lum(gather_at(*hierarchical_, mesh_, int(e), c, scene.mesh.faces[el.face].normal));
      const double total = lum(RadiositySolution::interpolate(solution_.direct, el, third)) + gathered;
      point_gather_[e] = std::fabs(interpolated - gathered) > params.point_gather_threshold * total;
    });
    for (char f : point_gather_) stats_.point_gather_elements += f;
    stats_.seconds_point_gather_test = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

SceneLight light_scene(const Scene& scene, const RayTracer& tracer, const std::vector<AreaLight>& lights,
                       const AspectIrradianceOptions& direct, const GlobalIlluminationParams* gi,
                       const std::function<bool()>& proceed) {
  SceneLight light;
  auto t0 = std::chrono::steady_clock::now();
  light.direct = std::make_unique<AspectIrradiance>(scene.mesh, lights, direct);
  light.seconds_graph = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!gi || (proceed && !proceed())) return light;
  t0 = std::chrono::steady_clock::now();
  light.interreflection = std::make_unique<GlobalIllumination>(scene, tracer, *light.direct, *gi);
  light.seconds_interreflection = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return light;
}

Rgb GlobalIllumination::interpolate(const std::vector<Rgb>& values, int face, Vec3 p) const {
  std::array<double, 3> b;
  const int e = locator_->locate(face, p, b);
  if (e < 0) return {};
  return RadiositySolution::interpolate(values, mesh_.elements[e], b);
}

Rgb GlobalIllumination::indirect(int face, Vec3 p) const {
  std::array<double, 3> b;
  const int e = locator_->locate(face, p, b);
  if (e < 0) return {};
  if (!point_gather_.empty() && point_gather_[e])
    return gather_at(*hierarchical_, mesh_, e, p, polyhedra_->faces[face].normal);
  return solution_.indirect_at(mesh_.elements[e], size_t(e), b);
}
Rgb GlobalIllumination::radiosity(int face, Vec3 p) const {
  std::array<double, 3> b;
  const int e = locator_->locate(face, p, b);
  if (e < 0) return {};
  const MeshElement& el = mesh_.elements[e];
  Rgb out = RadiositySolution::interpolate(solution_.radiosity, el, b);
  if (!solution_.centroid_indirect.empty()) {  // B's indirect part takes the bubble too
    const Rgb rho = element_reflectance_.empty() ? face_reflectance_[face] : element_reflectance_[e];
    out += rho * solution_.indirect_bubble(el, size_t(e), b);
  }
  return out;
}

}  // namespace penumbra
