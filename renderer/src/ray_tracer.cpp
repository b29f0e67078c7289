#include "penumbra/renderer/ray_tracer.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace penumbra {

struct RayTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec3 center;
  double unit = 1;  ///< the scene's diagonal: Embree sees coordinates in units of it
  Vec3 local(Vec3 p) const { return (p - center) / unit; }
  std::vector<int> prim_face;
  std::vector<int> prim_triangle;   ///< index into its face's triangles
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayTracer::RayTracer(const Polyhedra& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("Embree: cannot create a device");
  impl_->center = 0.5 * (mesh.bounds.lo + mesh.bounds.hi);
  impl_->unit = mesh.diagonal() > 0 ? mesh.diagonal() : 1.0;
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  size_t ntri = 0;
  for (const Face& f : mesh.faces) ntri += f.triangles.size();
  auto* verts = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 p = impl_->local(mesh.vertices[v]);
    verts[3 * v] = float(p.x); verts[3 * v + 1] = float(p.y); verts[3 * v + 2] = float(p.z);
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), ntri));
  size_t k = 0;
  for (int fi = 0; fi < int(mesh.faces.size()); ++fi)
    for (size_t ti = 0; ti < mesh.faces[fi].triangles.size(); ++ti) {
      const auto& t = mesh.faces[fi].triangles[ti];
      idx[3 * k] = unsigned(t[0]); idx[3 * k + 1] = unsigned(t[1]); idx[3 * k + 2] = unsigned(t[2]);
      impl_->prim_face.push_back(fi);
      impl_->prim_triangle.push_back(int(ti));
      ++k;
    }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree: scene build failed");
}

RayTracer::~RayTracer() = default;

RayHit RayTracer::intersect(Vec3 o, Vec3 d_scene, double tnear, double tfar) const {
  const Vec3 lo = impl_->local(o), d = d_scene / impl_->unit;
  RTCRayHit rh{};
  rh.ray.org_x = float(lo.x); rh.ray.org_y = float(lo.y); rh.ray.org_z = float(lo.z);
  rh.ray.dir_x = float(d.x); rh.ray.dir_y = float(d.y); rh.ray.dir_z = float(d.z);
  rh.ray.tnear = float(tnear);
  rh.ray.tfar = std::isinf(tfar) ? INFINITY : float(tfar);
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(impl_->scene, &ctx, &rh);
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.face = impl_->prim_face[rh.hit.primID];
  hit.triangle = impl_->prim_triangle[rh.hit.primID];
  hit.point = o + hit.t * d_scene;
  return hit;
}

bool RayTracer::occluded(Vec3 o, Vec3 d_scene, double tfar) const {
  const Vec3 lo = impl_->local(o), d = d_scene / impl_->unit;
  RTCRay ray{};
  ray.org_x = float(lo.x); ray.org_y = float(lo.y); ray.org_z = float(lo.z);
  ray.dir_x = float(d.x); ray.dir_y = float(d.y); ray.dir_z = float(d.z);
  ray.tnear = 0;
  ray.tfar = float(tfar);
  ray.mask = ~0u;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcOccluded1(impl_->scene, &ctx, &ray);
  return ray.tfar < 0;  // Embree sets tfar = -inf on a hit
}

void RayTracer::visible16(Vec3 origin, const Vec3* targets, int count, float* visible) const {
  const Vec3 lo = impl_->local(origin);
  alignas(64) RTCRay16 rays;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < count ? -1 : 0;
    const Vec3 d = i < count ? (targets[i] - origin) / impl_->unit : Vec3{0, 0, 1};
    rays.org_x[i] = float(lo.x); rays.org_y[i] = float(lo.y); rays.org_z[i] = float(lo.z);
    rays.dir_x[i] = float(d.x); rays.dir_y[i] = float(d.y); rays.dir_z[i] = float(d.z);
    rays.tnear[i] = 0;
    rays.tfar[i] = 1.0f - 1e-5f;
    rays.time[i] = 0;
    rays.mask[i] = ~0u;
    rays.id[i] = unsigned(i);
    rays.flags[i] = 0;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcOccluded16(valid, impl_->scene, &ctx, &rays);
  for (int i = 0; i < count; ++i) visible[i] = rays.tfar[i] < 0 ? 0.0f : 1.0f;
}

}  // namespace penumbra
