// Iterated snap rounding (aspect/snap_rounding.hpp): the guarantees the σ-aspect graph's
// arrangements rely on, checked by brute force over every hot pixel and every pair of output
// links, and the output compared with CGAL::snap_rounding_2 (the same algorithm, slower).
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Snap_rounding_2.h>
#include <CGAL/Snap_rounding_traits_2.h>

#include <cmath>
#include <list>
#include <random>
#include <set>

#include "penumbra/aspect/snap_rounding.hpp"

using namespace penumbra;
using K = CGAL::Epeck;

namespace {

constexpr double kPixel = 1.0 / 1024;  // a power of two

bool same(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }

long long index_of(double x) { return (long long)std::floor(x / kPixel + 0.5); }

// Hot pixels by definition: those holding an end point or an intersection of two segments.
std::set<std::pair<long long, long long>> hot_pixels(const std::vector<SnapSegment>& segs) {
  std::set<std::pair<long long, long long>> hot;
  auto add = [&](double x, double y) { hot.insert({index_of(x), index_of(y)}); };
  std::vector<K::Segment_2> ks;
  for (const auto& s : segs) {
    add(s.a.x, s.a.y);
    add(s.b.x, s.b.y);
    ks.emplace_back(K::Point_2(s.a.x, s.a.y), K::Point_2(s.b.x, s.b.y));
  }
  for (size_t i = 0; i < ks.size(); ++i)
    for (size_t j = i + 1; j < ks.size(); ++j)
      if (auto r = CGAL::intersection(ks[i], ks[j])) {
        if (const auto* p = boost::get<K::Point_2>(&*r)) {
          add(CGAL::to_double(p->x()), CGAL::to_double(p->y()));
        } else {
          const auto* e = boost::get<K::Segment_2>(&*r);
          add(CGAL::to_double(e->source().x()), CGAL::to_double(e->source().y()));
          add(CGAL::to_double(e->target().x()), CGAL::to_double(e->target().y()));
        }
      }
  return hot;
}

// Does the segment meet the interior of the pixel? (Brute force, exact.)
bool meets_interior(Vec2 a, Vec2 b, long long i, long long j) {
  const double x0 = (i - 0.5) * kPixel, x1 = (i + 0.5) * kPixel, y0 = (j - 0.5) * kPixel, y1 = (j + 0.5) * kPixel;
  const K::Segment_2 s(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y));
  const K::Iso_rectangle_2 box(K::Point_2(x0, y0), K::Point_2(x1, y1));
  const auto r = CGAL::intersection(s, box);
  if (!r) return false;
  auto inside = [&](const K::Point_2& p) { return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1; };
  if (const auto* p = boost::get<K::Point_2>(&*r)) return inside(*p);
  const auto* e = boost::get<K::Segment_2>(&*r);
  return inside(CGAL::midpoint(e->source(), e->target()));
}

std::vector<SnapSegment> random_segments(int n, unsigned seed, double size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, size);
  std::vector<SnapSegment> segs;
  for (int k = 0; k < n; ++k) segs.push_back({{u(rng), u(rng)}, {u(rng), u(rng)}});
  return segs;
}

// Near-misses as the casters make them: segments meant to meet, off by a rounding, with
// end points on pixel boundaries, along grid lines, and through pixel corners.
std::vector<SnapSegment> degenerate_segments() {
  const double e = 1e-12, p = kPixel;
  return {
      {{0, 0}, {1, 0}},                    // a face edge along the u axis
      {{0.25, 0.5}, {0.3, -e}},            // ends a rounding below it
      {{0.6, 0.5}, {0.6 + e, e}},          // ends a rounding above it
      {{0, 0}, {0, 1}},                    // the edge along v
      {{0.5, 0.5}, {-e, 0.75}},            // ends just outside it
      {{0.1, 0.1}, {0.9, 0.9}},            // three lines nearly through one point
      {{0.1, 0.9}, {0.9, 0.1 + e}},
      {{0.5 + e, 0.05}, {0.5, 0.95}},
      {{0.5 * p, 0.2}, {0.5 * p, 0.8}},    // along a pixel boundary
      {{0.2, 2.5 * p}, {0.8, 2.5 * p}},
      {{0.5 * p, 0.5 * p}, {0.9, 0.9 + p}},  // from a pixel corner
      {{0.3, 0.3}, {0.3, 0.3 + 0.1 * p}},  // shorter than a pixel
      {{0.2, 0.7}, {0.7, 0.7}},            // collinear overlapping pieces
      {{0.4, 0.7}, {0.95, 0.7 + e}},
  };
}

