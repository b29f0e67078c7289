// Line overlays drawn over the lit mesh. Each overlay is a row of one table (name for
// --overlay, key, colour, help) and a builder that turns the scene into coloured line
// segments; the GL side draws any of them the same way.
//
// The discontinuity curves of the σ-aspect graph will be one more row ("curves", coloured
// by kind: D0/D1/D2, EV/EEE) once the aspect module delivers them; nothing here fakes one.
#pragma once
#include <array>
#include <span>
#include <string>
#include <vector>
#include "penumbra/renderer/scene.hpp"
#include "penumbra/viewer/lit_mesh.hpp"

namespace penumbra {

enum class Overlay { wireframe, outlines, lights };
constexpr size_t kOverlayCount = 3;
using OverlaySet = std::array<bool, kOverlayCount>;   ///< indexed by Overlay

struct OverlayInfo {
  Overlay id;
  const char* name;        ///< in --overlay lists
  const char* key;         ///< the toggle key, as the help names it
  const char* help;
  Rgb colour;              ///< display (sRGB) value, drawn as is: not lit, not exposed
};

/// The overlays in drawing order (later ones win where lines coincide).
std::span<const OverlayInfo> overlay_table();
const OverlayInfo& overlay_info(Overlay o);

/// Parses "wireframe,outlines" (or "none" / ""); on an unknown name returns false and
/// sets `bad` to it.
bool parse_overlay_list(const std::string& list, OverlaySet& out, std::string& bad);
std::string to_string(const OverlaySet& set);

/// Line segments: points[2i], points[2i+1] with colours alike.
struct LineSet {
  std::vector<Vec3> points;
  std::vector<Rgb> colours;
  void add(Vec3 a, Vec3 b, Rgb c) { points.push_back(a); points.push_back(b); colours.push_back(c); colours.push_back(c); }
  size_t segments() const { return points.size() / 2; }
};

/// The segments of one overlay:
/// - wireframe: every element edge of the lit mesh;
/// - outlines: every face's boundary loops (the geometric edges, not triangle diagonals);
/// - lights: the light polygons' loops.
LineSet build_overlay(Overlay o, const Scene& scene, const LitMesh& lit);

}  // namespace penumbra
