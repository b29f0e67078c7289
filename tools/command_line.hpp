// The bench tools' command lines (CLI11): --help on stdout with exit code 0, a usage error
// named on stderr with exit code 2, as `penumbra` does.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

namespace penumbra {

/// Parses; returns the exit code when the program should stop (help or a usage error),
/// nothing when it should go on.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  app.get_formatter()->label("Usage", "usage");  // shared with the subcommands
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string command = app.get_name();  // and the subcommand the error is in
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for the options.\n", app.get_name().c_str(), e.what(),
                 command.c_str());
    return 2;
  }
  return std::nullopt;
}

}  // namespace penumbra