// The guarantees, checked by brute force on the output of one input.
void check_guarantees(const std::vector<SnapSegment>& segs) {
  const auto out = snap_round(segs, kPixel);
  ASSERT_EQ(out.size(), segs.size());
  const auto hot = hot_pixels(segs);
  auto centre = [](std::pair<long long, long long> h) { return Vec2{h.first * kPixel, h.second * kPixel}; };
  std::vector<std::pair<Vec2, Vec2>> links;
  for (size_t s = 0; s < segs.size(); ++s) {
    ASSERT_FALSE(out[s].empty());
    // End points snap to their own pixels' centres.
    EXPECT_TRUE(same(out[s].front(), centre({index_of(segs[s].a.x), index_of(segs[s].a.y)}))) << "segment " << s;
    EXPECT_TRUE(same(out[s].back(), centre({index_of(segs[s].b.x), index_of(segs[s].b.y)}))) << "segment " << s;
    for (size_t k = 0; k < out[s].size(); ++k) {
      const Vec2 q = out[s][k];
      // Every vertex is a hot pixel's centre near the input segment. Plain snap rounding
      // keeps it within half a pixel's diagonal; the iteration re-routes links between
      // centres and may drift further (no constant bound in theory; measured at most 1.56
      // pixels here, on 25 segments within 12 pixels — far denser than a face's curves). The
      // graph needs only that the drift stays far below the EEE chord tolerance (1e4 pixels).
      EXPECT_TRUE(hot.count({index_of(q.x), index_of(q.y)})) << "segment " << s;
      EXPECT_TRUE(same(q, centre({index_of(q.x), index_of(q.y)})));
      const Vec2 a = segs[s].a, b = segs[s].b;
      const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
      const double t = len2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / len2, 0.0, 1.0) : 0;
      EXPECT_LE(std::hypot(q.x - a.x - t * dx, q.y - a.y - t * dy), 4 * kPixel) << "segment " << s;
      if (k + 1 < out[s].size()) links.push_back({q, out[s][k + 1]});
    }
  }
  // Iterated: no link passes through the interior of a hot pixel other than its ends'.
  for (const auto& [a, b] : links)
    for (const auto& h : hot) {
      const Vec2 c = centre(h);
      if (same(c, a) || same(c, b)) continue;
      EXPECT_FALSE(meets_interior(a, b, h.first, h.second))
          << "link (" << a.x << "," << a.y << ")-(" << b.x << "," << b.y << ") crosses hot pixel " << h.first << "," << h.second;
    }
  // Output links meet only at shared vertices (or overlap along a common line).
  for (size_t i = 0; i < links.size(); ++i)
    for (size_t j = i + 1; j < links.size(); ++j) {
      const K::Segment_2 s(K::Point_2(links[i].first.x, links[i].first.y), K::Point_2(links[i].second.x, links[i].second.y));
      const K::Segment_2 t(K::Point_2(links[j].first.x, links[j].first.y), K::Point_2(links[j].second.x, links[j].second.y));
      const auto r = CGAL::intersection(s, t);
      if (!r) continue;
      if (const auto* p = boost::get<K::Point_2>(&*r)) {
        const bool at_vertex = *p == s.source() || *p == s.target() || *p == t.source() || *p == t.target();
        EXPECT_TRUE(at_vertex) << "links " << i << " and " << j << " cross at (" << CGAL::to_double(p->x()) << ","
                               << CGAL::to_double(p->y()) << ")";
      }
    }
}

}  // namespace

TEST(SnapRounding, SnapPixelIsAPowerOfTwoBelowTheTolerance) {
  for (double d : {1e-6, 0.37, 1.0, 6.18, 1e4, 3e7}) {
    const double p = snap_pixel(d);
    EXPECT_LE(p, 1e-9 * d);
    EXPECT_GT(2 * p, 1e-9 * d);
    int e;
    EXPECT_EQ(std::frexp(p, &e), 0.5) << p;
  }
}

TEST(SnapRounding, NearMissesMeet) {
  const auto segs = degenerate_segments();
  const auto out = snap_round(segs, kPixel);
  auto passes = [&](int s, Vec2 q) {
    for (const Vec2& v : out[s]) if (same(v, q)) return true;
    return false;
  };
  // The T-junctions a rounding off the face edges end on a vertex of the edge's polyline.
  EXPECT_TRUE(passes(0, out[1].back()));
  EXPECT_TRUE(passes(0, out[2].back()));
  EXPECT_TRUE(passes(3, out[4].back()));
  // The collinear pieces share the overlap's vertices.
  EXPECT_TRUE(passes(12, out[13].front()));
  EXPECT_TRUE(passes(13, out[12].back()));
  // A segment inside one pixel is a single point.
  EXPECT_EQ(out[11].size(), 1u);
  check_guarantees(segs);
}

TEST(SnapRounding, GuaranteesOnRandomSegments) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    // A few pixels across (many hot pixels per segment) and a hundred (long segments).
    check_guarantees(random_segments(25, seed, 12 * kPixel));
    check_guarantees(random_segments(40, seed, 100 * kPixel));
  }
}

