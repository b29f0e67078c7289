// penumbra: the command-line front end. One file per subcommand (command.hpp); this one
// builds the CLI11 app, parses, and maps outcomes to exit codes: 0 success or --help, 1 bad
// input (InputError: file and element named) or a failure, 2 a usage error.
#include <cstdio>
#include <cstring>
#include <exception>
#include <vector>

#include "../command_line.hpp"
#include "command.hpp"
#include "penumbra/renderer/input_error.hpp"

using namespace penumbra;

int main(int argc, char** argv) {
  CLI::App app("penumbra — exact soft shadows from polygonal area lights", "penumbra");
  // Subcommands share the formatter: "usage:" as the tool's other messages write it.
  app.get_formatter()->label("Usage", "usage");
  app.get_formatter()->column_width(26);
  app.require_subcommand(1);
  std::vector<cli::Command> commands;
  for (auto add : {cli::add_render, cli::add_irradiance, cli::add_info, cli::add_mesh, cli::add_bake, cli::add_view})
    commands.push_back(add(app));
  app.footer("Run 'penumbra <command> --help' for a command's options.");

  if (argc < 2) {
    std::fprintf(stderr, "%s", app.help().c_str());
    return 2;
  }
  if (argc == 2 && !std::strcmp(argv[1], "help")) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }
  if (const auto code = parse_command_line(app, argc, argv)) return *code;
  try {
    for (const cli::Command& c : commands)
      if (c.app->parsed()) return c.run();
    return 2;  // unreachable: require_subcommand(1)
  } catch (const std::exception& e) {
    // InputError (a bad file, named with the element) and any other failure alike.
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 1;
  }
}
