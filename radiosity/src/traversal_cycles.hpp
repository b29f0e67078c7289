// The traversal's vocabulary for structures: cycles, views of a structure's cycles held
// elsewhere (the walk's candidates share all but one or two cycles with their parent),
// their order and hashes, and generators packed into 32 bits (the structure store's unit).
// Private to radiosity/src (backprojection_traversal.hpp is the interface).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "penumbra/aspect/structure.hpp"

namespace penumbra::traversal {

using penumbra::compare;  // the cycles' order (structure.hpp), beside the views' below

using Kind = Generator::Kind;
using Cycle = std::vector<Generator>;
// A structure as its cycles, which live elsewhere (a materialized structure, a candidate
// set's pool): the walk's candidates share all but one or two cycles with their parent.
using View = std::span<const Cycle* const>;
inline int compare(View a, View b) {
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i)
    if (const int c = compare(*a[i], *b[i])) return c;
  return a.size() < b.size() ? -1 : a.size() > b.size() ? 1 : 0;
}
// s's cycles as a view (in `buf`).
inline View view_of(const Structure& s, std::vector<const Cycle*>& buf) {
  buf.clear();
  for (const Cycle& c : s) buf.push_back(&c);
  return buf;
}
inline Structure materialize(View v) {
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
inline uint64_t hash_of(const Cycle& c) {
  uint64_t h = 0x9E3779B97F4A7C15ull ^ c.size();
  for (const Generator& g : c) h = mix64(h ^ key_of(g));
  return h;
}

inline uint32_t pack(Generator g) { return (uint32_t(g.kind) << 28) | (uint32_t(g.id + 1) & 0x0FFFFFFFu); }
inline Generator unpack(uint32_t p) { return Generator{Kind(p >> 28), int(p & 0x0FFFFFFFu) - 1}; }
constexpr uint32_t kNone = 0xFFFFFFFFu;

}  // namespace penumbra::traversal
