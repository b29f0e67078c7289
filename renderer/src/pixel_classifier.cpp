#include "penumbra/renderer/pixel_classifier.hpp"
#include "penumbra/renderer/texture.hpp"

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
    case PixelClass::split: return "split";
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

struct Segment3 {
  Vec3 a, b;
  int face = -1;     ///< curves: the face they lie on (seen from its front only); -1 for edges
  uint8_t bit = 0;   ///< the flag it sets
};

/// A visible segment in a pixel.
struct Crossing {
  size_t pixel;
  int segment;
  bool operator<(const Crossing& o) const { return pixel < o.pixel || (pixel == o.pixel && segment < o.segment); }
};

struct Projected {
  double ax = 0, ay = 0, bx = 0, by = 0;
  bool valid = false;
};

/// Every (pixel, segment) pair where a visible part of the segment crosses the pixel's
/// footprint, sorted by pixel; the segments' image end points in `projected`.
std::vector<Crossing> visible_crossings(const std::vector<Segment3>& segments, const Scene& scene,
                                        const RayTracer& tracer, const PinholeCamera& camera, int width, int height,
                                        const PixelClassifierParams& params, std::vector<Projected>& projected,
                                        long long& rays_out) {
  const double near = 1e-9 * scene.mesh.diagonal();
  const Vec3 eye = camera.position();
  projected.assign(segments.size(), {});
  tbb::combinable<std::vector<Crossing>> found;
  tbb::combinable<long long> rays;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, segments.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    long long& local_rays = rays.local();
    std::vector<Crossing>& local = found.local();
    for (size_t i = r.begin(); i < r.end(); ++i) {
      Vec3 a = segments[i].a, b = segments[i].b;
      double za = camera.depth(a), zb = camera.depth(b);
      if (za < near && zb < near) continue;
      // Clip to the near plane (the part behind the camera is not in the image).
      if (za < near) { a = a + ((near - za) / (zb - za)) * (b - a); za = near; }
      if (zb < near) { b = b + ((near - zb) / (za - zb)) * (a - b); zb = near; }
      const int face = segments[i].face;
      Projected& pr = projected[i];
      camera.project(a, pr.ax, pr.ay);
      camera.project(b, pr.bx, pr.by);
      pr.valid = true;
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
      for_each_pixel_on_segment(pr.ax, pr.ay, pr.bx, pr.by, width, height, params.margin,
                                [&](int px, int py, double s0, double s1) {
                                  if (visible(0.5 * (s0 + s1)) || visible(s0) || visible(s1))
                                    local.push_back({size_t(py) * width + px, int(i)});
                                });
    }
  });
  std::vector<Crossing> all;
  found.combine_each([&](const std::vector<Crossing>& v) { all.insert(all.end(), v.begin(), v.end()); });
  std::sort(all.begin(), all.end());
  rays_out += rays.combine(std::plus<long long>());
  return all;
}

/// The line through a projected segment in the coordinates local to pixel (px, py),
/// normalised (a² + b² = 1).
PixelLine local_line(const Projected& p, int px, int py) {
  const double dx = p.bx - p.ax, dy = p.by - p.ay, len = std::hypot(dx, dy);
  PixelLine l{-dy / len, dx / len, 0};
  l.c = l.a * (p.ax - px) + l.b * (p.ay - py);
  return l;
}