TEST(SnapRounding, EqualsCgalSnapRounding) {
  // CGAL's pixels are [i, i+1)·pixel; ours are shifted by half a pixel, so CGAL gets the
  // input shifted by half a pixel (rounded — it matters only for a coordinate within a
  // rounding of a pixel boundary, which random doubles never are).
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto segs = random_segments(150, seed, 200 * kPixel);
    const auto ours = snap_round(segs, kPixel);
    std::vector<K::Segment_2> shifted;
    const double h = 0.5 * kPixel;
    for (const auto& s : segs) shifted.emplace_back(K::Point_2(s.a.x + h, s.a.y + h), K::Point_2(s.b.x + h, s.b.y + h));
    std::list<std::list<K::Point_2>> theirs;
    CGAL::snap_rounding_2<CGAL::Snap_rounding_traits_2<K>>(shifted.begin(), shifted.end(), theirs, K::FT(kPixel), true, false, 1);
    ASSERT_EQ(theirs.size(), ours.size());
    size_t s = 0, equal = 0;
    for (const auto& pl : theirs) {
      bool eq = pl.size() == ours[s].size();
      size_t k = 0;
      for (auto it = pl.begin(); eq && it != pl.end(); ++it, ++k)
        eq = CGAL::to_double(it->x()) - h == ours[s][k].x && CGAL::to_double(it->y()) - h == ours[s][k].y;
      equal += eq;
      ++s;
    }
    EXPECT_EQ(equal, ours.size()) << "seed " << seed;
  }
}

// The index of the pixel holding an exact coordinate, by exact comparisons (to_double can
// round a coordinate a rounding off a pixel boundary onto it).
long long exact_index_of(const K::FT& x) {
  long long i = index_of(CGAL::to_double(x));
  while (x < K::FT((i - 0.5) * kPixel)) --i;
  while (!(x < K::FT((i + 0.5) * kPixel))) ++i;
  return i;
}

// The crossings' hot pixels where a crossing lies exactly on a pixel boundary, or a
// rounding off one: the pixel from the interval enclosure of the crossing cannot decide
// there, and the exact point must (the half-open pixel above the boundary, or the one the
// rounding puts it in). Every hot pixel is a vertex of the output (a crossing's pixel is
// met by both segments) and every vertex is hot, so the output's vertices must be the hot
// pixels, here found exactly from every pair's exact intersection.
TEST(SnapRounding, CrossingsOnPixelBoundariesFindTheirPixels) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(-200, 200), step(1, 64);
  const double p = kPixel;
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE(trial);
    std::vector<SnapSegment> segs;
    for (int k = 0; k < 12; ++k) {
      // (X, Y) on a pixel boundary in x, in y or both; two segments symmetric about it
      // (so they cross exactly there) with end points off it by multiples of p / 64
      // (exact), and a third segment a rounding to the right of the first, crossing the
      // second a rounding off the boundary.
      const double X = (cell(rng) + 0.5) * p, Y = (k % 2 ? cell(rng) + 0.5 : double(cell(rng))) * p;
      const double u1 = step(rng) * p / 64 * 37, v1 = step(rng) * p / 64 * 11;
      const double u2 = step(rng) * p / 64 * 5, v2 = -step(rng) * p / 64 * 29;
      segs.push_back({{X - u1, Y - v1}, {X + u1, Y + v1}});
      segs.push_back({{X - u2, Y - v2}, {X + u2, Y + v2}});
      const double e = std::nextafter(X, INFINITY) - X;
      segs.push_back({{X - u1 + e, Y - v1}, {X + u1 + e, Y + v1}});
    }
    std::set<std::pair<long long, long long>> hot;
    std::vector<K::Segment_2> ks;
    for (const auto& s : segs) {
      hot.insert({index_of(s.a.x), index_of(s.a.y)});
      hot.insert({index_of(s.b.x), index_of(s.b.y)});
      ks.emplace_back(K::Point_2(s.a.x, s.a.y), K::Point_2(s.b.x, s.b.y));
    }
    for (size_t i = 0; i < ks.size(); ++i)
      for (size_t j = i + 1; j < ks.size(); ++j)
        if (auto r = CGAL::intersection(ks[i], ks[j]))
          if (const auto* q = boost::get<K::Point_2>(&*r)) hot.insert({exact_index_of(q->x()), exact_index_of(q->y())});
    const auto out = snap_round(segs, kPixel);
    std::set<std::pair<long long, long long>> vertices;
    for (const auto& pl : out)
      for (const Vec2& q : pl) vertices.insert({index_of(q.x), index_of(q.y)});
    EXPECT_EQ(vertices, hot);
  }
}
