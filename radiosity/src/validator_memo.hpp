// What the validator memoizes per region, kept per thread from region to region:
// open-addressing tables cleared in O(1), never freed. Private to radiosity/src.
#pragma once
#include <cstdint>
#include <deque>
#include <vector>

#include "candidate_geometry.hpp"

namespace penumbra::traversal {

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

}  // namespace penumbra::traversal
