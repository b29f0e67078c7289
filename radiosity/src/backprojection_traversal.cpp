#include "penumbra/radiosity/backprojection_traversal.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <span>
#include <tuple>
#include <type_traits>
#include <unordered_map>

#include "penumbra/aspect/backprojection.hpp"
#include "penumbra/aspect/light_polygon.hpp"

namespace penumbra {
namespace {

using Kind = Generator::Kind;
using Cycle = std::vector<Generator>;
// A structure as its cycles, which live elsewhere (a materialized structure, a candidate
// set's pool): the walk's candidates share all but one or two cycles with their parent.
using View = std::span<const Cycle* const>;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// In place: the candidates' cycles are built in reused buffers.
void merge_repeats(Cycle& c) {
  size_t n = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (n == 0 || c[n - 1] != c[i]) c[n++] = c[i];
  while (n > 1 && c[0] == c[n - 1]) --n;
  c.resize(n);
}

// The order of Generator's defaulted <=> (kind, then id) and the lexicographic orders it
// induces on cycles and on structures (as views), written out: std::vector's operators go
// through a synthesized three-way comparison per element that the compiler does not
// inline, and these comparisons were the walk's hottest code.
inline int compare(Generator x, Generator y) {
  if (x.kind != y.kind) return x.kind < y.kind ? -1 : 1;
  return x.id < y.id ? -1 : x.id > y.id ? 1 : 0;
}
inline int compare(const Cycle& a, const Cycle& b) {
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i)
    if (const int c = compare(a[i], b[i])) return c;
  return a.size() < b.size() ? -1 : a.size() > b.size() ? 1 : 0;
}
inline int compare(View a, View b) {
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i)
    if (const int c = compare(*a[i], *b[i])) return c;
  return a.size() < b.size() ? -1 : a.size() > b.size() ? 1 : 0;
}
// s's cycles as a view (in `buf`).
View view_of(const Structure& s, std::vector<const Cycle*>& buf) {
  buf.clear();
  for (const Cycle& c : s) buf.push_back(&c);
  return buf;
}
Structure materialize(View v) {
  Structure s;
  s.reserve(v.size());
  for (const Cycle* c : v) s.push_back(*c);
  return s;
}
struct CycleLess {
  bool operator()(const Cycle& a, const Cycle& b) const { return compare(a, b) < 0; }
};

inline uint64_t mix64(uint64_t h) {
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  return h ^ (h >> 33);
}
inline uint64_t key_of(Generator g) { return (uint64_t(uint8_t(g.kind)) << 32) | uint32_t(g.id); }
// Memo and candidate keys: the validator's caches are looked up once per candidate cycle.
uint64_t hash_of(const Cycle& c) {
  uint64_t h = 0x9E3779B97F4A7C15ull ^ c.size();
  for (const Generator& g : c) h = mix64(h ^ key_of(g));
  return h;
}

uint32_t pack(Generator g) { return (uint32_t(g.kind) << 28) | (uint32_t(g.id + 1) & 0x0FFFFFFFu); }
Generator unpack(uint32_t p) { return Generator{Kind(p >> 28), int(p & 0x0FFFFFFFu) - 1}; }
constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr size_t kBeam = 24; // second-step candidates expanded per region
constexpr int kHalvedFace = 2000;  // regions from which a face is walked as two halves

// ---------------------------------------------------------------------------------------
// The scene seen from σ: what the candidates' validation needs, precomputed once.

struct Context {
  const Polyhedra& mesh;
  const LightPolygon& L;
  double scale = 1;   // σ's size
  double diag = 1;    // the scene's
  std::vector<std::vector<int>> vertex_edges, face_edges;
  std::vector<std::vector<std::pair<int, Vec3>>> edge_inward;  // (face, direction into it)
  std::vector<char> face_occludes, face_crosses;               // some part in front of σ; cut by σ's plane
  std::vector<std::array<int, 2>> light_vertex_edges;          // flattened σ vertex → its two edges
  std::vector<std::array<Vec2, 2>> light_edges;                // flattened σ edge → its end points
  std::vector<Vec2> probes;                                    // points of σ for the global check

  Context(const Polyhedra& m, const LightPolygon& l) : mesh(m), L(l) {
    scale = std::sqrt(std::max(L.area, 1e-300));
    diag = std::max(mesh.diagonal(), 1e-300);
    const double eps = 1e-9 * diag;
    vertex_edges.resize(mesh.vertices.size());
    std::unordered_map<uint64_t, int> edge_of;
    for (int e = 0; e < int(mesh.edges.size()); ++e) {
      const Edge& E = mesh.edges[e];
      vertex_edges[E.v0].push_back(e);
      vertex_edges[E.v1].push_back(e);
      edge_of[(uint64_t(std::min(E.v0, E.v1)) << 32) | uint64_t(std::max(E.v0, E.v1))] = e;
    }
    face_edges.resize(mesh.faces.size());
    face_occludes.assign(mesh.faces.size(), 0);
    face_crosses.assign(mesh.faces.size(), 0);
    edge_inward.resize(mesh.edges.size());
    for (int f = 0; f < int(mesh.faces.size()); ++f) {
      const Face& F = mesh.faces[f];
      bool above = false, below = false;
      for (const auto& loop : F.loops)
        for (int v : loop) {
          const double h = L.height(mesh.vertices[v]);
          above |= h > eps;
          below |= h < -eps;
        }
      face_occludes[f] = f != L.face && above;
      face_crosses[f] = f != L.face && above && below;
      for (const auto& loop : F.loops)
        for (size_t i = 0; i < loop.size(); ++i) {
          const int a = loop[i], b = loop[(i + 1) % loop.size()];
          auto it = edge_of.find((uint64_t(std::min(a, b)) << 32) | uint64_t(std::max(a, b)));
          if (it == edge_of.end()) continue;
          face_edges[f].push_back(it->second);
          if (face_occludes[f])
            edge_inward[it->second].push_back({f, cross(F.normal, mesh.vertices[b] - mesh.vertices[a])});
        }
    }
    int base = 0;
    for (const auto& loop : L.loops_2d) {
      const int m = int(loop.size());
      for (int i = 0; i < m; ++i) {
        light_vertex_edges.push_back({base + (i + m - 1) % m, base + i});
        light_edges.push_back({loop[i], loop[(i + 1) % m]});
      }
      base += m;
    }
    Vec2 c{0, 0};
    double w = 0;
    for (const auto& t : L.triangles) {
      const Vec2 a = L.to_2d(t[0]), b = L.to_2d(t[1]), d = L.to_2d(t[2]);
      const Vec2 g{(a.x + b.x + d.x) / 3, (a.y + b.y + d.y) / 3};
      const double area = std::fabs((b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y));
      c.x += area * g.x; c.y += area * g.y; w += area;
      if (probes.size() < 4) probes.push_back(g);
    }
    // Just inside each of σ's corners (where a corner newly seen or hidden shows first).
    for (const auto& loop : L.loops_2d)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 p = loop[(i + loop.size() - 1) % loop.size()], v = loop[i], n = loop[(i + 1) % loop.size()];
        const double lp = std::hypot(p.x - v.x, p.y - v.y), ln = std::hypot(n.x - v.x, n.y - v.y);
        if (!(lp > 0) || !(ln > 0)) continue;
        const Vec2 d{(p.x - v.x) / lp + (n.x - v.x) / ln, (p.y - v.y) / lp + (n.y - v.y) / ln};
        const double ld = std::hypot(d.x, d.y);
        if (!(ld > 0)) continue;
        const Vec2 x{v.x + 1e-7 * scale * d.x / ld, v.y + 1e-7 * scale * d.y / ld};
        if (L.contains(x)) probes.push_back(x);
      }
    if (w > 0) {
      c = {c.x / w, c.y / w};
      if (L.contains(c)) probes.push_back(c);
      for (const Vec2& h : L.hull_2d) {
        const Vec2 p{0.5 * (c.x + h.x), 0.5 * (c.y + h.y)};
        if (L.contains(p)) probes.push_back(p);
      }
    }
  }

  /// The generators a curve's features can bring into or take out of a structure.
  void generators_of(const Curve& c, std::vector<Generator>& out) const {
    auto faces_of_edge = [&](int e) {
      for (int f : mesh.edges[e].faces)
        if (face_crosses[f]) out.push_back({Kind::face_in_light_plane, f});
    };
    for (int i = 0; i < c.generator_count; ++i) {
      const Feature& ft = c.generators[i];
      switch (ft.type) {
        case Feature::Type::light_vertex:
          if (ft.id >= 0 && ft.id < int(light_vertex_edges.size()))
            for (int k : light_vertex_edges[ft.id]) out.push_back({Kind::light_edge, k});
          break;
        case Feature::Type::light_edge: out.push_back({Kind::light_edge, ft.id}); break;
        case Feature::Type::scene_vertex:
          for (int e : vertex_edges[ft.id]) {
            out.push_back({Kind::scene_edge, e});
            faces_of_edge(e);
          }
          break;
        case Feature::Type::scene_edge:
          out.push_back({Kind::scene_edge, ft.id});
          faces_of_edge(ft.id);
          break;
        case Feature::Type::scene_face:
          if (face_crosses[ft.id]) out.push_back({Kind::face_in_light_plane, ft.id});
          for (int e : face_edges[ft.id]) out.push_back({Kind::scene_edge, e});
          break;
      }
    }
  }

  /// Whether the open segment q → x (x on σ's plane) passes through face f's interior,
  /// more than a margin from its boundary.
  bool blocks(int f, Vec3 q, Vec3 x) const { return block_state(f, q, x, true) > 0; }
  /// 1: through the interior; 0: within the margin of its boundary; -1: misses it. With
  /// `only_interior`, -1 also for a point outside within the margin: then a point outside
  /// (winding 0) is told without measuring its distance to every edge (a hypot each).
  int block_state(int f, Vec3 q, Vec3 x, bool only_interior = false) const {
    const Face& F = mesh.faces[f];
    const double hq = dot(F.normal, q) - F.offset, hx = dot(F.normal, x) - F.offset;
    const double tiny = 1e-12 * diag;
    if (!((hq > tiny && hx < -tiny) || (hq < -tiny && hx > tiny))) return -1;
    const Vec3 p = q + (hq / (hq - hx)) * (x - q);
    if (p.x < F.bounds.lo.x - tiny || p.x > F.bounds.hi.x + tiny || p.y < F.bounds.lo.y - tiny ||
        p.y > F.bounds.hi.y + tiny || p.z < F.bounds.lo.z - tiny || p.z > F.bounds.hi.z + tiny)
      return -1;
    // Drop the normal's dominant axis.
    const Vec3 an{std::fabs(F.normal.x), std::fabs(F.normal.y), std::fabs(F.normal.z)};
    const int axis = an.x >= an.y && an.x >= an.z ? 0 : an.y >= an.z ? 1 : 2;
    auto to2 = [axis](Vec3 v) { return axis == 0 ? Vec2{v.y, v.z} : axis == 1 ? Vec2{v.z, v.x} : Vec2{v.x, v.y}; };
    const Vec2 P = to2(p);
    if (only_interior) {
      int w = 0;
      for (const auto& loop : F.loops)
        for (size_t i = 0; i < loop.size(); ++i) {
          const Vec2 a = to2(mesh.vertices[loop[i]]), b = to2(mesh.vertices[loop[(i + 1) % loop.size()]]);
          const double side = (b.x - a.x) * (P.y - a.y) - (P.x - a.x) * (b.y - a.y);
          if (a.y <= P.y) { if (b.y > P.y && side > 0) ++w; }
          else if (b.y <= P.y && side < 0) --w;
        }
      if (w == 0) return -1;
    }
    const double margin = 1e-9 * diag;
    int winding = 0;
    for (const auto& loop : F.loops)
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 a = to2(mesh.vertices[loop[i]]), b = to2(mesh.vertices[loop[(i + 1) % loop.size()]]);
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        double t = l2 > 0 ? ((P.x - a.x) * dx + (P.y - a.y) * dy) / l2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        const double ex = P.x - a.x - t * dx, ey = P.y - a.y - t * dy;  // (no hypot: hot)
        if (ex * ex + ey * ey <= margin * margin) return 0;
        const double side = dx * (P.y - a.y) - (P.x - a.x) * dy;
        if (a.y <= P.y) { if (b.y > P.y && side > 0) ++winding; }
        else if (b.y <= P.y && side < 0) --winding;
      }
    return winding != 0 ? 1 : -1;
  }
};

