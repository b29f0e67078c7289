// The candidate structures one crossing away from a resolved neighbour's: every bounded
// change the crossed curves' generators can make (docs/maths.md, "The traversal's
// invariants"), each candidate once, as a view on its parent's cycles. Private to
// radiosity/src.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include "traversal_cycles.hpp"

namespace penumbra::traversal {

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
inline void append_slice(const Cycle& c, size_t from, size_t count, Cycle& out) {
  for (size_t k = 0; k < count; ++k) out.push_back(c[(from + k) % c.size()]);
}
inline void slice(const Cycle& c, size_t from, size_t count, Cycle& out) {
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

// Quadrilaterals born or dying across a crossing of several coincident curves: where two
// curves meet at a scene vertex (a σ corner passing a box's corner: ⟨σ vertex, e⟩ and
// ⟨σ vertex, f⟩ for two edges e, f of that corner, or a D1 fan ⟨σ edge, e ∥ f⟩ along
// ⟨g, e ∥ f⟩), a piece of σ with four sides, two from each curve, opens or closes at once.
// No single curve's generators hold all four sides, so `candidates` cannot build it: the
// four come from U, the union of the crossing's curves' generators, and must not all be
// one curve's (Gs: each curve's generators, sorted; those quadrilaterals `candidates`
// builds as two steps). Born: s plus a cycle through four generators of U, in each of the
// three cyclic orders of four and both orientations; dying: s without a cycle of four of
// U that is no longer valid. `ok` and `usable` as for `candidates`.
template <class CycleOk, class Usable>
void quadrilaterals(View s, const std::vector<Generator>& U, const std::vector<std::vector<Generator>>& Gs, int source,
                    CandidateSet& out, CycleOk&& ok, Usable&& usable) {
  auto in = [](const std::vector<Generator>& G, Generator g) { return std::binary_search(G.begin(), G.end(), g); };
  auto one_curves = [&](const Cycle& c) {
    for (const auto& G : Gs) {
      bool all = true;
      for (const Generator& g : c) all &= in(G, g);
      if (all) return true;
    }
    return false;
  };
  const size_t nc = s.size();
  std::vector<uint64_t> hs(nc);
  uint64_t total = 0;
  for (size_t k = 0; k < nc; ++k) total += hs[k] = hash_of(*s[k]);
  const size_t none = size_t(-1);
  for (size_t ci = 0; ci < nc; ++ci) {
    const Cycle& c = *s[ci];
    if (c.size() != 4 || one_curves(c)) continue;
    bool all = true;
    for (const Generator& g : c) all &= in(U, g);
    if (all && !ok(c)) out.add(s, hs, total, ci, none, nullptr, nullptr, source);
  }
  std::vector<Generator> V;
  for (const Generator& g : U)
    if (usable(g)) V.push_back(g);
  Cycle x;
  const size_t n = V.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k)
        for (size_t l = k + 1; l < n; ++l) {
          x.assign({V[i], V[j], V[k], V[l]});
          if (one_curves(x)) continue;
          const Generator a = V[i], b = V[j], c = V[k], d = V[l];
          for (const auto& order : {std::array{a, b, c, d}, std::array{a, b, d, c}, std::array{a, c, b, d}})
            for (const bool reverse : {false, true}) {
              x.assign(order.begin(), order.end());
              if (reverse) std::reverse(x.begin(), x.end());
              min_rotation(x);
              if (ok(x)) out.add(s, hs, total, none, none, &x, nullptr, source);
            }
        }
}

}  // namespace penumbra::traversal
