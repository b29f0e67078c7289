#include "penumbra/aspect/snap_rounding.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>

namespace penumbra {
namespace {

using EK = CGAL::Epeck;
using IK = CGAL::Epick;

struct Pixel {
  int64_t i, j;
  bool operator==(const Pixel&) const = default;
};

struct PixelHash {
  size_t operator()(const Pixel& p) const {
    return std::hash<int64_t>()(p.i * int64_t(0x9E3779B97F4A7C15ull) ^ p.j);
  }
};

// Index of the pixel [i - 1/2, i + 1/2)·pixel holding the exact coordinate x: a
// floating-point guess corrected by exact comparisons (an intersection point a rounding
// below a pixel boundary must not land in the pixel above).
int64_t exact_pixel_index(const EK::FT& x, double pixel) {
  int64_t i = int64_t(std::floor(CGAL::to_double(x) / pixel + 0.5));
  while (x < EK::FT((double(i) - 0.5) * pixel)) --i;
  while (!(x < EK::FT((double(i) + 0.5) * pixel))) ++i;
  return i;
}

// Whether the segments cross at one point interior to both (exact: CGAL's filtered
// orientation on the doubles).
bool properly_cross(const SnapSegment& s, const SnapSegment& t) {
  const IK::Point_2 a(s.a.x, s.a.y), b(s.b.x, s.b.y), c(t.a.x, t.a.y), d(t.b.x, t.b.y);
  const CGAL::Orientation oc = CGAL::orientation(a, b, c), od = CGAL::orientation(a, b, d);
  if (oc == CGAL::COLLINEAR || od == CGAL::COLLINEAR || oc == od) return false;
  const CGAL::Orientation oa = CGAL::orientation(c, d, a), ob = CGAL::orientation(c, d, b);
  return oa != CGAL::COLLINEAR && ob != CGAL::COLLINEAR && oa != ob;
}

// The pixel index of one coordinate known to lie in [lo, hi], or nothing when the interval
// reaches over a pixel boundary. Exact: x / pixel is exact (a power of two) and adding 1/2
// is for |x| < 2^51 pixels, so the floor is the index of the double itself.
std::optional<int64_t> pixel_of_interval(double lo, double hi, double pixel) {
  const int64_t i = int64_t(std::floor(lo / pixel + 0.5)), j = int64_t(std::floor(hi / pixel + 0.5));
  if (i != j) return std::nullopt;
  return i;
}

// The pixel of the crossing point of two properly crossing segments: s.a + t (s.b - s.a),
// t = cross(c - a, d - c) / cross(b - a, d - c), in interval arithmetic (a box certainly
// holding the exact point); where the box reaches over a pixel boundary, the exact point
// (CGAL, Epeck) with exact comparisons.
Pixel crossing_pixel(const SnapSegment& s, const SnapSegment& t, double pixel) {
  {
    using I = CGAL::Interval_nt<false>;
    CGAL::Protect_FPU_rounding<true> rounding;
    const I ax(s.a.x), ay(s.a.y), bx(s.b.x), by(s.b.y), cx(t.a.x), cy(t.a.y), dx(t.b.x), dy(t.b.y);
    const I ex = bx - ax, ey = by - ay, fx = dx - cx, fy = dy - cy;
    const I den = ex * fy - ey * fx;
    if (!CGAL::possibly(den == I(0))) {
      const I u = ((cx - ax) * fy - (cy - ay) * fx) / den;
      const I x = ax + u * ex, y = ay + u * ey;
      const auto i = pixel_of_interval(x.inf(), x.sup(), pixel);
      const auto j = pixel_of_interval(y.inf(), y.sup(), pixel);
      if (i && j) return {*i, *j};
    }
  }
  const EK::Segment_2 es(EK::Point_2(s.a.x, s.a.y), EK::Point_2(s.b.x, s.b.y));
  const EK::Segment_2 et(EK::Point_2(t.a.x, t.a.y), EK::Point_2(t.b.x, t.b.y));
  const auto hit = CGAL::intersection(es, et);
  const EK::Point_2& q = *boost::get<EK::Point_2>(&*hit);  // a proper crossing is one point
  return {exact_pixel_index(q.x(), pixel), exact_pixel_index(q.y(), pixel)};
}

class HotPixels {
 public:
  explicit HotPixels(double pixel) : pixel_(pixel) {}