/// Whether both end points of q lie within `tol` pixels of line l (in pixel (px, py)).
bool collinear(const PixelLine& l, const Projected& q, int px, int py, double tol) {
  return std::abs(l.a * (q.ax - px) + l.b * (q.ay - py) - l.c) < tol &&
         std::abs(l.a * (q.bx - px) + l.b * (q.by - py) - l.c) < tol;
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
  const size_t pixels = size_t(width) * height;
  out.flags.assign(pixels, 0);
  out.line_of.assign(pixels, -1);

  std::vector<Segment3> segments;
  segments.reserve(scene.mesh.edges.size());
  for (const Edge& e : scene.mesh.edges)
    segments.push_back({scene.mesh.vertices[e.v0], scene.mesh.vertices[e.v1], -1, PixelClassification::kEdge});
  for (const AspectGraph* g : graphs)
    for (const Curve& c : g->curves())
      if (params.curve_orders & (1u << unsigned(c.order)))
        segments.push_back(
            {c.a, c.b, c.face, c.order == Order::d0 ? PixelClassification::kJumpCurve : PixelClassification::kCurve});
  std::vector<Projected> projected;
  const std::vector<Crossing> crossings =
      visible_crossings(segments, scene, tracer, camera, width, height, params, projected, out.visibility_rays);

  // Per pixel: the flags of its visible segments, and their distinct lines (collinear
  // segments count once: an edge and the contact curve along it): a few make it a split
  // candidate.
  std::vector<std::vector<PixelLine>> candidate(pixels);
  for (size_t i = 0; i < crossings.size();) {
    const size_t pixel = crossings[i].pixel;
    const int px = int(pixel % width), py = int(pixel / width);
    std::vector<PixelLine> lines;
    size_t j = i;
    for (; j < crossings.size() && crossings[j].pixel == pixel; ++j) {
      const Projected& seg = projected[crossings[j].segment];
      out.flags[pixel] |= segments[crossings[j].segment].bit;
      bool known = false;
      for (const PixelLine& l : lines) known = known || collinear(l, seg, px, py, 1e-6);
      if (!known) lines.push_back(local_line(seg, px, py));
    }
    if (params.split && int(lines.size()) <= params.split_max_lines) candidate[pixel] = std::move(lines);
    i = j;
  }

  // The first samples' camera rays: all on one face and side, or all missing. A split
  // candidate's rule points: each part on one face and side (and not the back of a
  // double-sided face), else it is sampled as its flags say.
  tbb::combinable<long long> rays;
  tbb::combinable<std::vector<size_t>> splits;
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
    long long& local_rays = rays.local();
    std::vector<PixelSample> points;
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const size_t idx = size_t(y) * width + x;
        const bool split = !candidate[idx].empty();
        if (!split && (out.flags[idx] & (PixelClassification::kEdge | PixelClassification::kJumpCurve))) continue;
        points.clear();
        if (split) split_pixel(candidate[idx], 0, points);
        const std::vector<PixelSample>& probe = split ? points : first_samples;
        int face0[256];
        bool front0[256], agree = true, back = false, textured = false;
        std::fill(face0, face0 + 256, -2);
        for (const PixelSample& s : probe) {
          const Vec3 dir = camera.direction(x + s.x, y + s.y);
          const RayHit hit = tracer.intersect(camera.position(), dir);
          ++local_rays;
          const int face = hit.hit ? hit.face : -1;
          const bool front = face < 0 || dot(dir, scene.mesh.faces[face].normal) <= 0;
          const int part = split ? s.part : 0;
          if (face0[part] == -2) { face0[part] = face; front0[part] = front; }
          if (face != face0[part] || front != front0[part]) { agree = false; break; }
          if (!front && scene.material(face).double_sided) back = true;
          if (face >= 0 && reflectance_varies(scene, face)) textured = true;
        }
        // Disagreement inside a part is something the projection missed: an edge pixel.
        if (!agree) out.flags[idx] |= PixelClassification::kSamplesDiffer;
        if (back) out.flags[idx] |= PixelClassification::kNoGraph;
        if (textured) out.flags[idx] |= PixelClassification::kTexture;
        if (split && agree && !back && !textured) splits.local().push_back(idx);
      }
  });
  splits.combine_each([&](const std::vector<size_t>& v) {
    for (size_t idx : v) {
      out.flags[idx] |= PixelClassification::kSplit;
      out.line_of[idx] = int(out.lines.size());
      out.lines.push_back(std::move(candidate[idx]));
    }
  });
  out.first_sample_rays = rays.combine(std::plus<long long>());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace penumbra
