// The `reyes` subcommands. Each add_* function registers one subcommand's options on the
// parent app and returns how to run it once parsed (the result is the process exit status).
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace reyes {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_render_command(CLI::App& parent);
Command add_diff_command(CLI::App& parent);
Command add_dump_diff_command(CLI::App& parent);
Command add_oracle_command(CLI::App& parent);
Command add_verify_command(CLI::App& parent);
Command add_bench_command(CLI::App& parent);
Command add_sweep_command(CLI::App& parent);

}  // namespace reyes
