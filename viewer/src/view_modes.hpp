// The two ways `penumbra view` runs — a window, or headless into a screenshot — and the
// options they share (view_command.hpp).
#pragma once
#include <functional>
#include <string>
#include "penumbra/viewer/view_command.hpp"

namespace penumbra {

/// Produces the lit mesh (from the cache or computed), given a progress watcher or null.
using LitMeshSource = std::function<LitMesh(LitMeshProgress*)>;

/// Draws `frames` frames offscreen, writes the screenshot, reports times on stderr.
int run_headless(const ViewOptions& options, const Scene& scene, const LitMeshSource& source);

/// Opens the window, computes the lit mesh while showing progress, then runs until closed.
int run_interactive(const ViewOptions& options, const Scene& scene, const LitMeshSource& source);

}  // namespace penumbra