  void add(Pixel p) {
    if (index_.emplace(p, int(pixels_.size())).second) pixels_.push_back(p);
  }
  // Exact: q / pixel is exact (a power of two), and adding 1/2 is for |q| < 2^51 pixels.
  Pixel pixel_of(Vec2 q) const {
    return {int64_t(std::floor(q.x / pixel_ + 0.5)), int64_t(std::floor(q.y / pixel_ + 0.5))};
  }
  void add(Vec2 q) { add(pixel_of(q)); }
  int index_of(Vec2 q) const { return index_.at(pixel_of(q)); }
  size_t size() const { return pixels_.size(); }
  Vec2 centre(int h) const {
    return {double(pixels_[h].i) * pixel_, double(pixels_[h].j) * pixel_};
  }

  // Buckets of 2^shift × 2^shift pixels, about one hot pixel per bucket, stored compressed.
  void build_buckets() {
    lo_ = hi_ = pixels_.empty() ? Pixel{0, 0} : pixels_[0];
    for (const Pixel& p : pixels_) {
      lo_ = {std::min(lo_.i, p.i), std::min(lo_.j, p.j)};
      hi_ = {std::max(hi_.i, p.i), std::max(hi_.j, p.j)};
    }
    const double span = double(std::max(hi_.i - lo_.i, hi_.j - lo_.j)) + 1;
    const double per_side = std::max(1.0, std::sqrt(double(pixels_.size())));
    shift_ = std::max(0, int(std::ceil(std::log2(std::max(1.0, span / per_side)))));
    shift_ = std::min(shift_, 62);
    columns_ = int((hi_.i >> shift_) - (lo_.i >> shift_) + 1);
    rows_ = int((hi_.j >> shift_) - (lo_.j >> shift_) + 1);
    start_.assign(size_t(columns_) * rows_ + 1, 0);
    for (const Pixel& p : pixels_) ++start_[bucket(p) + 1];
    for (size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
    entries_.resize(pixels_.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int h = 0; h < int(pixels_.size()); ++h) entries_[fill[bucket(pixels_[h])]++] = h;
  }

  // The hot pixels the segment a → b meets, in order along it.
  void met_by(Vec2 a, Vec2 b, std::vector<int>& out) const {
    out.clear();
    // Candidate buckets: per bucket column, the rows the segment's y range there reaches,
    // widened by a pixel each way (conservative, also for the half-pixel offset of the
    // pixels; every candidate is then tested exactly).
    const double ax = a.x / pixel_, ay = a.y / pixel_, bx = b.x / pixel_, by = b.y / pixel_;
    const double x0 = std::min(ax, bx), x1 = std::max(ax, bx);
    const int64_t c0 = std::max(column_of(int64_t(std::floor(x0)) - 1), int64_t(0));
    const int64_t c1 = std::min(column_of(int64_t(std::floor(x1)) + 1), int64_t(columns_ - 1));
    for (int64_t c = c0; c <= c1; ++c) {
      const double cx0 = std::max(x0, double(((c + (lo_.i >> shift_)) << shift_)) - 1);
      const double cx1 = std::min(x1, double(((c + 1 + (lo_.i >> shift_)) << shift_)) + 1);
      double y0 = std::min(ay, by), y1 = std::max(ay, by);
      if (bx != ax) {
        const double t0 = std::clamp((cx0 - ax) / (bx - ax), 0.0, 1.0);
        const double t1 = std::clamp((cx1 - ax) / (bx - ax), 0.0, 1.0);
        const double ya = ay + t0 * (by - ay), yb = ay + t1 * (by - ay);
        y0 = std::max(y0, std::min(ya, yb) - 1);
        y1 = std::min(y1, std::max(ya, yb) + 1);
      }
      const int64_t r0 = std::max(row_of(int64_t(std::floor(y0)) - 1), int64_t(0));
      const int64_t r1 = std::min(row_of(int64_t(std::floor(y1)) + 1), int64_t(rows_ - 1));
      for (int64_t r = r0; r <= r1; ++r) {
        const size_t k = size_t(c) * rows_ + size_t(r);
        for (int e = start_[k]; e < start_[k + 1]; ++e)
          if (meets(a, b, pixels_[entries_[e]])) out.push_back(entries_[e]);
      }
    }
    // Along the dominant axis first, then the other, each in the segment's direction: the
    // order in which a monotone segment passes the pixels.
    const bool x_major = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
    const int sx = b.x >= a.x ? 1 : -1, sy = b.y >= a.y ? 1 : -1;
    std::sort(out.begin(), out.end(), [&](int h, int g) {
      const Pixel& p = pixels_[h];
      const Pixel& q = pixels_[g];
      const int64_t pi = sx * p.i, qi = sx * q.i, pj = sy * p.j, qj = sy * q.j;
      return x_major ? (pi != qi ? pi < qi : pj < qj) : (pj != qj ? pj < qj : pi < qi);
    });
  }

 private:
  size_t bucket(const Pixel& p) const { return size_t(column_of(p.i)) * rows_ + size_t(row_of(p.j)); }
  int64_t column_of(int64_t i) const { return (i >> shift_) - (lo_.i >> shift_); }
  int64_t row_of(int64_t j) const { return (j >> shift_) - (lo_.j >> shift_); }

  // Exact: does the segment meet the half-open pixel [x0, x1) × [y0, y1)? First the closed
  // square: boxes overlap and the corners are not all strictly on one side of the segment's
  // line (corners and end points are doubles, CGAL's filtered orientation is exact). The
  // closed square adds only points on the top and right edges, and a segment that meets
  // the closed square only there (the intersection is convex, so it lies in one of the
  // two edges) touches a corner of them with its line or ends on them — only then is the
  // intersection computed, exactly.
  bool meets(Vec2 a, Vec2 b, const Pixel& p) const {
    const double x0 = (double(p.i) - 0.5) * pixel_, x1 = (double(p.i) + 0.5) * pixel_;
    const double y0 = (double(p.j) - 0.5) * pixel_, y1 = (double(p.j) + 0.5) * pixel_;
    if (std::max(a.x, b.x) < x0 || std::min(a.x, b.x) > x1) return false;
    if (std::max(a.y, b.y) < y0 || std::min(a.y, b.y) > y1) return false;
    const IK::Point_2 pa(a.x, a.y), pb(b.x, b.y);
    const CGAL::Orientation o[4] = {CGAL::orientation(pa, pb, IK::Point_2(x0, y0)),
                                    CGAL::orientation(pa, pb, IK::Point_2(x1, y0)),
                                    CGAL::orientation(pa, pb, IK::Point_2(x1, y1)),
                                    CGAL::orientation(pa, pb, IK::Point_2(x0, y1))};
    bool left = false, right = false, touching = false;
    for (CGAL::Orientation s : o) {
      if (s == CGAL::LEFT_TURN) left = true;
      else if (s == CGAL::RIGHT_TURN) right = true;
      else touching = true;
    }
    if (!touching && !(left && right)) return false;  // the line misses the square
    const bool maybe_edge_only = o[1] == CGAL::COLLINEAR || o[2] == CGAL::COLLINEAR || o[3] == CGAL::COLLINEAR ||
                                 a.x == x1 || b.x == x1 || a.y == y1 || b.y == y1;
    if (!maybe_edge_only) return true;
    const EK::Segment_2 s(EK::Point_2(a.x, a.y), EK::Point_2(b.x, b.y));
    const EK::Iso_rectangle_2 box(EK::Point_2(x0, y0), EK::Point_2(x1, y1));
    const auto hit = CGAL::intersection(s, box);
    if (!hit) return false;
    const EK::FT X1(x1), Y1(y1);
    if (const auto* q = boost::get<EK::Point_2>(&*hit)) return q->x() < X1 && q->y() < Y1;
    const auto* e = boost::get<EK::Segment_2>(&*hit);
    const bool on_right = e->source().x() == X1 && e->target().x() == X1;
    const bool on_top = e->source().y() == Y1 && e->target().y() == Y1;
    return !on_right && !on_top;
  }

  double pixel_;
  std::vector<Pixel> pixels_;
  std::unordered_map<Pixel, int, PixelHash> index_;
  Pixel lo_{0, 0}, hi_{0, 0};
  int shift_ = 0, columns_ = 1, rows_ = 1;
  std::vector<int> start_, entries_;
};

// Appends the polyline of the link between the centres of hot pixels `met.front()` and
// `met.back()` (met: the hot pixels the link meets, in order), without its first point:
// every consecutive pair is re-routed again until a link meets only its two end pixels.
// The depth bound only guards against a cycle that the iteration's termination proof
// (Halperin & Packer) rules out.
void reroute(const HotPixels& hot, const std::vector<int>& met, std::vector<Vec2>& out,
             SnapRoundingStats& stats, int depth) {
  std::vector<int> sub;
  for (size_t k = 0; k + 1 < met.size(); ++k) {
    const Vec2 a = hot.centre(met[k]), b = hot.centre(met[k + 1]);
    hot.met_by(a, b, sub);
    if (sub.size() > 2 && depth < 32 && sub.front() == met[k] && sub.back() == met[k + 1]) {
      ++stats.reroutes;
      reroute(hot, sub, out, stats, depth + 1);
    } else {
      out.push_back(b);
      ++stats.links;
    }
  }
}

}  // namespace

double snap_pixel(double scene_diagonal) {
  return std::exp2(std::floor(std::log2(std::max(1e-9 * scene_diagonal, 1e-300))));
}

std::vector<std::vector<Vec2>> snap_round(const std::vector<SnapSegment>& segments, double pixel,
                                          SnapRoundingStats* stats_out) {
  SnapRoundingStats stats;
  HotPixels hot(pixel);
  // Hot pixels of crossings. Only a proper crossing (each segment strictly on both sides
  // of the other's line) can make a pixel hot that no end point already makes hot: where
  // two segments touch, one's end point lies on the other, and where collinear segments
  // overlap the overlap's ends are end points. Candidate pairs are those whose closed
  // bounding boxes meet (CGAL's box intersection, O(n log n + pairs)); the sides are CGAL's
  // filtered orientation on the doubles (exact).
  // (Boxes keep a pointer to their segment: the self-intersection copies the boxes, and
  // the pointer is the identity that tells a pair from a box and its copy.)
  using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 2, const SnapSegment*>;
  std::vector<Box> boxes;
  boxes.reserve(segments.size());
  for (size_t k = 0; k < segments.size(); ++k) {
    const SnapSegment& s = segments[k];
    hot.add(s.a);
    hot.add(s.b);
    if (s.a.x == s.b.x && s.a.y == s.b.y) continue;
    boxes.emplace_back(CGAL::Bbox_2(std::min(s.a.x, s.b.x), std::min(s.a.y, s.b.y), std::max(s.a.x, s.b.x),
                                    std::max(s.a.y, s.b.y)),
                       &s);
  }
  long long crossings = 0;
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& p, const Box& q) {
    const SnapSegment& s = *p.handle();
    const SnapSegment& t = *q.handle();
    if (!properly_cross(s, t)) return;
    ++crossings;
    hot.add(crossing_pixel(s, t, pixel));
  });
  stats.intersections = crossings;
  stats.hot_pixels = (long long)hot.size();
  hot.build_buckets();

  std::vector<std::vector<Vec2>> out(segments.size());
  std::vector<int> met;
  for (size_t s = 0; s < segments.size(); ++s) {
    hot.met_by(segments[s].a, segments[s].b, met);
    // The pixels are half-open, so the first and last are the end points' own pixels; the
    // check only guards the order against a segment degenerate to a point.
    const auto first = std::find(met.begin(), met.end(), hot.index_of(segments[s].a));
    const auto last = std::find(first, met.end(), hot.index_of(segments[s].b));
    if (last == met.end())  // cannot happen (both pixels are hot and met, in this order)
      met = {hot.index_of(segments[s].a), hot.index_of(segments[s].b)};
    else
      met = std::vector<int>(first, last + 1);
    out[s].push_back(hot.centre(met.front()));
    if (met.size() > 1) reroute(hot, met, out[s], stats, 0);
  }
  if (stats_out) *stats_out = stats;
  return out;
}

}  // namespace penumbra
