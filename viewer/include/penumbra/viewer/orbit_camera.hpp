// The viewer's camera: it starts as the scene's pinhole camera and is moved by orbit
// (about a target point), pan and zoom. Its projection is the offline renderer's
// PinholeCamera exactly — same vertical field of view, aspect = width / height, same
// right/up construction — so the same pixel sees the same surface point in both.
#pragma once
#include <array>
#include "penumbra/renderer/mat4.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra {

/// An orthonormal camera frame.
struct CameraFrame {
  Vec3 eye, forward, right, up;
};

/// The frame PinholeCamera (renderer/src/camera.cpp) builds from a Camera: forward
/// normalised, right = forward × up (or forward × z when up is parallel to forward),
/// up = right × forward.
CameraFrame camera_frame(const Camera& c);

/// Column-major 4×4 (renderer/mat4.hpp), as OpenGL takes it; composed in double, handed to GL as float.
Mat4 operator*(const Mat4& a, const Mat4& b);
std::array<float, 16> to_float(const Mat4& m);

/// World → eye coordinates, with world positions taken relative to `origin` (the viewer
/// uploads vertices relative to the scene's centre so float keeps the precision of scenes
/// far from the origin).
Mat4 view_matrix(const CameraFrame& f, Vec3 origin);
/// OpenGL perspective: yfov vertical (radians), aspect = width / height.
Mat4 perspective_matrix(double yfov, double aspect, double near, double far);
/// Near and far planes that enclose `bounds` as seen from the frame.
void clip_planes(const CameraFrame& f, const Box3& bounds, double& near, double& far);

class OrbitCamera {
 public:
  /// Starts at `start`; orbits about the point in front of it nearest the scene's centre.
  OrbitCamera(const Camera& start, const Box3& bounds);

  /// Turntable orbit about the start camera's up axis and the current right axis;
  /// dx, dy in pixels of cursor motion.
  void orbit(double dx, double dy);
  /// Moves the target in the view plane so that the point under the cursor follows it.
  void pan(double dx, double dy, int viewport_height);
  /// Wheel steps: positive moves toward the target.
  void zoom(double steps);
  void reset();

  CameraFrame frame() const;
  /// The current view as a scene Camera (for PinholeCamera: picking rays).
  Camera camera() const;
  double yfov() const { return start_.yfov; }

 private:
  Camera start_;
  double radius_;           ///< half the scene's diagonal
  Vec3 world_up_;           ///< the orbit axis
  Vec3 eye_, forward_, up_; ///< the current camera (the target is eye + distance·forward)
  double distance_ = 1, start_distance_ = 1;
};

}  // namespace penumbra
