// `penumbra view SCENE`: the command line of the viewer library (viewer/view_command.hpp).
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "command.hpp"
#include "penumbra/viewer/overlays.hpp"
#include "penumbra/viewer/view_command.hpp"

namespace penumbra::cli {
namespace {

struct ViewArguments {
  ViewOptions view;
  std::string size, overlay, shading;
  bool no_curves = false;
};

// "WxH", each in [1, 16384].
std::string check_size(const std::string& value) {
  const auto x = value.find('x');
  auto dimension = [](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 5) return 0;
    return std::stoi(s);
  };
  if (x == std::string::npos) return "--size must be WxH (e.g. 1280x720), not '" + value + "'";
  const int w = dimension(value.substr(0, x)), h = dimension(value.substr(x + 1));
  if (w < 1 || w > 16384 || h < 1 || h > 16384)
    return "--size: width and height must be integers in [1, 16384], not '" + value + "'";
  return {};
}

std::string finite_number(const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != 0 || !std::isfinite(v)) return "must be a finite number, not '" + value + "'";
  return {};
}

std::string check_overlays(const std::string& value) {
  OverlaySet set;
  std::string bad;
  if (parse_overlay_list(value, set, bad)) return {};
  std::string names;
  for (const OverlayInfo& info : overlay_table()) names += std::string(names.empty() ? "" : ", ") + info.name;
  return "unknown overlay '" + bad + "' (" + names + ")";
}

int run(ViewArguments a) {
  ViewOptions& o = a.view;
  if (!a.size.empty()) {
    const auto x = a.size.find('x');
    o.width = std::stoi(a.size.substr(0, x));
    o.height = std::stoi(a.size.substr(x + 1));
  }
  if (!a.overlay.empty()) {
    std::string bad;
    parse_overlay_list(a.overlay, o.settings.overlays, bad);
  }
  if (!a.shading.empty()) parse_shading(a.shading, o.settings.shading);
  if (a.no_curves) o.mesh.curves = false;
  return run_view(std::move(o));
}

}  // namespace

Command add_view(CLI::App& app) {
  auto a = std::make_shared<ViewArguments>();
  ViewOptions& o = a->view;
  CLI::App* cmd =
      app.add_subcommand("view", "interactive OpenGL view of the lit mesh (--screenshot: headless)");
  cmd->footer(view_description() + "\n\n" + view_controls_help());
  add_scene_argument(*cmd, o.scene_path);
  cmd->add_option("--max-edge", o.mesh.max_edge,
                  "element edges shorter than L, in scene units\n(default: the scene's bounding-box diagonal / 64)")
      ->type_name("L")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tolerance", o.mesh.tolerance,
                  "merge elements back where the radiance interpolated over the larger\n"
                  "element is within T × the exact value (relative, per channel) at\n"
                  "every vertex of the uniform refinement it covers (default 0.005;\n"
                  "0: keep the uniform mesh)")
      ->type_name("T")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-curves", a->no_curves,
                "do not build the σ-aspect graphs (the curves overlay stays empty):\n"
                "for scenes whose graph takes long; with --bounces 0 only");
  cmd->add_option("--bounces", o.mesh.bounces,
                  "indirect bounces of the radiosity solution: -1 to convergence\n"
                  "(default), 0 = direct light only (no radiosity solve)")
      ->type_name("N")
      ->check(CLI::Range(-1, 1000));
  cmd->add_option("--gi-elements", o.mesh.gi_elements, "element budget of the radiosity solve (default 4000)")
      ->type_name("N")
      ->check(CLI::Range(size_t(10), size_t(10000000)));
  cmd->add_option("--lit", o.lit,
                  "show this baked lit mesh ('penumbra bake SCENE -o LIT.ply')\n"
                  "instead of computing one: no graph, no solve, no curves")
      ->type_name("LIT.ply|LIT.glb")
      ->check(CLI::Validator([](std::string& v) { return v.empty() ? "--lit needs a file name" : ""; }, ""));
  cmd->add_option("--cache", o.cache,
                  "reuse the lit mesh (and the curves) in FILE when it matches the scene\n"
                  "file (size and modification time) and the options; otherwise\n"
                  "compute it and write FILE")
      ->type_name("FILE")
      ->check(CLI::Validator([](std::string& v) { return v.empty() ? "--cache needs a file name" : ""; }, ""));
  cmd->add_option("--size", a->size, "window size (default 1280x720), or screenshot size (default 512x512)")
      ->type_name("WxH")
      ->check(CLI::Validator([](std::string& v) { return check_size(v); }, ""));
  cmd->add_option("--shading", a->shading, "lit (default), direct, reflectance or flat (as keys 1-4)")
      ->type_name("MODE")
      ->check(CLI::IsMember({"lit", "direct", "reflectance", "flat"}));
  cmd->add_option("--exposure", o.settings.exposure, "radiance × 2^STOPS before the sRGB encoding (default 0)")
      ->type_name("STOPS")
      ->check(CLI::Validator([](std::string& v) { return finite_number(v); }, ""));
  cmd->add_option("--overlay", a->overlay, overlay_option_help())
      ->type_name("LIST")
      ->check(CLI::Validator([](std::string& v) { return check_overlays(v); }, ""));
  cmd->add_option("--screenshot", o.screenshot,
                  "headless: render offscreen (an invisible window's context and a\n"
                  "framebuffer object), write OUT.png (8-bit sRGB), print the mean frame\n"
                  "time on stderr and exit; no input is read. It still needs a display\n"
                  "server: on a machine without one, run it under 'xvfb-run -a'")
      ->type_name("OUT.png")
      ->check(CLI::Validator([](std::string& v) { return v.empty() ? "--screenshot needs a file name" : ""; }, ""));
  cmd->add_option("--frames", o.frames,
                  "with --screenshot: frames to draw and time (default 1); in a window:\n"
                  "close after N frames (default: run until closed)")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--quiet", o.quiet, "no progress bar or statistics");
  return {cmd, [a] { return run(*a); }};
}

}  // namespace penumbra::cli
