// What every `penumbra` subcommand shares: its registration on the CLI11 app (one file per
// subcommand: render.cpp, irradiance.cpp, info.cpp, mesh.cpp, bake.cpp, view.cpp), the
// scene argument, loading with warnings, the interreflection options of render and bake,
// and the core count the statistics print.
#pragma once
#include <CLI/CLI.hpp>

#include <cstddef>
#include <functional>
#include <string>

#include "penumbra/renderer/global_illumination.hpp"
#include "penumbra/renderer/scene.hpp"

namespace penumbra::cli {

/// Runs a parsed subcommand; returns the exit code (0). Bad input throws InputError (main
/// prints it and exits 1); usage errors never reach it (CLI11 rejects them, exit 2).
using Runner = std::function<int()>;

/// A registered subcommand: its CLI11 app (parsed() once chosen) and what runs it.
struct Command {
  CLI::App* app = nullptr;
  Runner run;
};

Command add_render(CLI::App& app);
Command add_irradiance(CLI::App& app);
Command add_info(CLI::App& app);
Command add_mesh(CLI::App& app);
Command add_bake(CLI::App& app);
Command add_view(CLI::App& app);

/// The positional SCENE argument (.gltf or .glb), required.
void add_scene_argument(CLI::App& cmd, std::string& path);

/// Registers subcommand `name` (`summary`: its line in `penumbra --help`; `footer`: what its
/// own --help ends with) with the SCENE argument bound to `scene`.
CLI::App* add_scene_command(CLI::App& app, const std::string& name, const std::string& summary, std::string& scene,
                            const std::string& footer);

/// Loads the scene; prints the loader's warnings on stderr unless quiet.
Scene load_scene(const std::string& path, bool quiet);

/// The threads TBB runs parallel work on (what "N cores" in the statistics means).
int cores();

/// The interreflection options `render` and `bake` share: registers --bounces, --elements,
/// --solve-elements, --solve-grade, --mesh-tolerance, --uniform-mesh, --visibility-samples, --solver,
/// --link-tolerance and --point-gather on `cmd`, bound to `g` (whose values are the
/// defaults); `elements_help` says what --elements
/// defaults to for this command.
void add_gi_options(CLI::App& cmd, GlobalIlluminationParams& g, const std::string& elements_help);

}  // namespace penumbra::cli
