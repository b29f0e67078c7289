#include "penumbra/renderer/pixel_classifier.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

namespace penumbra {

const char* to_string(PixelClass c) {
  switch (c) {
    case PixelClass::smooth: return "smooth";
    case PixelClass::edge: return "edge";
    case PixelClass::curve: return "curve";
  }
  return "?";
}

namespace {

/// The parameter interval [s0, s1] ⊂ [lo, hi] of the line v(s) = a + s·d where
/// band_lo ≤ v ≤ band_hi; false when empty.
bool clip_to_band(double a, double d, double band_lo, double band_hi, double& lo, double& hi) {
  if (std::abs(d) < 1e-300) return a >= band_lo && a <= band_hi;
  double s0 = (band_lo - a) / d, s1 = (band_hi - a) / d;
  if (s0 > s1) std::swap(s0, s1);
  lo = std::max(lo, s0);
  hi = std::min(hi, s1);
  return lo <= hi;
}

/// Calls visit(px, py, s0, s1) for every pixel of the w × h image whose footprint grown by
/// m meets the image segment a + s·(b − a), s ∈ [0, 1], with the piece [s0, s1] inside it.
/// Rows first: the segment's piece in each row band, then the cells that piece spans.
template <class Visit>
void for_each_pixel_on_segment(double ax, double ay, double bx, double by, int w, int h, double m, Visit&& visit) {
  const double dx = bx - ax, dy = by - ay;
  const double ylo = std::max(std::min(ay, by) - m, 0.0), yhi = std::min(std::max(ay, by) + m, double(h) - 1e-9);
  if (ylo > yhi) return;
  for (int row = int(std::floor(ylo)); row <= int(std::floor(yhi)); ++row) {
    double r0 = 0, r1 = 1;
    if (!clip_to_band(ay, dy, row - m, row + 1 + m, r0, r1)) continue;
    const double xa = ax + r0 * dx, xb = ax + r1 * dx;
    const double xlo = std::max(std::min(xa, xb) - m, 0.0), xhi = std::min(std::max(xa, xb) + m, double(w) - 1e-9);
    if (xlo > xhi) continue;
    for (int col = int(std::floor(xlo)); col <= int(std::floor(xhi)); ++col) {
      double s0 = r0, s1 = r1;
      if (!clip_to_band(ax, dx, col - m, col + 1 + m, s0, s1)) continue;
      visit(col, row, s0, s1);
    }
  }
}

void mark(std::vector<uint8_t>& flags, size_t i, uint8_t bit) {
  std::atomic_ref<uint8_t>(flags[i]).fetch_or(bit, std::memory_order_relaxed);
}

bool marked(std::vector<uint8_t>& flags, size_t i, uint8_t bit) {
  return std::atomic_ref<uint8_t>(flags[i]).load(std::memory_order_relaxed) & bit;
}

struct Segment3 {
  Vec3 a, b;
  int face = -1;  ///< curves: the face they lie on (seen from its front only); -1 for edges
};

/// Marks `bit` on every pixel where a visible part of one of the segments crosses the
/// footprint; returns the visibility rays traced.
long long mark_visible_segments(const std::vector<Segment3>& segments, const Scene& scene, const RayTracer& tracer,
                                const PinholeCamera& camera, int width, int height,
                                const PixelClassifierParams& params, uint8_t bit, std::vector<uint8_t>& flags) {
  const double near = 1e-9 * scene.mesh.diagonal();
  const Vec3 eye = camera.position();
  tbb::combinable<long long> rays;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, segments.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
    long long& local_rays = rays.local();
    for (size_t i = r.begin(); i < r.end(); ++i) {
      Vec3 a = segments[i].a, b = segments[i].b;
      double za = camera.depth(a), zb = camera.depth(b);
      if (za < near && zb < near) continue;
      // Clip to the near plane (the part behind the camera is not in the image).
      if (za < near) { a = a + ((near - za) / (zb - za)) * (b - a); za = near; }
      if (zb < near) { b = b + ((near - zb) / (za - zb)) * (a - b); zb = near; }
      const int face = segments[i].face;
      double ax, ay, bx, by;
      camera.project(a, ax, ay);
      camera.project(b, bx, by);
      // Visible: the camera ray toward the point meets nothing nearer (and a curve's face
      // is seen from its front).
      auto visible = [&](double s) {
        // Image fraction s to segment parameter t (perspective: 1/depth is affine in s).
        const double t = s * za / (s * za + (1 - s) * zb);
        const Vec3 q = a + t * (b - a);
        const Vec3 v = q - eye;
        const double d = length(v);
        if (!(d > 0)) return false;
        if (face >= 0 && dot(scene.mesh.faces[face].normal, v) >= 0) return false;
        ++local_rays;
        const RayHit hit = tracer.intersect(eye, (1 / d) * v);
        return !hit.hit || hit.t >= d * (1 - params.depth_tolerance);
      };
      for_each_pixel_on_segment(ax, ay, bx, by, width, height, params.margin, [&](int px, int py, double s0, double s1) {
        const size_t idx = size_t(py) * width + px;
        if (marked(flags, idx, bit)) return;
        if (visible(0.5 * (s0 + s1)) || visible(s0) || visible(s1)) mark(flags, idx, bit);
      });
    }
  });
  return rays.combine(std::plus<long long>());
}

}  // namespace

