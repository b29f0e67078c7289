// Unsigned integers packed end to end at a fixed bit width in 64-bit words: the traversal's
// storage (structure_store.hpp, interval_tree.hpp) pays per bit a value needs, not
// per machine word — positions, feature ids and generator indices take 10–15 bits each.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace penumbra {

/// Bits needed to hold every value in [0, max] (at least 1).
constexpr unsigned bits_for(uint64_t max) {
  unsigned b = 1;
  while (b < 64 && (uint64_t(1) << b) <= max) ++b;
  return b;
}

/// A string of bits, appended to and read at any position, w ≤ 64 bits at a time.
class BitVector {
 public:
  void reserve(size_t bits) { words_.reserve((bits + 63) / 64); }
  /// Appends the low w bits of v.
  void append(uint64_t v, unsigned w) {
    if (w == 0) return;
    if (w < 64) v &= (uint64_t(1) << w) - 1;
    const size_t word = bits_ >> 6;
    const unsigned off = unsigned(bits_ & 63);
    if (off == 0) words_.push_back(v);
    else {
      words_[word] |= v << off;
      if (off + w > 64) words_.push_back(v >> (64 - off));
    }
    bits_ += w;
  }
  /// The w bits at bit position `at` (at + w ≤ bits()).
  uint64_t get(size_t at, unsigned w) const {
    const size_t word = at >> 6;
    const unsigned off = unsigned(at & 63);
    uint64_t v = words_[word] >> off;
    if (off + w > 64) v |= words_[word + 1] << (64 - off);
    return w < 64 ? v & ((uint64_t(1) << w) - 1) : v;
  }
  size_t bits() const { return bits_; }
  void shrink_to_fit() { words_.shrink_to_fit(); }
  /// Heap bytes held (the capacity, not only the bits used).
  size_t bytes() const { return words_.capacity() * sizeof(uint64_t); }

 private:
  std::vector<uint64_t> words_;
  size_t bits_ = 0;
};

/// A vector of unsigned integers, each stored in `width` bits.
class PackedInts {
 public:
  PackedInts() = default;
  explicit PackedInts(unsigned width) : width_(width) {}
  /// Packs `values` at the width the largest needs.
  template <class V>
  static PackedInts of(const V& values) {
    uint64_t max = 0;
    for (auto v : values) max = std::max<uint64_t>(max, uint64_t(v));
    PackedInts p(bits_for(max));
    p.bits_.reserve(values.size() * p.width_);
    for (auto v : values) p.push_back(uint64_t(v));
    return p;
  }
  void push_back(uint64_t v) {
    bits_.append(v, width_);
    ++size_;
  }
  uint64_t operator[](size_t i) const { return bits_.get(i * width_, width_); }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  unsigned width() const { return width_; }
  size_t bytes() const { return bits_.bytes(); }

 private:
  BitVector bits_;
  unsigned width_ = 1;
  size_t size_ = 0;
};

}  // namespace penumbra
