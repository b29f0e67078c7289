// The radiosity solver's visibility queries answered by Embree (RayTracer::visible16).
#pragma once
#include "penumbra/radiosity/radiosity_solver.hpp"
#include "penumbra/renderer/ray_tracer.hpp"

namespace penumbra {

class RayVisibility final : public Visibility {
 public:
  explicit RayVisibility(const RayTracer& tracer) : tracer_(tracer) {}
  void visible(Vec3 origin, const Vec3* targets, int count, float* out) const override {
    tracer_.visible16(origin, targets, count, out);
  }

 private:
  const RayTracer& tracer_;
};

}  // namespace penumbra
