// `penumbra view SCENE`: the interactive viewer and its headless screenshot mode.
#pragma once

namespace penumbra {

/// Runs `penumbra view ...` (argv[1] == "view"). Returns the exit code: 0 on success.
/// Usage errors print the usage and exit(2); bad scenes throw InputError and a missing
/// display or OpenGL failure throws std::runtime_error (both caught in the tool's main,
/// which prints "penumbra: error: ..." and exits 1).
int run_view_command(int argc, char** argv);

}  // namespace penumbra
