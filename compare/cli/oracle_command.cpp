// Placeholder until the 'oracle' command lands: registers it and fails clearly.
#include <CLI/CLI.hpp>
#include <iostream>

#include "reyes/compare/commands.h"

namespace reyes {

Command add_oracle_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("oracle", "(not available in this build yet)");
  app->allow_extras();
  return {app, [] {
            std::cerr << "reyes oracle: not implemented in this build yet\n";
            return 2;
          }};
}

}  // namespace reyes