PixelClassification classify_pixels(const Scene& scene, const RayTracer& tracer, const PinholeCamera& camera,
                                    int width, int height, const std::vector<const AspectGraph*>& graphs,
                                    const std::vector<PixelSample>& first_samples,
                                    const PixelClassifierParams& params) {
  const auto start = std::chrono::steady_clock::now();
  PixelClassification out;
  out.width = width;
  out.height = height;
  out.flags.assign(size_t(width) * height, 0);

  std::vector<Segment3> edges;
  edges.reserve(scene.mesh.edges.size());
  for (const Edge& e : scene.mesh.edges) edges.push_back({scene.mesh.vertices[e.v0], scene.mesh.vertices[e.v1], -1});
  out.visibility_rays +=
      mark_visible_segments(edges, scene, tracer, camera, width, height, params, PixelClassification::kEdge, out.flags);

  std::vector<Segment3> jumps, kinks;  // D0 curves; D1 and D2 curves
  for (const AspectGraph* g : graphs)
    for (const Curve& c : g->curves())
      if (params.curve_orders & (1u << unsigned(c.order)))
        (c.order == Order::d0 ? jumps : kinks).push_back({c.a, c.b, c.face});
  out.visibility_rays += mark_visible_segments(jumps, scene, tracer, camera, width, height, params,
                                               PixelClassification::kJumpCurve, out.flags);
  out.visibility_rays +=
      mark_visible_segments(kinks, scene, tracer, camera, width, height, params, PixelClassification::kCurve, out.flags);

  // The first samples' camera rays: all on one face and side, or all missing.
  tbb::combinable<long long> rays;
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
    long long& local_rays = rays.local();
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const size_t idx = size_t(y) * width + x;
        if (out.flags[idx] & (PixelClassification::kEdge | PixelClassification::kJumpCurve)) continue;
        int face0 = -2;
        bool front0 = true;
        for (const PixelSample& s : first_samples) {
          const Vec3 dir = camera.direction(x + s.x, y + s.y);
          const RayHit hit = tracer.intersect(camera.position(), dir);
          ++local_rays;
          const int face = hit.hit ? hit.face : -1;
          const bool front = face < 0 || dot(dir, scene.mesh.faces[face].normal) <= 0;
          if (face0 == -2) { face0 = face; front0 = front; }
          if (face != face0 || front != front0) {
            out.flags[idx] |= PixelClassification::kSamplesDiffer;
            break;
          }
          if (!front && scene.material(face).double_sided) out.flags[idx] |= PixelClassification::kNoGraph;
        }
      }
  });
  out.first_sample_rays = rays.combine(std::plus<long long>());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace penumbra