// A generator's line in σ's frame at q, a·x + b·y + c with (a, b) unit, oriented so that
// the visible side is positive (`oriented` false when that could not be told).
struct Line {
  double a = 0, b = 0, c = 1;
  bool ok = false, oriented = true;
  double at(Vec2 x) const { return a * x.x + b * x.y + c; }
};

Line line_of(const Context& C, Generator g, Vec3 q, Vec3 n) {
  const LightPolygon& L = C.L;
  Line l;
  auto plane = [&](Vec3 m, Vec3 x0) { l.a = dot(m, L.u); l.b = dot(m, L.v); l.c = dot(m, L.origin - x0); };
  switch (g.kind) {
    case Kind::light_edge: {
      if (g.id < 0 || g.id >= int(C.light_edges.size())) return l;
      const Vec2 a = C.light_edges[g.id][0], b = C.light_edges[g.id][1];
      l.a = -(b.y - a.y); l.b = b.x - a.x; l.c = -(l.a * a.x + l.b * a.y);
      break;
    }
    case Kind::scene_edge: {
      if (g.id < 0 || g.id >= int(C.mesh.edges.size())) return l;
      const Vec3 a = C.mesh.vertices[C.mesh.edges[g.id].v0], b = C.mesh.vertices[C.mesh.edges[g.id].v1];
      const Vec3 m = cross(a - q, b - a);
      plane(m, q);
      // The occluding faces lie on one side of Π(q, e) near e; the visible side is the other.
      int side = 0;
      for (const auto& [f, inward] : C.edge_inward[g.id]) {
        const double s = dot(m, inward);
        if (std::fabs(s) <= 1e-14 * length(m) * length(inward)) continue;
        const int sg = s > 0 ? 1 : -1;
        if (side == 0) side = sg;
        else if (side != sg) return l;  // not a silhouette from q
      }
      if (side == 0) l.oriented = false;
      else if (side > 0) { l.a = -l.a; l.b = -l.b; l.c = -l.c; }
      break;
    }
    case Kind::horizon: plane(n, q); break;
    case Kind::face_in_light_plane: {
      if (g.id < 0 || g.id >= int(C.mesh.faces.size())) return l;
      const Face& f = C.mesh.faces[g.id];
      l.a = dot(f.normal, L.u); l.b = dot(f.normal, L.v); l.c = dot(f.normal, L.origin) - f.offset;
      const double hq = dot(f.normal, q) - f.offset;
      if (std::fabs(hq) <= 1e-12 * C.diag) return l;
      if (hq < 0) { l.a = -l.a; l.b = -l.b; l.c = -l.c; }
      break;
    }
    case Kind::unknown: return l;
  }
  const double len = std::hypot(l.a, l.b);
  if (!(len > 0) || !std::isfinite(len)) return l;
  l.a /= len; l.b /= len; l.c /= len;
  l.ok = true;
  return l;
}

bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto orient = [](Vec2 p, Vec2 q, Vec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// A candidate cycle instantiated at q: its vertices on σ's plane and its signed area.
struct Ring2 {
  std::vector<Vec2> pts;
  double area = 0;
  size_t segments = size_t(-1);  // its entries in ValidatorMemo::segments, once computed
};

// What one ring contributes to the check of one projected occluder edge: the parameters
// where it crosses the edge, and its winding number (and nearness, once asked) at the
// edge's midpoint, which is where the check looks when no ring crosses the edge.
struct SegmentHits {
  uint32_t begin = 0, count = 0;  // in ValidatorMemo::hits
  int winding = 0;
  int8_t near = -1;               // distance to the midpoint ≤ the margin; -1: not computed
};

// Open-addressing hash tables for the validator's memos, kept per thread from region to
// region: cleared in O(1) (a stamp per slot), never freed. A region's candidates look up
// tens of thousands of cycles, and an allocation per entry (hash node, key copy, ring) was
// a third of the walk's time.
// The slots shared by both: linear probing from hash(slot), an entry per slot whose stamp
// is the table's (any other stamp: empty), grown at half load to a power of two ≥ kMin.
template <class Slot, size_t kMin, class Hash>
class StampedSlots {
 public:
  void clear() {
    count_ = 0;
    if (++stamp_ == 0) {
      for (Slot& x : slots_) x.stamp = 0;
      stamp_ = 1;
    }
  }
  /// The first slot from probe start h that `match` accepts, or null at an empty one.
  template <class Match>
  const Slot* find(uint64_t h, Match&& match) const {
    if (slots_.empty()) return nullptr;
    const size_t mask = slots_.size() - 1;
    for (size_t i = size_t(h) & mask;; i = (i + 1) & mask) {
      const Slot& x = slots_[i];
      if (x.stamp != stamp_) return nullptr;
      if (match(x)) return &x;
    }
  }
  void insert(Slot x) {  // its key not in the table
    if (2 * (count_ + 1) > slots_.size()) grow();
    x.stamp = stamp_;
    place(x);
    ++count_;
  }

 private:
  void place(const Slot& x) {
    const size_t mask = slots_.size() - 1;
    size_t i = size_t(Hash{}(x)) & mask;
    while (slots_[i].stamp == stamp_) i = (i + 1) & mask;
    slots_[i] = x;
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(kMin, 2 * old.size()), Slot{});
    for (const Slot& x : old)
      if (x.stamp == stamp_) place(x);
  }
  std::vector<Slot> slots_;
  size_t count_ = 0;
  uint32_t stamp_ = 1;
};

class CycleTable {  // cycle → int, the cycles kept in one pool
 public:
  void clear() {
    pool_.clear();
    slots_.clear();
  }
  /// The value stored for c (whose hash_of is h), or null.
  const int* find(const Cycle& c, uint64_t h) const {
    const Slot* x = slots_.find(h, [&](const Slot& x) {
      return x.hash == h && x.size == c.size() && std::equal(c.begin(), c.end(), pool_.begin() + x.offset);
    });
    return x ? &x->value : nullptr;
  }
  /// Stores c's value (c not in the table).
  void insert(const Cycle& c, uint64_t h, int value) {
    slots_.insert({h, uint32_t(pool_.size()), uint32_t(c.size()), 0, value});
    pool_.insert(pool_.end(), c.begin(), c.end());
  }

 private:
  struct Slot {
    uint64_t hash = 0;
    uint32_t offset = 0, size = 0, stamp = 0;
    int value = 0;
  };
  struct Hash {
    uint64_t operator()(const Slot& x) const { return x.hash; }
  };
  StampedSlots<Slot, 1024, Hash> slots_;
  std::vector<Generator> pool_;
};

class KeyTable {  // 64-bit key → 32-bit value
 public:
  void clear() { slots_.clear(); }
  const uint32_t* find(uint64_t key) const {
    const Slot* x = slots_.find(mix64(key), [&](const Slot& x) { return x.key == key; });
    return x ? &x->value : nullptr;
  }
  void insert(uint64_t key, uint32_t value) { slots_.insert({key, 0, value}); }  // key not in the table

 private:
  struct Slot {
    uint64_t key = 0;
    uint32_t stamp = 0, value = 0;
  };
  struct Hash {
    uint64_t operator()(const Slot& x) const { return mix64(x.key); }
  };
  StampedSlots<Slot, 256, Hash> slots_;
};

// What a Validator memoizes, owned by the thread that walks a face and handed from one
// region's validator to the next.
struct ValidatorMemo {
  KeyTable lines;             // key_of(generator) → index in line_store
  std::deque<Line> line_store;  // a deque: references stay valid as it grows
  KeyTable vertices;          // the pair's packed generators → verdict
  CycleTable cycles;          // → index in rings, -1: invalid
  CycleTable defects;
  std::deque<Ring2> rings;    // the first used_rings are this region's; the rest keep their buffers
  size_t used_rings = 0;
  std::vector<SegmentHits> segments;  // per ring (once asked), one per projected occluder edge
  std::vector<double> hits;
  void clear() {
    segments.clear();
    hits.clear();
    lines.clear();
    line_store.clear();
    vertices.clear();
    cycles.clear();
    defects.clear();
    used_rings = 0;
  }
};

