// `penumbra view SCENE`: the interactive viewer and its headless screenshot mode. The
// command line (tools/penumbra/view.cpp) fills ViewOptions and calls run_view.
#pragma once
#include <string>
#include "penumbra/viewer/lit_mesh.hpp"
#include "penumbra/viewer/view_settings.hpp"

namespace penumbra {

struct ViewOptions {
  std::string scene_path;
  std::string screenshot;      ///< headless when set
  int frames = 0;              ///< 0: the mode's default (1 headless, unlimited in a window)
  int width = 0, height = 0;   ///< 0: the mode's default (512x512 headless, 1280x720 window)
  ViewSettings settings;       ///< the state at start
  LitMeshParams mesh;
  std::string cache;           ///< lit mesh cache file, or empty
  std::string lit;             ///< a baked lit mesh (PLY) to show instead, or empty
  bool quiet = false;
  double scene_seconds = 0;    ///< time taken to load the scene, for the startup report
};

/// Loads the scene, obtains the lit mesh (bake, cache or computed) and runs the window, or
/// headless when options.screenshot is set. Returns the exit code: 0 on success. Bad scenes
/// throw InputError; a missing display or an OpenGL failure throws std::runtime_error.
int run_view(ViewOptions options);

/// What the viewer shows and how, for the top of `penumbra view --help`.
std::string view_description();
/// The --overlay option's help: the overlay names and what each shows.
std::string overlay_option_help();
/// Mouse, keys, the curves' colours, the title and the exit status: the end of
/// `penumbra view --help`, also printed by the H key.
std::string view_controls_help();

}  // namespace penumbra
