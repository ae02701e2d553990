// Placeholder until the 'bench' command lands: registers it and fails clearly.
#include <CLI/CLI.hpp>
#include <iostream>

#include "reyes/compare/commands.h"

namespace reyes {

Command add_bench_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("bench", "(not available in this build yet)");
  app->allow_extras();
  return {app, [] {
            std::cerr << "reyes bench: not implemented in this build yet\n";
            return 2;
          }};
}

}  // namespace reyes