// Validation of candidate structures at one point q, with per-generator lines, per-vertex
// verdicts and per-cycle verdicts memoized across the candidates (in `memo`, cleared).
class Validator {
 public:
  Validator(const Context& C, ValidatorMemo& memo, Vec3 q, Vec3 n, int receiver, std::vector<int> local_faces)
      : C_(C), M_(memo), q_(q), n_(n), receiver_(receiver), faces_(std::move(local_faces)) {
    M_.clear();
    // Every occluder whose box meets the box of the shaft from q to σ: the local faces
    // (those of the crossing's features) first, as they are the likeliest to fail a check.
    Box3 shaft;
    shaft.lo = shaft.hi = q_;
    for (const Vec3& h : C_.L.hull) {
      shaft.lo = {std::min(shaft.lo.x, h.x), std::min(shaft.lo.y, h.y), std::min(shaft.lo.z, h.z)};
      shaft.hi = {std::max(shaft.hi.x, h.x), std::max(shaft.hi.y, h.y), std::max(shaft.hi.z, h.z)};
    }
    std::vector<char> local(C_.mesh.faces.size(), 0);
    for (int f : faces_) local[f] = 1;
    for (int f = 0; f < int(C_.mesh.faces.size()); ++f) {
      if (local[f] || f == receiver_ || !C_.face_occludes[f]) continue;
      const Box3& b = C_.mesh.faces[f].bounds;
      if (b.lo.x > shaft.hi.x || b.hi.x < shaft.lo.x || b.lo.y > shaft.hi.y || b.hi.y < shaft.lo.y ||
          b.lo.z > shaft.hi.z || b.hi.z < shaft.lo.z)
        continue;
      faces_.push_back(f);
    }
    // Their edges projected from q onto σ's plane (the part between σ's plane and q): no
    // piece of them may lie strictly inside the visible part.
    const double hq = C_.L.height(q_);
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    for (const Vec2& h : C_.L.hull_2d) {
      bx0 = std::min(bx0, h.x); by0 = std::min(by0, h.y); bx1 = std::max(bx1, h.x); by1 = std::max(by1, h.y);
    }
    std::vector<int> edges;
    for (int f : faces_)
      if (f != receiver_) edges.insert(edges.end(), C_.face_edges[f].begin(), C_.face_edges[f].end());
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (int e : edges) {
      if (C_.mesh.edges[e].flat) continue;
      Vec3 a = C_.mesh.vertices[C_.mesh.edges[e].v0], b = C_.mesh.vertices[C_.mesh.edges[e].v1];
      double ha = C_.L.height(a), hb = C_.L.height(b);
      const double top = hq * (1 - 1e-6);
      // Clip to 0 ≤ h ≤ top.
      auto clip = [&](double level, bool keep_above) {
        const bool ia = keep_above ? ha >= level : ha <= level, ib = keep_above ? hb >= level : hb <= level;
        if (ia && ib) return true;
        if (!ia && !ib) return false;
        const double t = (level - ha) / (hb - ha);
        const Vec3 x = a + t * (b - a);
        if (!ia) { a = x; ha = level; } else { b = x; hb = level; }
        return true;
      };
      if (!(hq > 0) || !clip(0, true) || !clip(top, false)) continue;
      auto project = [&](Vec3 v, double hv) { return C_.L.to_2d(q_ + (hq / (hq - hv)) * (v - q_)); };
      const Vec2 pa = project(a, ha), pb = project(b, hb);
      if (std::max(pa.x, pb.x) < bx0 || std::min(pa.x, pb.x) > bx1 || std::max(pa.y, pb.y) < by0 ||
          std::min(pa.y, pb.y) > by1)
        continue;
      segments_.push_back({pa, pb});
    }
  }

  bool cycle_ok(const Cycle& c) { return cycle(c) != nullptr; }
  /// Whether g has a line at q: a cycle through a generator without one is never valid.
  bool line_ok(Generator g) { return line(g).ok; }

  /// Among valid candidates, the only one consistent with the true visibility (a ray cast
  /// against every face) at points inside the cycles where they differ; -1 if none is.
  int arbitrate(const std::vector<Structure>& cands) {
    std::vector<char> alive(cands.size(), 1);
    std::set<Cycle> all;
    for (const Structure& s : cands) all.insert(s.begin(), s.end());
    for (const Cycle& c : all) {
      bool everywhere = true;
      for (const Structure& s : cands) everywhere &= std::binary_search(s.begin(), s.end(), c);
      if (everywhere) continue;
      const Ring2* r = cycle(c);
      if (!r) continue;
      for (const Vec2& p : interior_points(*r)) {
        std::vector<int> says(cands.size(), 0);
        bool differ = false;
        for (size_t i = 0; i < cands.size(); ++i) {
          says[i] = inside(cands[i], p);
          if (says[i] == 0) { differ = false; break; }
          differ |= says[i] != says[0];
        }
        if (!differ) continue;
        const int truth = visibility(p);
        if (truth == 0) continue;
        for (size_t i = 0; i < cands.size(); ++i)
          if (says[i] != truth) alive[i] = 0;
      }
    }
    int winner = -1, count = 0;
    for (size_t i = 0; i < cands.size(); ++i)
      if (alive[i]) { winner = int(i); ++count; }
    return count == 1 ? winner : -1;
  }

  /// How far a structure is from valid: failed checks of its vertices and edges (+1 if
  /// its cycles pass and the structure as a whole does not). 0 exactly when valid.
  int defects(View s) {
    int d = 0;
    for (const Cycle* c : s) d += cycle_defects(*c);
    if (d == 0 && !valid(s)) d = 1;
    return d;
  }

  bool valid(View s) {
    if (s.empty()) return empty_valid();
    double area = 0;
    std::vector<const Ring2*>& rings = valid_rings_;
    rings.clear();
    for (const Cycle* c : s) {
      const Ring2* r = cycle(*c);
      if (!r) return false;
      area += r->area;
      rings.push_back(r);
    }
    const double tol = 1e-9 * C_.L.area;
    if (!(area > 0) || area > C_.L.area + tol) return false;
    // Holes inside some outer ring; the probes inside exactly where σ is visible (whether
    // inside first: the distances only matter where it disagrees). These before the
    // occluders' edges, which cost the most: the verdict does not depend on the order.
    for (const Ring2* h : rings)
      if (h->area < 0 && winding(rings, h->pts[0], h) <= 0) return false;
    probe_visibility();
    for (size_t i = 0; i < C_.probes.size(); ++i) {
      if (probe_state_[i] == 0) continue;
      const Vec2 p = C_.probes[i];
      const bool inside = winding(rings, p, nullptr) > 0;
      if (inside == (probe_state_[i] > 0)) continue;
      bool near = false;  // too near the boundary to tell
      for (const Ring2* r : rings) near |= distance_to(*r, p) < 1e-9 * C_.scale;
      if (!near) return false;
    }
    // No nearby occluder's projected edge runs through the inside: between the points where
    // the rings cross it, none inside unless within the margin of a ring. What each ring
    // contributes is computed once per ring (candidates share most of their rings); an edge
    // that no ring crosses is decided by the rings' winding at its midpoint.
    const double margin = 1e-9 * C_.scale;
    for (const Ring2* r : rings) segment_hits(*r);
    std::vector<double>& ts = ts_;
    for (size_t k = 0; k < segments_.size(); ++k) {
      size_t crossings = 0;
      int w = 0;
      for (const Ring2* r : rings) {
        const SegmentHits& h = M_.segments[r->segments + k];
        crossings += h.count;
        w += h.winding;
      }
      if (crossings == 0) {
        if (w <= 0) continue;
        bool near = false;
        for (const Ring2* r : rings) near |= near_midpoint(*r, k, margin);
        if (!near) return false;
        continue;
      }
      const auto& [p0, p1] = segments_[k];
      ts.assign({0.0, 1.0});
      for (const Ring2* r : rings) {
        const SegmentHits& h = M_.segments[r->segments + k];
        ts.insert(ts.end(), M_.hits.begin() + h.begin, M_.hits.begin() + h.begin + h.count);
      }
      std::sort(ts.begin(), ts.end());
      for (size_t j = 0; j + 1 < ts.size(); ++j) {
        const double t = 0.5 * (ts[j] + ts[j + 1]);
        const Vec2 m{p0.x + t * (p1.x - p0.x), p0.y + t * (p1.y - p0.y)};
        if (winding(rings, m, nullptr) <= 0) continue;
        bool near = false;
        for (const Ring2* r : rings) near |= distance_to(*r, m) <= margin;
        if (!near) return false;
      }
    }
    return true;
  }

 private:
  const Context& C_;
  ValidatorMemo& M_;
  Vec3 q_, n_;
  int receiver_;
  std::vector<int> faces_;
  std::vector<int> probe_state_;                    // +1 visible, -1 hidden, 0 unknown
  std::vector<std::pair<Vec2, Vec2>> segments_;
  std::vector<const Ring2*> valid_rings_;           // valid()'s buffers
  std::vector<double> ts_;
  std::vector<const Line*> build_lines_, defect_lines_;

  const Line& line(Generator g) {
    const uint64_t k = key_of(g);
    if (const uint32_t* i = M_.lines.find(k)) return M_.line_store[*i];
    M_.lines.insert(k, uint32_t(M_.line_store.size()));
    return M_.line_store.emplace_back(line_of(C_, g, q_, n_));
  }

