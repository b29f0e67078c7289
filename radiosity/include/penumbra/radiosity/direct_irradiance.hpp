// Exact direct irradiance by brute force: at each query point the backprojection of every
// light is computed from scratch (aspect/backprojection.hpp) and integrated in closed form
// (lambert.hpp). Slow but exact: the oracle for every fast path.
#pragma once
#include <memory>
#include <vector>
#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/light_polygon.hpp"
#include "penumbra/aspect/polyhedra.hpp"

namespace penumbra {

/// A polygonal area light: σ and its (uniform, Lambertian) emitted radiance.
struct AreaLight {
  LightPolygon polygon;
  Rgb radiance;
};

class DirectIrradianceOracle {
 public:
  DirectIrradianceOracle(const Polyhedra& mesh, const std::vector<AreaLight>& lights);

  /// Irradiance at p (on face `receiver`, unit normal n), summed over the lights.
  Rgb irradiance(Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats = nullptr) const;

  /// Form factor from p to the visible part of light k (E_k = π L_k F).
  double form_factor(size_t k, Vec3 p, Vec3 n, int receiver, BackprojectionStats* stats = nullptr) const;

  /// Form factor from p to the whole of light k, ignoring occluders (0 behind σ's plane).
  double unoccluded_form_factor(size_t k, Vec3 p, Vec3 n) const;

  /// The visible part of light k from p.
  std::vector<Ring> visible_part(size_t k, Vec3 p, Vec3 n, int receiver,
                                 BackprojectionStats* stats = nullptr) const;

  size_t light_count() const { return lights_.size(); }

 private:
  std::vector<AreaLight> lights_;
  std::vector<OccluderSet> occluders_;
};

}  // namespace penumbra
