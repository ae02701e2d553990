// The `reyes` command-line tool: renders with either backend and runs the verification checks.
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "reyes/compare/commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "reyes: a Reyes renderer written twice (CPU reference, CUDA megakernel) and the checks\n"
      "that prove the two agree. Run 'reyes COMMAND --help' for a command's options."};
  app.require_subcommand(1);
  std::vector<reyes::Command> commands = {
      reyes::add_render_command(app),    reyes::add_diff_command(app),
      reyes::add_dump_diff_command(app), reyes::add_oracle_command(app),
      reyes::add_verify_command(app),    reyes::add_bench_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  for (const reyes::Command& c : commands)
    if (c.app && c.app->parsed()) return c.run();
  return 2;
}