  // Points strictly inside a ring (either orientation): its vertex average if inside, and
  // the centroids of its corners (three consecutive vertices) that are.
  static std::vector<Vec2> interior_points(const Ring2& r) {
    std::vector<Vec2> out;
    const size_t m = r.pts.size();
    std::vector<const Ring2*> one{&r};
    auto inside_ring = [&](Vec2 p) { return winding(one, p, nullptr) != 0 && distance_to(r, p) > 1e-9 * scale_of(r); };
    Vec2 c{0, 0};
    for (const Vec2& p : r.pts) { c.x += p.x / double(m); c.y += p.y / double(m); }
    if (inside_ring(c)) out.push_back(c);
    for (size_t i = 0; i < m && out.size() < 3; ++i) {
      const Vec2 a = r.pts[i], b = r.pts[(i + 1) % m], d = r.pts[(i + 2) % m];
      const Vec2 g{(a.x + b.x + d.x) / 3, (a.y + b.y + d.y) / 3};
      if (inside_ring(g)) out.push_back(g);
    }
    return out;
  }
  static double scale_of(const Ring2& r) {
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const Vec2& p : r.pts) { x0 = std::min(x0, p.x); y0 = std::min(y0, p.y); x1 = std::max(x1, p.x); y1 = std::max(y1, p.y); }
    return std::max(x1 - x0, y1 - y0);
  }
  // +1 inside the candidate's visible part, -1 outside, 0 too near its boundary to tell.
  int inside(const Structure& s, Vec2 p) {
    std::vector<const Ring2*> rings;
    for (const Cycle& c : s) {
      const Ring2* r = cycle(c);
      if (!r) return 0;
      if (distance_to(*r, p) <= 1e-12 * C_.scale) return 0;
      rings.push_back(r);
    }
    return winding(rings, p, nullptr) > 0 ? 1 : -1;
  }

  static double distance_to(const Ring2& r, Vec2 p) {
    double best = INFINITY;
    for (size_t i = 0; i < r.pts.size(); ++i) {
      const Vec2 a = r.pts[i], b = r.pts[(i + 1) % r.pts.size()];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
      const double ex = p.x - a.x - t * dx, ey = p.y - a.y - t * dy;
      best = std::min(best, ex * ex + ey * ey);
    }
    return std::sqrt(best);
  }

  // Ring r against every projected occluder edge (once per ring): where it crosses each
  // and its winding number at each midpoint.
  void segment_hits(const Ring2& r) {
    if (r.segments != size_t(-1)) return;
    const_cast<Ring2&>(r).segments = M_.segments.size();
    const std::vector<const Ring2*> one{&r};
    for (const auto& [p0, p1] : segments_) {
      SegmentHits h;
      h.begin = uint32_t(M_.hits.size());
      for (size_t i = 0; i < r.pts.size(); ++i) {
        const Vec2 a = r.pts[i], b = r.pts[(i + 1) % r.pts.size()];
        const double dx = p1.x - p0.x, dy = p1.y - p0.y, ex = b.x - a.x, ey = b.y - a.y;
        const double den = dx * ey - dy * ex;
        if (den == 0) continue;
        const double t = ((a.x - p0.x) * ey - (a.y - p0.y) * ex) / den;
        const double u = ((a.x - p0.x) * dy - (a.y - p0.y) * dx) / den;
        if (t > 0 && t < 1 && u >= 0 && u <= 1) M_.hits.push_back(t);
      }
      h.count = uint32_t(M_.hits.size() - h.begin);
      h.winding = winding(one, midpoint(p0, p1), nullptr);
      M_.segments.push_back(h);
    }
  }
  // The midpoint as valid() computes it between the parameters 0 and 1.
  static Vec2 midpoint(Vec2 p0, Vec2 p1) {
    const double t = 0.5 * (0.0 + 1.0);
    return {p0.x + t * (p1.x - p0.x), p0.y + t * (p1.y - p0.y)};
  }
  bool near_midpoint(const Ring2& r, size_t k, double margin) {
    SegmentHits& h = M_.segments[r.segments + k];
    if (h.near < 0) h.near = distance_to(r, midpoint(segments_[k].first, segments_[k].second)) <= margin;
    return h.near != 0;
  }

  static int winding(const std::vector<const Ring2*>& rings, Vec2 q, const Ring2* skip) {
    int w = 0;
    for (const Ring2* r : rings) {
      if (r == skip) continue;
      const auto& loop = r->pts;
      for (size_t i = 0; i < loop.size(); ++i) {
        const Vec2 a = loop[i], b = loop[(i + 1) % loop.size()];
        const double side = (b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y);
        if (a.y <= q.y) { if (b.y > q.y && side > 0) ++w; }
        else if (b.y <= q.y && side < 0) --w;
      }
    }
    return w;
  }

  // +1 / -1 / 0 for a point of σ's plane seen from q, by every face.
  int visibility(Vec2 p2) const {
    const Vec3 p = C_.L.to_3d(p2);
    const double h = dot(n_, p - q_);
    if (std::fabs(h) < 1e-9 * C_.scale) return 0;
    if (h < 0) return -1;
    int state = 1;
    for (int f = 0; f < int(C_.mesh.faces.size()); ++f)
      if (f != receiver_ && C_.face_occludes[f]) {
        const int b = C_.block_state(f, q_, p);
        if (b > 0) return -1;
        if (b == 0) state = 0;
      }
    return state;
  }

  void probe_visibility() {
    if (!probe_state_.empty() || C_.probes.empty()) return;
    for (const Vec2& p : C_.probes) probe_state_.push_back(visibility(p));
  }

  bool empty_valid() {
    probe_visibility();
    bool any = false;
    for (int s : probe_state_) {
      if (s > 0) return false;
      any |= s < 0;
    }
    return any;
  }

  // The checks of one vertex: the meet of g0 (incoming edge) and g1 (outgoing) at x.
  bool vertex(Generator g0, Generator g1, Vec2 x) {
    const uint64_t key = (uint64_t(pack(g0)) << 32) | pack(g1);
    if (const uint32_t* v = M_.vertices.find(key)) return *v != 0;
    const bool v = vertex_checks(g0, g1, x);
    M_.vertices.insert(key, v);
    return v;
  }

  bool on_feature(Generator g, Vec2 x, Vec3 x3) const {
    const double tol = 1e-9;
    if (g.kind == Kind::light_edge) {
      const Vec2 a = C_.light_edges[g.id][0], b = C_.light_edges[g.id][1];
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double s = ((x.x - a.x) * dx + (x.y - a.y) * dy) / (dx * dx + dy * dy);
      return s >= -tol && s <= 1 + tol;
    }
    if (g.kind == Kind::scene_edge) {
      const Vec3 a = C_.mesh.vertices[C_.mesh.edges[g.id].v0], b = C_.mesh.vertices[C_.mesh.edges[g.id].v1];
      const Vec3 d = x3 - q_, w = b - a, cw = cross(d, w);
      const double den = dot(cw, cw);
      if (!(den > 0)) return false;
      const double s = -dot(cross(d, a - q_), cw) / den;
      const Vec3 p = a + s * w;
      const double t = dot(p - q_, d) / dot(d, d);
      return s >= -tol && s <= 1 + tol && t > 0 && t <= 1 + tol;
    }
    return true;
  }

  bool vertex_checks(Generator g0, Generator g1, Vec2 x) {
    const Vec3 x3 = C_.L.to_3d(x);
    if (!on_feature(g0, x, x3) || !on_feature(g1, x, x3)) return false;
    const bool on_light = g0.kind == Kind::light_edge || g1.kind == Kind::light_edge;
    if (!on_light && !C_.L.contains(x)) return false;
    const bool on_horizon = g0.kind == Kind::horizon || g1.kind == Kind::horizon;
    if (!on_horizon && dot(n_, x3 - q_) < -1e-12 * C_.scale) return false;
    // Not hidden behind a nearby face other than those of its own generators.
    auto own = [&](int f) {
      for (Generator g : {g0, g1}) {
        if (g.kind == Kind::face_in_light_plane && g.id == f) return true;
        if (g.kind == Kind::scene_edge)
          for (int h : C_.mesh.edges[g.id].faces)
            if (h == f) return true;
      }
      return false;
    };
    for (int f : faces_)
      if (f != receiver_ && !own(f) && C_.blocks(f, q_, x3)) return false;
    return true;
  }

  const Ring2* cycle(const Cycle& c) { return cycle(c, hash_of(c)); }
  const Ring2* cycle(const Cycle& c, uint64_t h) {
    int r;
    if (const int* v = M_.cycles.find(c, h)) r = *v;
    else M_.cycles.insert(c, h, r = build(c));
    return r < 0 ? nullptr : &M_.rings[size_t(r)];
  }

  int cycle_defects(const Cycle& c) {
    const uint64_t h = hash_of(c);
    if (const int* v = M_.defects.find(c, h)) return *v;
    int d = 0;
    const size_t m = c.size();
    if (cycle(c, h)) {
      d = 0;
    } else if (m < 3) {
      d = 3;
    } else {
      std::vector<const Line*>& ls = defect_lines_;
      ls.clear();
      for (const Generator& g : c) {
        const Line& l = line(g);
        if (!l.ok) ++d;
        ls.push_back(&l);
      }
      if (d > 0) {
        d += int(m);
      } else {
        std::vector<Vec2> pts(m);
        std::vector<char> ok(m, 1);
        for (size_t i = 0; i < m; ++i) {
          const Line &l0 = *ls[(i + m - 1) % m], &l1 = *ls[i];
          const double w = l0.a * l1.b - l0.b * l1.a;
          if (std::fabs(w) < 1e-12) { ok[i] = 0; ++d; continue; }
          pts[i] = {(l0.b * l1.c - l0.c * l1.b) / w, (l0.c * l1.a - l0.a * l1.c) / w};
        }
        for (size_t i = 0; i < m; ++i) {
          if (!ok[i] || !ok[(i + 1) % m]) continue;
          const Vec2 a = pts[i], b = pts[(i + 1) % m];
          const double along = (b.x - a.x) * ls[i]->b - (b.y - a.y) * ls[i]->a;
          if (ls[i]->oriented ? !(along > 0) : !(std::fabs(along) > 0)) ++d;
        }
        for (size_t i = 0; i < m; ++i)
          if (ok[i] && !vertex(c[(i + m - 1) % m], c[i], pts[i])) ++d;
        for (size_t i = 0; i < m; ++i)
          for (size_t j = i + 2; j < m; ++j) {
            if (i == 0 && j == m - 1) continue;
            if (ok[i] && ok[(i + 1) % m] && ok[j] && ok[(j + 1) % m] &&
                segments_cross(pts[i], pts[(i + 1) % m], pts[j], pts[(j + 1) % m]))
              ++d;
          }
        d = std::max(d, 1);
      }
    }
    M_.defects.insert(c, h, d);
    return d;
  }

  // The ring of c in the memo's next free slot and its index, or -1 if c is not valid.
  int build(const Cycle& c) {
    const int fail = -1;
    const size_t m = c.size();
    if (m < 3) return fail;
    std::vector<const Line*>& ls = build_lines_;
    ls.clear();
    for (const Generator& g : c) {
      const Line& l = line(g);
      if (!l.ok) return fail;
      ls.push_back(&l);
    }
    if (M_.used_rings == M_.rings.size()) M_.rings.emplace_back();
    Ring2* r = &M_.rings[M_.used_rings];
    r->segments = size_t(-1);
    r->pts.resize(m);
    for (size_t i = 0; i < m; ++i) {  // vertex i starts edge i: the meet of edges i−1 and i
      const Line &l0 = *ls[(i + m - 1) % m], &l1 = *ls[i];
      const double w = l0.a * l1.b - l0.b * l1.a;
      if (std::fabs(w) < 1e-12) return fail;
      r->pts[i] = {(l0.b * l1.c - l0.c * l1.b) / w, (l0.c * l1.a - l0.a * l1.c) / w};
      if (!std::isfinite(r->pts[i].x) || !std::isfinite(r->pts[i].y)) return fail;
    }
    // Every edge runs along its line with the visible side on its left, with positive length.
    for (size_t i = 0; i < m; ++i) {
      const Vec2 a = r->pts[i], b = r->pts[(i + 1) % m];
      const double along = (b.x - a.x) * ls[i]->b - (b.y - a.y) * ls[i]->a;
      if (ls[i]->oriented ? !(along > 0) : !(std::fabs(along) > 0)) return fail;
    }
    for (size_t i = 0; i < m; ++i)
      for (size_t j = i + 2; j < m; ++j) {
        if (i == 0 && j == m - 1) continue;
        if (segments_cross(r->pts[i], r->pts[(i + 1) % m], r->pts[j], r->pts[(j + 1) % m])) return fail;
      }
    for (size_t i = 0; i < m; ++i)
      if (!vertex(c[(i + m - 1) % m], c[i], r->pts[i])) return fail;
    double a2 = 0;
    for (size_t i = 0; i < m; ++i) {
      const Vec2 a = r->pts[i], b = r->pts[(i + 1) % m];
      a2 += a.x * b.y - a.y * b.x;
    }
    r->area = 0.5 * a2;
    return int(M_.used_rings++);
  }
};

// ---------------------------------------------------------------------------------------
// Candidate structures one crossing away from `s`, with G the generators the crossed
// curves involve.

