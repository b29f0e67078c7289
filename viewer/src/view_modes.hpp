// The two ways `penumbra view` runs — a window, or headless into a screenshot — and the
// options they share (parsed in view_command.cpp).
#pragma once
#include <functional>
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

/// Produces the lit mesh (from the cache or computed), given a progress watcher or null.
using LitMeshSource = std::function<LitMesh(LitMeshProgress*)>;

/// Draws `frames` frames offscreen, writes the screenshot, reports times on stderr.
int run_headless(const ViewOptions& options, const Scene& scene, const LitMeshSource& source);

/// Opens the window, computes the lit mesh while showing progress, then runs until closed.
int run_interactive(const ViewOptions& options, const Scene& scene, const LitMeshSource& source);

/// The text of `penumbra view --help` (also printed by the H key).
std::string view_usage();

}  // namespace penumbra
