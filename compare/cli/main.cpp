// The `reyes` command-line tool: renders with either backend and runs the verification checks.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstring>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "reyes/compare/commands.h"
#include "reyes/compare/exit_codes.h"

namespace {

// Levenshtein distance, for "did you mean" on a mistyped command.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reyes " REYES_VERSION
               ": a Reyes renderer written twice (CPU reference, CUDA megakernel) and the checks\n"
               "that prove the two agree. Run 'reyes COMMAND --help' for a command's options."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("reyes ") + REYES_VERSION);
  app.footer(reyes::exit_code_table());
  std::vector<reyes::Command> commands = {
      reyes::add_render_command(app),    reyes::add_diff_command(app),
      reyes::add_dump_diff_command(app), reyes::add_oracle_command(app),
      reyes::add_verify_command(app),    reyes::add_bench_command(app),
      reyes::add_sweep_command(app),
  };
  for (const reyes::Command& c : commands) c.app->footer(reyes::exit_code_table());
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string nearest;
    size_t best = ~size_t(0);
    bool known = false;
    for (const reyes::Command& c : commands) {
      known = known || c.app->get_name() == word;
      const size_t d = edit_distance(word, c.app->get_name());
      if (d < best) best = d, nearest = c.app->get_name();
    }
    if (!known) {
      std::cerr << "reyes: unknown command '" << word << "'";
      if (best <= 3) std::cerr << "; did you mean '" << nearest << "'?";
      std::cerr << "\nRun 'reyes --help' for the commands.\n";
      return reyes::kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, the version, or the error
    return code == 0 ? reyes::kExitOk : reyes::kExitUsage;
  }
  for (const reyes::Command& c : commands) {
    if (!(c.app && c.app->parsed())) continue;
    try {
      return c.run();
    } catch (const std::bad_alloc&) {
      std::cerr << "reyes " << c.app->get_name()
                << ": out of memory (lower --resolution or --spp, or raise --shading-rate)\n";
      return reyes::kExitOutOfMemory;
    } catch (const std::exception& e) {
      std::cerr << "reyes " << c.app->get_name() << ": internal error: " << e.what() << "\n";
      return reyes::kExitInternal;
    }
  }
  return reyes::kExitUsage;
}