// Candidate structures, each once, with the neighbour it first came from, visited in the
// order std::map<Structure, int> had them in (the first valid ones in that order are
// kept, so the order is part of the results). A candidate is a view: its parent's cycles
// but one or two, plus one or two new ones kept in the set's pool, so adding one copies no
// cycle of the parent. Found by a hash that sums its cycles' hashes, so that a candidate
// (a parent with cycles dropped and added) is looked up without being built. Kept per
// thread from region to region: clear() frees nothing.
class CandidateSet {
 public:
  struct Entry {
    uint32_t begin, size;  // its cycles: views_[begin, begin + size), in structure order
    int source;
    uint64_t hash;
  };

  void clear() {
    entries_.clear();
    views_.clear();
    used_fresh_ = 0;
    if (++stamp_ == 0) {
      for (Slot& x : slots_) x.stamp = 0;
      stamp_ = 1;
    }
  }

  /// s (canonical) without cycles drop0 and drop1 (none: size_t(-1)), plus x and y (each
  /// canonical, or null); hs[k] = hash_of(*s[k]), total their sum. s's cycles must outlive
  /// the set.
  void add(View s, const std::vector<uint64_t>& hs, uint64_t total, size_t drop0, size_t drop1, const Cycle* x,
           const Cycle* y, int source) {
    const size_t none = size_t(-1);
    uint64_t h = total;
    if (drop0 != none) h -= hs[drop0];
    if (drop1 != none) h -= hs[drop1];
    const Cycle* fresh[2];
    size_t nf = 0;
    for (const Cycle* c : {x, y})
      if (c) {
        h += hash_of(*c);
        fresh[nf++] = c;
      }
    if (nf == 2 && compare(*fresh[1], *fresh[0]) < 0) std::swap(fresh[0], fresh[1]);
    // Its cycles in order, at the end of the pool: s's others (sorted already) merged with
    // the new ones (for now the caller's buffers).
    const size_t begin = views_.size();
    size_t f = 0;
    for (size_t k = 0; k < s.size(); ++k) {
      if (k == drop0 || k == drop1) continue;
      while (f < nf && compare(*fresh[f], *s[k]) < 0) views_.push_back(fresh[f++]);
      views_.push_back(s[k]);
    }
    while (f < nf) views_.push_back(fresh[f++]);
    const View v(views_.data() + begin, views_.size() - begin);
    if (find(v, h) >= 0) {
      views_.resize(begin);
      return;
    }
    // New: its new cycles copied into the pool.
    for (size_t k = begin; k < views_.size(); ++k)
      if (views_[k] == x || views_[k] == y) {
        if (used_fresh_ == fresh_.size()) fresh_.emplace_back();
        Cycle& kept = fresh_[used_fresh_++];
        kept.assign(views_[k]->begin(), views_[k]->end());
        views_[k] = &kept;
      }
    if (2 * (entries_.size() + 1) > slots_.size()) grow();
    place(h, uint32_t(entries_.size()));
    entries_.push_back({uint32_t(begin), uint32_t(views_.size() - begin), source, h});
  }

  bool contains(View s) const {
    uint64_t h = 0;
    for (const Cycle* c : s) h += hash_of(*c);
    return find(s, h) >= 0;
  }

  size_t size() const { return entries_.size(); }
  const Entry& entry(size_t i) const { return entries_[i]; }
  View view(const Entry& e) const { return View(views_.data() + e.begin, e.size); }
  /// The entries' indices in structure order.
  std::vector<uint32_t> sorted() const {
    std::vector<uint32_t> out(entries_.size());
    for (uint32_t i = 0; i < out.size(); ++i) out[i] = i;
    std::sort(out.begin(), out.end(),
              [&](uint32_t a, uint32_t b) { return compare(view(entries_[a]), view(entries_[b])) < 0; });
    return out;
  }

 private:
  struct Slot {
    uint64_t hash = 0;
    uint32_t entry = 0, stamp = 0;  // stamp ≠ stamp_: empty
  };
  int find(View v, uint64_t h) const {
    if (slots_.empty()) return -1;
    const size_t mask = slots_.size() - 1;
    for (size_t i = size_t(h) & mask;; i = (i + 1) & mask) {
      const Slot& x = slots_[i];
      if (x.stamp != stamp_) return -1;
      if (x.hash != h) continue;
      const View t = view(entries_[x.entry]);
      if (t.size() != v.size()) continue;
      bool same = true;
      for (size_t k = 0; k < t.size() && same; ++k) same = t[k] == v[k] || *t[k] == *v[k];
      if (same) return int(x.entry);
    }
  }
  void place(uint64_t h, uint32_t entry) {
    const size_t mask = slots_.size() - 1;
    size_t i = size_t(h) & mask;
    while (slots_[i].stamp == stamp_) i = (i + 1) & mask;
    slots_[i] = {h, entry, stamp_};
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(1024, 2 * old.size()), Slot{});
    for (const Slot& x : old)
      if (x.stamp == stamp_) place(x.hash, x.entry);
  }
  std::vector<Entry> entries_;
  std::vector<const Cycle*> views_;
  std::deque<Cycle> fresh_;  // the new cycles; a deque, so that views into it stay valid
  size_t used_fresh_ = 0;
  std::vector<Slot> slots_;
  uint32_t stamp_ = 1;
};

// Sets out to c[from], c[from + 1], … (count of them, cyclically); append_slice appends.
void append_slice(const Cycle& c, size_t from, size_t count, Cycle& out) {
  for (size_t k = 0; k < count; ++k) out.push_back(c[(from + k) % c.size()]);
}
void slice(const Cycle& c, size_t from, size_t count, Cycle& out) {
  out.clear();
  append_slice(c, from, count, out);
}

// `ok` says whether a new cycle is valid on its own (memoized by the caller): a candidate
// is only emitted when every cycle it changes passes. `usable(g)` false says that ok
// rejects every cycle through g: the changes bringing g in are then not even built (most
// of G's scene edges are no silhouette from the region's sample). `s` must be canonical
// (every materialized structure is), so that a candidate is canonical once its new cycles
// are.
template <class CycleOk, class Usable>
void candidates(View s, const std::vector<Generator>& G, int source, CandidateSet& out, CycleOk&& ok, Usable&& usable) {
  auto in = [&](Generator g) { return std::binary_search(G.begin(), G.end(), g); };
  const size_t nc = s.size();
  std::vector<uint64_t> hs(nc);
  uint64_t total = 0;
  for (size_t k = 0; k < nc; ++k) total += hs[k] = hash_of(*s[k]);
  // The new cycles are built in these buffers, reused: no allocation per candidate.
  Cycle x, y;
  // s without cycles `drop` (up to two), plus a and b (each must pass `ok`).
  // Each new cycle is rotated before `ok` sees it: the verdict does not depend on where
  // the cycle starts, and valid() then finds the ring that ok built.
  auto emit = [&](size_t drop0, size_t drop1, Cycle* a = nullptr, Cycle* b = nullptr) {
    for (Cycle* c : {a, b}) {
      if (!c) continue;
      merge_repeats(*c);
      if (c->size() < 3) return;
      min_rotation(*c);
      if (!ok(*c)) return;
    }
    out.add(s, hs, total, drop0, drop1, a, b, source);
  };
  const size_t none = size_t(-1);
  emit(none, none);
  for (size_t ci = 0; ci < nc; ++ci) {
    const Cycle& c = *s[ci];
    const size_t m = c.size();
    // A triangle of G shrinks to the event point and vanishes (only one no longer valid).
    if (m == 3 && in(c[0]) && in(c[1]) && in(c[2]) && !ok(c)) emit(ci, none);
    for (size_t i = 0; i < m; ++i) {
      const Generator a = c[i], b = c[(i + 1) % m];
      if (in(a)) {
        // A vertex of another cycle e touching c's edge a: … e[j] a c[i+1..i−1] a e[j+1] ….
        for (size_t cj = ci + 1; cj < nc; ++cj) {
          const Cycle& e = *s[cj];
          const size_t me = e.size();
          for (size_t j = 0; j < me; ++j) {
            if (!in(e[j]) || !in(e[(j + 1) % me])) continue;
            slice(e, j + 1, me, x);  // starts at e[j+1], ends at e[j]
            x.push_back(a);
            append_slice(c, i + 1, m - 1, x);
            x.push_back(a);
            emit(ci, cj, &x);
          }
        }
        // Replace a by another generator of G (the silhouette passing from one edge to the
        // next); cut a notch "a g h a" into edge a (an occluder's corner crossing it).
        for (const Generator& g : G) {
          if (g == a || !usable(g)) continue;
          x.assign(c.begin(), c.end());
          x[i] = g;
          emit(ci, none, &x);
          for (const Generator& h : G) {
            if (h == a || h == g || !usable(h)) continue;
            x.assign(c.begin(), c.end());
            x.insert(x.begin() + i + 1, {g, h, a});
            emit(ci, none, &x);
          }
        }
        // Close a notch "a g h a".
        if (m >= 5 && c[(i + 3) % m] == a && in(c[(i + 1) % m]) && in(c[(i + 2) % m])) {
          x.clear();
          for (size_t k = 0; k < m; ++k)
            if (k != (i + 1) % m && k != (i + 2) % m) x.push_back(c[k]);
          emit(ci, none, &x);
        }
      }
      if (!in(a) || !in(b)) continue;
      // Insert g between a and b.
      for (const Generator& g : G) {
        if (g == a || g == b || !usable(g)) continue;
        x.assign(c.begin(), c.end());
        x.insert(x.begin() + i + 1, g);
        emit(ci, none, &x);
      }
      // Delete b (between a and the next).
      if (m > 3 && in(c[(i + 2) % m])) {
        x.assign(c.begin(), c.end());
        x.erase(x.begin() + (i + 1) % m);
        emit(ci, none, &x);
      }
      // Split at darts i and j: [c_{i+1}..c_j], [c_{j+1}..c_i].
      for (size_t j = i + 1; j < m; ++j) {
        if (!in(c[j]) || !in(c[(j + 1) % m])) continue;
        slice(c, i + 1, j - i, x);
        slice(c, j + 1, m - (j - i), y);
        emit(ci, none, &x, &y);
      }
      // Vertex (a, b) touching the same cycle's edge g at k: [g … a], [b … g].
      for (size_t k = 0; k < m; ++k) {
        if (k == i || k == (i + 1) % m || !in(c[k])) continue;
        const size_t to_a = (i + m - k) % m;  // g at k, …, a at k + to_a
        slice(c, k, to_a + 1, x);
        slice(c, i + 1, (k + m - (i + 1)) % m, y);
        y.push_back(c[k]);
        emit(ci, none, &x, &y);
      }
      // Merges with another cycle e.
      for (size_t cj = ci + 1; cj < nc; ++cj) {
        const Cycle& e = *s[cj];
        const size_t me = e.size();
        for (size_t j = 0; j < me; ++j) {
          // Darts swap successors: c[..i], e[j+1..j], c[i+1..].
          if (in(e[j]) && in(e[(j + 1) % me])) {
            slice(e, j + 1, me, x);
            append_slice(c, i + 1, m, x);  // b … a
            emit(ci, cj, &x);
          }
          // Vertex (a, b) of c touching e's edge g = e[j]: a g e[j+1..j-1] g b.
          if (in(e[j])) {
            slice(c, i + 1, m, x);  // b … a
            x.push_back(e[j]);
            append_slice(e, j + 1, me - 1, x);
            x.push_back(e[j]);
            emit(ci, cj, &x);
          }
        }
      }
    }
  }
  // A triangle of G appears (either orientation).
  for (size_t i = 0; i < G.size(); ++i) {
    if (!usable(G[i])) continue;
    for (size_t j = i + 1; j < G.size(); ++j) {
      if (!usable(G[j])) continue;
      for (size_t k = j + 1; k < G.size(); ++k) {
        if (!usable(G[k])) continue;
        x.assign({G[i], G[j], G[k]});
        emit(none, none, &x);
        x.assign({G[i], G[k], G[j]});
        emit(none, none, &x);
      }
    }
  }
}

}  // namespace

