// Line overlays drawn over the lit mesh. Each overlay is a row of one table (name for
// --overlay, key, colour, help) and a builder that turns the scene into coloured line
// segments; the GL side draws any of them the same way.
//
// The discontinuity curves of the σ-aspect graphs (LitMesh::curves) are coloured by order
// (D0, D1, D2) and drawn solid for EV surfaces, dashed and in a lighter shade for EEE ones.
#pragma once
#include <array>
#include <span>
#include <string>
#include <vector>
#include "penumbra/renderer/scene.hpp"
#include "penumbra/viewer/lit_mesh.hpp"

namespace penumbra {

enum class Overlay { wireframe, outlines, curves, lights };
constexpr size_t kOverlayCount = 4;
using OverlaySet = std::array<bool, kOverlayCount>;   ///< indexed by Overlay

struct OverlayInfo {
  Overlay id;
  const char* name;        ///< in --overlay lists
  const char* key;         ///< the toggle key, as the help names it
  const char* help;
  Rgb colour;              ///< display (sRGB) value, drawn as is: not lit, not exposed
                           ///< (curves: the EV D0 colour; curve_colour gives all six)
};

/// The colour of a discontinuity curve: by order, D0 magenta (255, 0, 255), D1 orange
/// (255, 128, 0), D2 green (0, 255, 0) for EV curves; EEE curves halfway to white
/// ((255, 128, 255), (255, 192, 128), (128, 255, 128)) and dashed.
Rgb curve_colour(Order order, bool eee);


/// The overlays in drawing order (later ones win where lines coincide).
std::span<const OverlayInfo> overlay_table();
const OverlayInfo& overlay_info(Overlay o);

/// Parses "wireframe,outlines" (or "none" / ""); on an unknown name returns false and
/// sets `bad` to it.
bool parse_overlay_list(const std::string& list, OverlaySet& out, std::string& bad);
std::string to_string(const OverlaySet& set);

/// Line segments: points[2i], points[2i+1] with colours alike. `dash` is, per point, the
/// distance along its curve from the curve's start (scene units) for dashed lines, or −1
/// for solid ones. `priority` (per point, 0–5) decides between lines that coincide: a
/// higher one is drawn a little nearer the eye, so it shows.
struct LineSet {
  std::vector<Vec3> points;
  std::vector<Rgb> colours;
  std::vector<double> dash;
  std::vector<int> priority;
  void add(Vec3 a, Vec3 b, Rgb c, double dash_a = -1, double dash_b = -1, int prio = 0) {
    points.push_back(a); points.push_back(b); colours.push_back(c); colours.push_back(c);
    dash.push_back(dash_a); dash.push_back(dash_b);
    priority.push_back(prio); priority.push_back(prio);
  }
  size_t segments() const { return points.size() / 2; }
};

/// Where curves coincide (a contact edge is a D0 curve and often a D2 one too), the more
/// singular shows: D0 over D1 over D2, and EV over EEE at the same order.
int curve_priority(Order order, bool eee);

/// The segments of one overlay:
/// - wireframe: every element edge of the lit mesh;
/// - outlines: every face's boundary loops (the geometric edges, not triangle diagonals);
/// - curves: every discontinuity curve piece of every light (curve_colour); consecutive
///   pieces of one EEE polyline continue one another's dash;
/// - lights: the light polygons' loops.
LineSet build_overlay(Overlay o, const Scene& scene, const LitMesh& lit);

}  // namespace penumbra
