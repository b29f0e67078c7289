#include "penumbra/viewer/overlays.hpp"

#include <sstream>

namespace penumbra {
namespace {

// Colours are display values chosen to be exact in 8 bits (0 or 1 per channel, or n/255)
// so a screenshot test can look for them, and absent from the lit scenes: cyan outlines
// and yellow lights never occur as shaded colours in the reference scenes.
constexpr OverlayInfo kOverlays[] = {
    {Overlay::wireframe, "wireframe", "W", "element wireframe: every triangle edge of the lit mesh",
     {64 / 255.0, 96 / 255.0, 160 / 255.0}},
    {Overlay::outlines, "outlines", "E", "face outlines: the polygon loops, not triangle diagonals", {0, 1, 1}},
    {Overlay::curves, "curves", "C", "discontinuity curves of the σ-aspect graphs (colours below)", {1, 0, 1}},
    {Overlay::lights, "lights", "L", "light polygon outlines", {1, 1, 0}},
};
static_assert(std::size(kOverlays) == kOverlayCount);

}  // namespace

std::span<const OverlayInfo> overlay_table() { return kOverlays; }

Rgb curve_colour(Order order, bool eee) {
  Rgb c;
  switch (order) {
    case Order::d0: c = {1, 0, 1}; break;
    case Order::d1: c = {1, 128 / 255.0, 0}; break;
    case Order::d2: c = {0, 1, 0}; break;
  }
  if (eee) {   // halfway to white, on the 8-bit grid: 0 → 128, 128 → 192, 255 stays
    auto lift = [](double v) { return v == 1 ? 1.0 : (v == 0 ? 128 / 255.0 : 192 / 255.0); };
    c = {lift(c.r), lift(c.g), lift(c.b)};
  }
  return c;
}

int curve_priority(Order order, bool eee) { return 2 * (2 - int(order)) + (eee ? 0 : 1); }


const OverlayInfo& overlay_info(Overlay o) {
  for (const auto& info : kOverlays)
    if (info.id == o) return info;
  return kOverlays[0];
}

bool parse_overlay_list(const std::string& list, OverlaySet& out, std::string& bad) {
  out = {};
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty() || name == "none") continue;
    bool found = false;
    for (const auto& info : kOverlays)
      if (name == info.name) { out[size_t(info.id)] = true; found = true; }
    if (!found) { bad = name; return false; }
  }
  return true;
}

std::string to_string(const OverlaySet& set) {
  std::string s;
  for (const auto& info : kOverlays)
    if (set[size_t(info.id)]) {
      if (!s.empty()) s += ',';
      s += info.name;
    }
  return s.empty() ? "none" : s;
}

LineSet build_overlay(Overlay o, const Scene& scene, const LitMesh& lit) {
  LineSet lines;
  const Rgb colour = overlay_info(o).colour;
  switch (o) {
    case Overlay::wireframe:
      for (const auto& e : element_edges(lit.mesh))
        lines.add(lit.mesh.positions[e[0]], lit.mesh.positions[e[1]], colour);
      break;
    case Overlay::outlines:
      // Every loop of every face: an edge between two faces is drawn twice, identically.
      for (const Face& f : scene.mesh.faces)
        for (const auto& loop : f.loops)
          for (size_t k = 0; k < loop.size(); ++k)
            lines.add(scene.mesh.vertices[loop[k]], scene.mesh.vertices[loop[(k + 1) % loop.size()]], colour);
      break;
    case Overlay::curves: {
      // An EEE curve is a polyline of pieces, one after another in the list: the dash runs on
      // across a piece that starts where the previous one (of the same surface kind, light
      // and face) ended.
      double arc = 0;
      const LitCurve* prev = nullptr;
      for (const LitCurve& c : lit.curves) {
        const bool eee = is_eee(c.kind);
        const Rgb col = curve_colour(c.order, eee);
        const int prio = curve_priority(c.order, eee);
        if (!eee) {
          lines.add(c.a, c.b, col, -1, -1, prio);
        } else {
          const bool continues = prev && is_eee(prev->kind) && prev->kind == c.kind && prev->order == c.order &&
                                 prev->light == c.light && prev->face == c.face && prev->b == c.a;
          if (!continues) arc = 0;
          const double next = arc + length(c.b - c.a);
          lines.add(c.a, c.b, col, arc, next, prio);
          arc = next;
        }
        prev = &c;
      }
      break;
    }
    case Overlay::lights:
      for (const AreaLight& light : scene.lights)
        for (const auto& loop : light.polygon.loops)
          for (size_t k = 0; k < loop.size(); ++k) lines.add(loop[k], loop[(k + 1) % loop.size()], colour);
      break;
  }
  return lines;
}

}  // namespace penumbra