Structure canonical(Structure s) {
  Structure out;
  for (const Cycle& c : s) {
    Cycle m(c.begin(), c.end());  // exactly its length: the materialized bytes as they were
    merge_repeats(m);
    if (m.empty()) continue;
    min_rotation(m);
    out.push_back(std::move(m));
  }
  std::sort(out.begin(), out.end(), CycleLess{});
  return out;
}

size_t structure_bytes(const Structure& s) {
  size_t b = sizeof(Structure) + s.capacity() * sizeof(Cycle);
  for (const Cycle& c : s) b += c.capacity() * sizeof(Generator);
  return b;
}

size_t structure_heap_bytes(const Structure& s) {
  auto chunk = [](size_t n) { return n == 0 ? size_t(0) : std::max<size_t>(32, (n + 8 + 15) / 16 * 16); };
  size_t b = sizeof(Structure) + chunk(s.capacity() * sizeof(Cycle));
  for (const Cycle& c : s) b += chunk(c.capacity() * sizeof(Generator));
  return b;
}

// ---------------------------------------------------------------------------------------
// Features: a dart g → next for every consecutive pair (occurrence-numbered), and for a
// generator that occurs more than once, its predecessor–successor triples too, which say
// how to go on at it when the cycles are rebuilt.

namespace {

struct FeatureKey {
  uint32_t a, b, c, k;
  bool operator==(const FeatureKey&) const = default;
};
struct FeatureHash {
  size_t operator()(const FeatureKey& f) const {
    uint64_t h = (uint64_t(f.a) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(f.b) + 0x7F4A7C15ull + (uint64_t(f.c) << 21)) ^
                 (uint64_t(f.k) << 47);
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    return size_t(h ^ (h >> 32));
  }
};

std::vector<FeatureKey> features_of(const Structure& s) {
  std::map<Generator, int> count;
  for (const Cycle& c : s)
    for (const Generator& g : c) ++count[g];
  std::vector<std::array<uint32_t, 3>> raw;
  for (const Cycle& c : s) {
    const size_t m = c.size();
    for (size_t i = 0; i < m; ++i) {
      raw.push_back({pack(c[i]), pack(c[(i + 1) % m]), kNone});
      if (count[c[i]] > 1) raw.push_back({pack(c[(i + m - 1) % m]), pack(c[i]), pack(c[(i + 1) % m])});
    }
  }
  std::sort(raw.begin(), raw.end());
  std::vector<FeatureKey> out;
  for (size_t i = 0; i < raw.size(); ++i) {
    uint32_t k = 0;
    if (i > 0 && raw[i] == raw[i - 1]) k = out.back().k + 1;
    out.push_back({raw[i][0], raw[i][1], raw[i][2], k});
  }
  return out;
}

size_t symmetric_difference(const std::vector<uint32_t>& x, const std::vector<uint32_t>& y) {
  size_t i = 0, j = 0, d = 0;
  while (i < x.size() && j < y.size()) {
    if (x[i] == y[j]) { ++i; ++j; }
    else if (x[i] < y[j]) { ++i; ++d; }
    else { ++j; ++d; }
  }
  return d + (x.size() - i) + (y.size() - j);
}

}  // namespace

bool BackprojectionTraversal::rebuild(const std::vector<Feature>& fs, Structure& out) {
  out.clear();
  // Darts sorted by (from, to, k) and triples by (prev, at, next, k): the darts out of a
  // generator, and the triples at it, are contiguous ranges.
  std::vector<const Feature*> darts, triples;
  darts.reserve(fs.size());
  for (const Feature& f : fs) (f.c == kNone ? darts : triples).push_back(&f);
  auto less = [](const Feature* x, const Feature* y) { return std::tie(x->a, x->b, x->c, x->k) < std::tie(y->a, y->b, y->c, y->k); };
  std::sort(darts.begin(), darts.end(), less);
  std::sort(triples.begin(), triples.end(), less);
  std::vector<char> used(darts.size(), 0), tused(triples.size(), 0);
  auto from = [&](uint32_t g) {
    return std::equal_range(darts.begin(), darts.end(), g, [](const auto& x, const auto& y) {
      if constexpr (std::is_same_v<std::decay_t<decltype(x)>, uint32_t>) return x < y->a;
      else return x->a < y;
    });
  };
  for (size_t start = 0; start < darts.size(); ++start) {
    if (used[start]) continue;
    used[start] = 1;
    Cycle cycle{unpack(darts[start]->a)};
    uint32_t prev = darts[start]->a, cur = darts[start]->b;
    for (size_t guard = 0;; ++guard) {
      if (guard > darts.size()) return false;
      // The darts out of cur: unused ones, and the start dart (closing the cycle).
      const auto [lo, hi] = from(cur);
      int choice = -1, options = 0;
      uint32_t next = kNone;
      for (auto it = lo; it != hi; ++it) {
        const size_t d = size_t(it - darts.begin());
        if (used[d] && d != start) continue;
        if (options == 0) { ++options; next = darts[d]->b; choice = int(d); }
        else if (darts[d]->b != next) ++options;
        else if (size_t(choice) == start) choice = int(d);  // an unused copy before closing
      }
      // The triples at (prev, cur): a contiguous range.
      const auto [tlo, thi] = std::equal_range(
          triples.begin(), triples.end(), std::pair(prev, cur), [](const auto& x, const auto& y) {
            if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::pair<uint32_t, uint32_t>>)
              return x < std::pair(y->a, y->b);
            else return std::pair(x->a, x->b) < y;
          });
      if (options > 1) {  // a repeated generator: the triple (prev, cur, next) decides
        int t_choice = -1, t_options = 0;
        for (auto it = tlo; it != thi; ++it) {
          const size_t t = size_t(it - triples.begin());
          if (tused[t]) continue;
          if (t_choice < 0 || triples[t]->c != triples[t_choice]->c) ++t_options;
          if (t_choice < 0) t_choice = int(t);
        }
        if (t_options != 1) return false;
        tused[t_choice] = 1;
        next = triples[t_choice]->c;
        choice = -1;
        for (auto it = lo; it != hi; ++it) {
          const size_t d = size_t(it - darts.begin());
          if (darts[d]->b == next && !used[d]) { choice = int(d); break; }
        }
        if (choice < 0 && darts[start]->a == cur && darts[start]->b == next) choice = int(start);
        if (choice < 0) return false;
      } else if (options == 1) {
        for (auto it = tlo; it != thi; ++it) {  // keeps the accounting exact
          const size_t t = size_t(it - triples.begin());
          if (!tused[t] && triples[t]->c == next) { tused[t] = 1; break; }
        }
      } else {
        return false;
      }
      if (size_t(choice) == start) break;
      used[choice] = 1;
      cycle.push_back(unpack(cur));
      prev = cur;
      cur = next;
    }
    out.push_back(std::move(cycle));
  }
  out = canonical(std::move(out));
  return true;
}

