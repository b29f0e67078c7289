// The viewer's camera: its OpenGL projection is the offline PinholeCamera (the pixel
// match of the screenshot tests depends on it), and orbit/pan/zoom behave.
#include <gtest/gtest.h>

#include "penumbra/renderer/camera.hpp"
#include "penumbra/renderer/gltf_loader.hpp"
#include "penumbra/viewer/orbit_camera.hpp"

using namespace penumbra;

namespace {

// Window coordinates (y down, pixels) of world point p through view × projection.
void to_pixel(const Mat4& mvp, Vec3 p, int w, int h, double& x, double& y) {
  double clip[4];
  for (int r = 0; r < 4; ++r) clip[r] = mvp[0 * 4 + r] * p.x + mvp[1 * 4 + r] * p.y + mvp[2 * 4 + r] * p.z + mvp[3 * 4 + r];
  x = (clip[0] / clip[3] + 1) * 0.5 * w;
  y = (1 - clip[1] / clip[3]) * 0.5 * h;
}

}  // namespace

TEST(OrbitCamera, ProjectionMatchesThePinholeCameraAtPixelCentres) {
  for (const char* file : {"/scenes/cornell.gltf", "/scenes/hard/sliver.gltf", "/scenes/two_lights.gltf"}) {
    const Scene scene = load_gltf(std::string(PENUMBRA_SOURCE_DIR) + file);
    const OrbitCamera orbit(scene.camera, scene.mesh.bounds);
    const Vec3 origin = 0.5 * (scene.mesh.bounds.lo + scene.mesh.bounds.hi);
    for (auto [w, h] : {std::pair{128, 128}, std::pair{320, 200}, std::pair{200, 333}}) {
      const PinholeCamera pinhole(scene.camera, w, h);
      const CameraFrame f = orbit.frame();
      double near, far;
      clip_planes(f, scene.mesh.bounds, near, far);
      const Mat4 mvp = perspective_matrix(orbit.yfov(), double(w) / h, near, far) * view_matrix(f, origin);
      for (int y = 0; y < h; y += 17)
        for (int x = 0; x < w; x += 13) {
          const Vec3 p = pinhole.position() + 0.7 * pinhole.direction(x + 0.5, y + 0.5);
          double px, py;
          to_pixel(mvp, p - origin, w, h, px, py);
          EXPECT_NEAR(px, x + 0.5, 1e-9) << file;
          EXPECT_NEAR(py, y + 0.5, 1e-9) << file;
        }
    }
  }
}

TEST(OrbitCamera, StartsAtTheSceneCameraBitForBit) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf");
  OrbitCamera orbit(scene.camera, scene.mesh.bounds);
  auto same = [&](const Camera& c) {
    return c.position == scene.camera.position && c.forward == scene.camera.forward && c.up == scene.camera.up &&
           c.yfov == scene.camera.yfov;
  };
  EXPECT_TRUE(same(orbit.camera()));
  orbit.orbit(40, -25);
  orbit.pan(10, 3, 512);
  orbit.zoom(2);
  EXPECT_FALSE(same(orbit.camera()));
  orbit.reset();
  EXPECT_TRUE(same(orbit.camera()));
}

TEST(OrbitCamera, OrbitTurnsAboutTheTargetAndKeepsTheFrameOrthonormal) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf");
  OrbitCamera orbit(scene.camera, scene.mesh.bounds);
  const CameraFrame f0 = orbit.frame();
  const Vec3 center = 0.5 * (scene.mesh.bounds.lo + scene.mesh.bounds.hi);
  const double d = dot(center - f0.eye, f0.forward);
  const Vec3 target = f0.eye + d * f0.forward;
  for (int i = 0; i < 50; ++i) {
    orbit.orbit(23, i % 2 ? 31 : -17);
    const CameraFrame f = orbit.frame();
    EXPECT_NEAR(length(f.eye + d * f.forward - target), 0, 1e-9);
    EXPECT_NEAR(length(f.forward), 1, 1e-12);
    EXPECT_NEAR(dot(f.forward, f.up), 0, 1e-12);
    EXPECT_NEAR(dot(f.right, f.up), 0, 1e-12);
    EXPECT_GT(f.up.y, 0) << "the turntable never flips over the pole";
  }
  // Straight up the pitch stops short of the pole.
  for (int i = 0; i < 200; ++i) orbit.orbit(0, 50);
  EXPECT_LT(std::fabs(orbit.frame().forward.y), 0.999);
}

TEST(OrbitCamera, PanAndZoom) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf");
  OrbitCamera orbit(scene.camera, scene.mesh.bounds);
  const CameraFrame f0 = orbit.frame();
  orbit.pan(100, 0, 500);   // dragging right moves the eye left: the scene follows the cursor
  const CameraFrame f1 = orbit.frame();
  EXPECT_LT(dot(f1.eye - f0.eye, f0.right), 0);
  EXPECT_NEAR(dot(f1.eye - f0.eye, f0.forward), 0, 1e-12);
  EXPECT_NEAR(length(f1.forward - f0.forward), 0, 1e-12);
  orbit.reset();
  orbit.zoom(1);
  const CameraFrame f2 = orbit.frame();
  EXPECT_GT(dot(f2.eye - f0.eye, f0.forward), 0) << "wheel up moves toward the target";
}

TEST(OrbitCamera, ClipPlanesEncloseTheScene) {
  const Scene scene = load_gltf(PENUMBRA_SOURCE_DIR "/scenes/cornell.gltf");
  const CameraFrame f = camera_frame(scene.camera);
  double near, far;
  clip_planes(f, scene.mesh.bounds, near, far);
  EXPECT_GT(near, 0);
  for (const Vec3& v : scene.mesh.vertices) {
    const double z = dot(v - f.eye, f.forward);
    EXPECT_GT(z, near);
    EXPECT_LT(z, far);
  }
}
