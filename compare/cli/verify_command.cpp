// Placeholder until the 'verify' command lands: registers it and fails clearly.
#include <CLI/CLI.hpp>
#include <iostream>

#include "reyes/compare/commands.h"

namespace reyes {

Command add_verify_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("verify", "(not available in this build yet)");
  app->allow_extras();
  return {app, [] {
            std::cerr << "reyes verify: not implemented in this build yet\n";
            return 2;
          }};
}

}  // namespace reyes