BackprojectionTraversal::BackprojectionTraversal(const AspectGraph& graph, const TraversalOptions& options)
    : graph_(&graph) {
  const auto t_start = Clock::now();
  const Polyhedra& mesh = graph.mesh();
  const LightPolygon& L = graph.light();
  const auto& regions = graph.regions();
  const auto& curves = graph.curves();
  const size_t r = regions.size();
  stats_.regions = r;
  const Context C(mesh, L);
  const OccluderSet occluders(mesh, L);
  materialized_.assign(r, {});
  derived_from_.assign(r, -1);

  // Adjacency with the generators each crossing involves.
  const auto crossings = graph.crossings();
  std::vector<std::vector<std::pair<int, int>>> adjacent(r);  // (neighbour, crossing)
  // Per crossing: the generators each of its curves involves (distinct sets), and their union.
  std::vector<std::vector<std::vector<Generator>>> crossing_generators(crossings.size());
  std::vector<std::vector<Generator>> crossing_union(crossings.size());
  for (size_t k = 0; k < crossings.size(); ++k) {
    adjacent[crossings[k].a].push_back({crossings[k].b, int(k)});
    adjacent[crossings[k].b].push_back({crossings[k].a, int(k)});
  }
  tbb::parallel_for(size_t(0), crossings.size(), [&](size_t k) {
    auto& U = crossing_union[k];
    for (int c : crossings[k].curves) {
      if (c < 0 || c >= int(curves.size())) continue;
      std::vector<Generator> G{{Kind::horizon, 0}};
      C.generators_of(curves[c], G);
      std::sort(G.begin(), G.end());
      G.erase(std::unique(G.begin(), G.end()), G.end());
      U.insert(U.end(), G.begin(), G.end());
      crossing_generators[k].push_back(std::move(G));
    }
    auto& P = crossing_generators[k];
    std::sort(P.begin(), P.end());
    P.erase(std::unique(P.begin(), P.end()), P.end());
    std::sort(U.begin(), U.end());
    U.erase(std::unique(U.begin(), U.end()), U.end());
  });

  // Regions of a face are contiguous: walk each face on its own.
  std::vector<std::pair<int, int>> face_ranges;
  for (size_t i = 0; i < r;) {
    size_t j = i;
    while (j < r && regions[j].face == regions[i].face) ++j;
    face_ranges.push_back({int(i), int(j)});
    i = j;
  }
  // A face holding most of the regions (a floor under many occluders) would leave the
  // other core idle: it is cut in two halves at the median of its samples along its
  // longer extent, each walked on its own from its own root (the walk itself stays
  // sequential: which neighbours are resolved when a region is derived matters to the
  // validation, and walking one face in parallel waves left hundreds of regions wrong).
  // Regions across the cut are not each other's sources.
  std::vector<uint8_t> half(r, 0);
  struct Walk { int lo, hi; uint8_t half; };
  std::vector<Walk> walks;
  for (const auto& [lo, hi] : face_ranges) {
    if (hi - lo < kHalvedFace) { walks.push_back({lo, hi, 0}); continue; }
    Vec3 blo = regions[lo].sample, bhi = blo;
    for (int i = lo; i < hi; ++i) { blo = min(blo, regions[i].sample); bhi = max(bhi, regions[i].sample); }
    const Vec3 ext = bhi - blo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    auto coord = [&](int i) { const Vec3& p = regions[i].sample; return axis == 0 ? p.x : axis == 1 ? p.y : p.z; };
    std::vector<double> c;
    for (int i = lo; i < hi; ++i) c.push_back(coord(i));
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    const double median = c[c.size() / 2];
    for (int i = lo; i < hi; ++i) half[i] = coord(i) >= median;
    walks.push_back({lo, hi, 0});
    walks.push_back({lo, hi, 1});
  }
  std::mutex stats_mutex;
  const bool debug = std::getenv("PENUMBRA_TRAVERSAL_DEBUG") != nullptr;
  // One task per walk, largest first (a range partitioner put both halves of the floor
  // in one chunk, on one thread).
  std::vector<size_t> walk_order(walks.size());
  for (size_t w = 0; w < walks.size(); ++w) walk_order[w] = w;
  std::stable_sort(walk_order.begin(), walk_order.end(),
                   [&](size_t a, size_t b) { return walks[a].hi - walks[a].lo > walks[b].hi - walks[b].lo; });
  tbb::task_group walk_tasks;
  auto walk_one = [&](size_t w) {
    const auto [lo, hi, part] = walks[w];
    auto mine = [&](int id) { return half[id] == part; };
    size_t roots = 0, derived = 0, fallbacks = 0, ambiguous = 0, tested = 0, two_step = 0, arbitrated = 0;
    double oracle_seconds = 0;
    // Reused by every region of the face.
    ValidatorMemo memo;
    CandidateSet cands, raw, second;
    std::vector<const Cycle*> parent_view;
    auto oracle = [&](int id) {
      const auto t = Clock::now();
      const Region& R = regions[id];
      materialized_[id] = canonical(structure_of(occluders.backprojection(R.sample, mesh.faces[R.face].normal, R.face)));
      oracle_seconds += since(t);
    };
    std::vector<char> resolved(size_t(hi - lo), 0), queued(size_t(hi - lo), 0);
    std::vector<int> tried_with(size_t(hi - lo), -1);  // resolved neighbours at the last failed try
    for (int root = lo; root < hi; ++root) {
      if (resolved[root - lo] || !mine(root)) continue;
      oracle(root);
      ++roots;
      resolved[root - lo] = 1;
      std::vector<int> queue;
      size_t head = 0;
      auto push_neighbours = [&](int id) {
        for (const auto& [nb, k] : adjacent[id])
          if (mine(nb) && !resolved[nb - lo] && !queued[nb - lo]) {
            queued[nb - lo] = 1;
            queue.push_back(nb);
          }
      };
      push_neighbours(root);
      while (head < queue.size()) {
        const int id = queue[head++];
        const Region& R = regions[id];
        // Generators and faces of every crossing into id from a resolved neighbour.
        std::vector<std::pair<int, int>> sources;  // (neighbour, crossing)
        std::vector<int> faces;
        bool unknown = false;
        auto add_faces = [&](Generator g) {
          if (g.kind == Kind::scene_edge)
            for (int f : mesh.edges[g.id].faces)
              if (C.face_occludes[f]) faces.push_back(f);
          if (g.kind == Kind::face_in_light_plane) faces.push_back(g.id);
        };
        for (const auto& [nb, k] : adjacent[id]) {
          if (!resolved[nb - lo]) continue;
          sources.push_back({nb, k});
          for (const Cycle& c : materialized_[nb])
            for (const Generator& g : c) {
              unknown |= g.kind == Kind::unknown;
              add_faces(g);
            }
          for (int c : crossings[k].curves) unknown |= c < 0;
          for (const Generator& g : crossing_union[k]) add_faces(g);
        }
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        int accepted = 0;
        int winner_source = -1;
        Structure winner;
        if (L.height(R.sample) <= 0) {
          // On or behind σ's plane (the part of a receiver that σ's plane cuts off, across a
          // light-plane cut): nothing of σ is seen, whatever the neighbours see.
          accepted = 1;
        } else if (!unknown) {
          Validator V(C, memo, R.sample, mesh.faces[R.face].normal, R.face, std::move(faces));
          cands.clear();
          for (const auto& [nb, k] : sources)
            for (const auto& G : crossing_generators[k])
              candidates(view_of(materialized_[nb], parent_view), G, nb, cands,
                         [&](const Cycle& tri) { return V.cycle_ok(tri); }, [&](Generator g) { return V.line_ok(g); });
          std::vector<Structure> valid;
          std::vector<int> valid_source;
          for (const uint32_t i : cands.sorted()) {
            ++tested;
            const CandidateSet::Entry& e = cands.entry(i);
            if (V.valid(cands.view(e))) {
              valid.push_back(materialize(cands.view(e)));
              valid_source.push_back(e.source);
              if (valid.size() >= 8) break;
            }
          }
          accepted = int(valid.size());
          if (accepted > 1) {
            // Several fit: the true visibility where they differ decides.
            const int w = V.arbitrate(valid);
            if (w >= 0) {
              accepted = 1;
              ++arbitrated;
              valid = {valid[w]};
              valid_source = {valid_source[w]};
            }
          }
          if (accepted == 1) {
            winner = valid[0];
            winner_source = valid_source[0];
          }
          if (accepted == 0) {
            // Several events at once (curves that coincide, as for edges parallel to σ's):
            // a second step from the candidates that repaired most of the parent's defects.
            std::vector<std::tuple<int, View, int>> scored;  // (defects, structure, source)
            std::map<int, int> parent_defects;
            for (const auto& [nb, k] : sources) parent_defects[nb] = V.defects(view_of(materialized_[nb], parent_view));
            raw.clear();  // one change, whether or not its cycles pass
            for (const auto& [nb, k] : sources)
              for (const auto& G : crossing_generators[k])
                candidates(view_of(materialized_[nb], parent_view), G, nb, raw, [](const Cycle&) { return true; },
                           [](Generator) { return true; });
            // In the order they came (the sort below decides, by defects then structure).
            for (size_t i = 0; i < raw.size(); ++i) {
              const CandidateSet::Entry& e = raw.entry(i);
              const int d = V.defects(raw.view(e));
              if (d <= parent_defects[e.source]) scored.push_back({d, raw.view(e), e.source});
            }
            std::sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) {
              return std::get<0>(x) < std::get<0>(y) ||
                     (std::get<0>(x) == std::get<0>(y) && compare(std::get<1>(x), std::get<1>(y)) < 0);
            });
            if (scored.size() > kBeam) scored.resize(kBeam);
            second.clear();
            for (const auto& [d, s, src] : scored)
              for (const auto& [nb, k] : sources)
                if (nb == src)
                  for (const auto& G : crossing_generators[k])
                    candidates(s, G, src, second, [&](const Cycle& tri) { return V.cycle_ok(tri); },
                               [&](Generator g) { return V.line_ok(g); });
            for (const uint32_t i : second.sorted()) {
              const CandidateSet::Entry& e = second.entry(i);
              if (cands.contains(second.view(e))) continue;
              ++tested;
              if (V.valid(second.view(e))) {
                valid.push_back(materialize(second.view(e)));
                valid_source.push_back(e.source);
                if (valid.size() >= 8) break;
              }
            }
            accepted = int(valid.size());
            if (accepted > 1) {
              const int w = V.arbitrate(valid);
              if (w >= 0) {
                accepted = 1;
                ++arbitrated;
                valid = {valid[w]};
                valid_source = {valid_source[w]};
              }
            }
            if (accepted == 1) {
              winner = valid[0];
              winner_source = valid_source[0];
            }
            two_step += accepted == 1;
          }
        }
        if (accepted != 1) {
          // Try again once the walk has reached more of its neighbours.
          bool more = false;
          for (const auto& [nb, k] : adjacent[id]) more |= mine(nb) && !resolved[nb - lo];
          if (more && int(sources.size()) > tried_with[id - lo]) {
            tried_with[id - lo] = int(sources.size());
            queue.push_back(id);
            continue;
          }
        }
        if (accepted == 1) {
          materialized_[id] = std::move(winner);
          derived_from_[id] = winner_source;
          ++derived;
        } else {
          oracle(id);
          ++fallbacks;
          ambiguous += accepted > 1;
          if (debug) {
            std::lock_guard lock(stats_mutex);
            std::fprintf(stderr, "fallback region %d (%d valid): truth %s\n", id, accepted,
                         to_string(materialized_[id]).c_str());
            for (const auto& [nb, k] : sources) {
              std::fprintf(stderr, "  from %d: %s  G:", nb, to_string(materialized_[nb]).c_str());
              for (const Generator& g : crossing_union[k]) std::fprintf(stderr, " %s", to_string(Structure{{g}}).c_str());
              std::fprintf(stderr, "  curves:");
              for (int c : crossings[k].curves)
                if (c >= 0) {
                  std::fprintf(stderr, " %s(", to_string(curves[c].kind));
                  for (int f = 0; f < curves[c].generator_count; ++f) std::fprintf(stderr, "%s ", to_string(curves[c].generators[f]).c_str());
                  std::fprintf(stderr, ")");
                }
              std::fprintf(stderr, "\n");
            }
            if (!unknown) {
              ValidatorMemo memo2;
              CandidateSet all;
              std::vector<const Cycle*> truth;
              for (const auto& [nb, k] : sources)
                for (const auto& G : crossing_generators[k])
                  candidates(view_of(materialized_[nb], parent_view), G, nb, all, [](const Cycle&) { return true; },
                             [](Generator) { return true; });
              std::fprintf(stderr, "  truth among candidates: %d\n", int(all.contains(view_of(materialized_[id], truth))));
              for (const auto& [nb, k] : sources) {
                for (const Cycle& c : materialized_[nb])
                  for (const Generator& g : c) add_faces(g);
                for (const Generator& g : crossing_union[k]) add_faces(g);
              }
              Validator V2(C, memo2, R.sample, mesh.faces[R.face].normal, R.face, faces);
              for (const uint32_t i : all.sorted())
                if (V2.valid(all.view(all.entry(i))))
                  std::fprintf(stderr, "  valid: %s\n", to_string(materialize(all.view(all.entry(i)))).c_str());
            }
          }
        }
        resolved[id - lo] = 1;
        push_neighbours(id);
      }
    }
    std::lock_guard lock(stats_mutex);
    stats_.roots += roots;
    stats_.derived += derived;
    stats_.fallbacks += fallbacks;
    stats_.ambiguous += ambiguous;
    stats_.candidates += tested;
    stats_.two_step += two_step;
    stats_.arbitrated += arbitrated;
    stats_.seconds_oracle += oracle_seconds;
  };
  for (size_t w : walk_order) walk_tasks.run([&, w] { walk_one(w); });
  walk_tasks.wait();

  // Features of every region, interned.
  const auto t_tree = Clock::now();
  std::unordered_map<FeatureKey, uint32_t, FeatureHash> intern;
  std::vector<Feature> table;
  std::vector<std::vector<uint32_t>> feats(r);
  for (size_t i = 0; i < r; ++i) {
    for (const FeatureKey& f : features_of(materialized_[i])) {
      auto [it, fresh] = intern.emplace(f, uint32_t(table.size()));
      if (fresh) table.push_back({f.a, f.b, f.c, f.k});
      feats[i].push_back(it->second);
    }
    std::sort(feats[i].begin(), feats[i].end());
  }
  // Spanning forest of least total change (Kruskal): between adjacent regions, and between
  // regions next to each other in the order of their feature sets (alike structures on
  // other faces); a region joins the empty root at the cost of all its features.
  std::vector<int> parent(r, -1);
  std::vector<std::vector<int>> children(r);
  std::vector<int> top;
  {
    struct E { uint32_t w; int a, b; };
    std::vector<E> edges;
    for (const auto& c : crossings) edges.push_back({uint32_t(symmetric_difference(feats[c.a], feats[c.b])), c.a, c.b});
    std::vector<int> by_features(r);
    for (size_t i = 0; i < r; ++i) by_features[i] = int(i);
    std::sort(by_features.begin(), by_features.end(), [&](int x, int y) { return feats[x] < feats[y]; });
    for (size_t i = 0; i + 1 < r; ++i) {
      const int x = by_features[i], y = by_features[i + 1];
      edges.push_back({uint32_t(symmetric_difference(feats[x], feats[y])), x, y});
    }
    for (size_t i = 0; i < r; ++i) edges.push_back({uint32_t(feats[i].size()), int(i), int(r)});  // r: the root
    std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) { return x.w < y.w; });
    std::vector<int> uf(r + 1);
    for (size_t i = 0; i <= r; ++i) uf[i] = int(i);
    auto find = [&](int x) {
      while (uf[x] != x) x = uf[x] = uf[uf[x]];
      return x;
    };
    std::vector<std::vector<int>> tree(r + 1);
    for (const E& e : edges) {
      const int x = find(e.a), y = find(e.b);
      if (x == y) continue;
      uf[x] = y;
      tree[e.a].push_back(e.b);
      tree[e.b].push_back(e.a);
    }
    // Orient from the root.
    std::vector<char> seen(r + 1, 0);
    std::vector<int> stack{int(r)};
    seen[r] = 1;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (int y : tree[x]) {
        if (seen[y]) continue;
        seen[y] = 1;
        if (x == int(r)) top.push_back(y);
        else { parent[y] = x; children[x].push_back(y); }
        stack.push_back(y);
      }
    }
  }
  // Preorder, and the intervals over which each feature is present. An interval closed at
  // index i and reopened at i goes on (siblings that both gain a feature share one); to
  // make that common, siblings are visited in the order of what they gain.
  auto diff = [](const std::vector<uint32_t>& x, const std::vector<uint32_t>& y, std::vector<uint32_t>& only_x) {
    only_x.clear();
    std::set_difference(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(only_x));
  };
  static const std::vector<uint32_t> kEmpty;
  {
    std::vector<std::vector<uint32_t>> gains(r);
    tbb::parallel_for(size_t(0), r, [&](size_t i) { diff(feats[i], parent[i] >= 0 ? feats[parent[i]] : kEmpty, gains[i]); });
    auto by_gain = [&](int x, int y) { return gains[x] < gains[y] || (gains[x] == gains[y] && x < y); };
    for (auto& c : children) std::sort(c.begin(), c.end(), by_gain);
    std::sort(top.begin(), top.end(), by_gain);
  }
  std::vector<uint32_t> preorder(r, 0);
  std::vector<IntervalTree::Interval> intervals;
  std::vector<uint32_t> open(table.size(), kNone), closed(table.size(), kNone);
  uint32_t counter = 0;
  auto flush = [&](uint32_t f) {
    if (open[f] < closed[f]) intervals.push_back({open[f], closed[f], f});
    open[f] = closed[f] = kNone;
  };
  auto close = [&](uint32_t f) {
    if (open[f] != kNone) closed[f] = counter;
  };
  auto start = [&](uint32_t f) {
    if (closed[f] == counter) { closed[f] = kNone; return; }  // the interval goes on
    if (closed[f] != kNone) flush(f);
    open[f] = counter;
  };
  struct Frame { int id; size_t child; };
  std::vector<uint32_t> gone, born;
  for (int root : top) {
    std::vector<Frame> stack{{root, 0}};
    auto enter = [&](int id) {
      preorder[id] = counter;
      const auto& up = parent[id] >= 0 ? feats[parent[id]] : kEmpty;
      diff(up, feats[id], gone);
      for (uint32_t f : gone) close(f);
      diff(feats[id], up, born);
      for (uint32_t f : born) start(f);
      ++counter;
    };
    auto leave = [&](int id) {
      const auto& up = parent[id] >= 0 ? feats[parent[id]] : kEmpty;
      diff(feats[id], up, born);
      for (uint32_t f : born) close(f);
      diff(up, feats[id], gone);
      for (uint32_t f : gone) start(f);
    };
    enter(root);
    while (!stack.empty()) {
      Frame& fr = stack.back();
      if (fr.child < children[fr.id].size()) {
        const int c = children[fr.id][fr.child++];
        enter(c);
        stack.push_back({c, 0});
      } else {
        leave(fr.id);
        stack.pop_back();
      }
    }
  }
  for (uint32_t f = 0; f < uint32_t(table.size()); ++f)
    if (closed[f] != kNone) flush(f);
  stats_.intervals = intervals.size();
  tree_ = IntervalTree(std::move(intervals));
  preorder_ = PackedInts::of(preorder);
  // The feature table over the distinct generators.
  for (const Feature& f : table)
    for (uint32_t g : {f.a, f.b, f.c})
      if (g != kNone) generators_.push_back(g);
  std::sort(generators_.begin(), generators_.end());
  generators_.erase(std::unique(generators_.begin(), generators_.end()), generators_.end());
  generators_.shrink_to_fit();
  generator_bits_ = bits_for(generators_.size());
  uint32_t max_k = 0;
  for (const Feature& f : table) max_k = std::max(max_k, f.k);
  occurrence_bits_ = bits_for(max_k);
  features_.reserve(table.size() * (3 * generator_bits_ + occurrence_bits_));
  auto index_of = [&](uint32_t g) {
    if (g == kNone) return uint64_t(generators_.size());
    return uint64_t(std::lower_bound(generators_.begin(), generators_.end(), g) - generators_.begin());
  };
  for (const Feature& f : table) {
    features_.append(index_of(f.a), generator_bits_);
    features_.append(index_of(f.b), generator_bits_);
    features_.append(index_of(f.c), generator_bits_);
    features_.append(f.k, occurrence_bits_);
  }
  // Regions the stored features do not rebuild (ambiguous, or not their structure) keep it
  // whole: checked through the very query that answers them.
  {
    std::vector<char> exception(r, 0);
    tbb::parallel_for(size_t(0), r, [&](size_t i) {
      Structure s;
      exception[i] = !from_tree(int(i), s) || s != materialized_[i];
    });
    for (size_t i = 0; i < r; ++i)
      if (exception[i]) exceptions_.emplace(int(i), materialized_[i]);
  }
  stats_.features = table.size();
  stats_.exceptions = exceptions_.size();
  for (size_t i = 0; i < r; ++i) {
    stats_.bytes_materialized += structure_bytes(materialized_[i]);
    stats_.bytes_materialized_heap += structure_heap_bytes(materialized_[i]);
  }
  // Everything structure() reads, the members' own bytes included.
  stats_.bytes_intervals = tree_.bytes_intervals();
  stats_.bytes_tree_nodes = tree_.bytes_nodes();
  stats_.bytes_features = sizeof(generators_) + generators_.capacity() * sizeof(uint32_t) + sizeof(features_) +
                          features_.bytes() + sizeof(generator_bits_) + sizeof(occurrence_bits_);
  stats_.bytes_index = sizeof(preorder_) + preorder_.bytes();
  stats_.bytes_exceptions = sizeof(exceptions_);
  for (const auto& [id, s] : exceptions_) stats_.bytes_exceptions += sizeof(int) + structure_bytes(s) + 16;
  stats_.bytes_traversal = stats_.bytes_intervals + stats_.bytes_tree_nodes + stats_.bytes_features +
                           stats_.bytes_index + stats_.bytes_exceptions;
  (void)t_tree;
  stats_.seconds = since(t_start);

  if (options.check) {
    const auto t = Clock::now();
    std::vector<char> bad(r, 0);
    tbb::parallel_for(size_t(0), r, [&](size_t i) {
      const Region& R = regions[i];
      const Structure truth =
          canonical(structure_of(occluders.backprojection(R.sample, mesh.faces[R.face].normal, R.face)));
      bad[i] = truth != materialized_[i];
    });
    for (size_t i = 0; i < r; ++i)
      if (bad[i]) stats_.mismatched.push_back(int(i));
    stats_.checked = r;
    stats_.mismatches = stats_.mismatched.size();
    stats_.seconds_check = since(t);
  }
  if (!options.keep_materialized) {
    materialized_.clear();
    materialized_.shrink_to_fit();
  }
}

