// Placeholder until the 'dump-diff' command lands: registers it and fails clearly.
#include <CLI/CLI.hpp>
#include <iostream>

#include "reyes/compare/commands.h"

namespace reyes {

Command add_dump_diff_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("dump-diff", "(not available in this build yet)");
  app->allow_extras();
  return {app, [] {
            std::cerr << "reyes dump-diff: not implemented in this build yet\n";
            return 2;
          }};
}

}  // namespace reyes