BackprojectionTraversal::Feature BackprojectionTraversal::feature(uint32_t f) const {
  const unsigned gb = generator_bits_;
  const size_t at = size_t(f) * (3 * gb + occurrence_bits_);
  auto generator = [&](size_t i) {
    const uint64_t x = features_.get(i, gb);
    return x < generators_.size() ? generators_[x] : kNone;
  };
  return {generator(at), generator(at + gb), generator(at + 2 * gb), uint32_t(features_.get(at + 3 * gb, occurrence_bits_))};
}

bool BackprojectionTraversal::from_tree(int id, Structure& out) const {
  // rebuild() sorts the features by their full key, distinct within a region: the order
  // the tree reports them in does not matter.
  std::vector<Feature> fs;
  fs.reserve(64);
  tree_.stab(uint32_t(preorder_[id]), [&](uint32_t f) { fs.push_back(feature(f)); });
  return rebuild(fs, out);
}

Structure BackprojectionTraversal::structure(int id) const {
  if (auto it = exceptions_.find(id); it != exceptions_.end()) return it->second;
  Structure s;
  from_tree(id, s);
  return s;
}

std::vector<Ring> BackprojectionTraversal::visible_part(int face, Vec3 p, Vec3 n) const {
  const int r = graph_->locate(face, p);
  if (r < 0) return {};
  if (has_materialized()) return instantiate(materialized_[r], graph_->light(), graph_->mesh(), p, n);
  return instantiate(structure(r), graph_->light(), graph_->mesh(), p, n);
}

}  // namespace penumbra
