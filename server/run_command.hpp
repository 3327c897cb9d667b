#pragma once
// `adhpackd run SPEC.json`: one job, no server, the Result JSON on stdout. What batch
// schedulers call; exit 0 succeeded, 2 bad spec or usage, 3 run failed or cancelled.
namespace CLI {
class App;
}

namespace adh::server {

// Registers the subcommand; its exit status is written to `exit_code` when it runs.
void add_run_command(CLI::App& app, int& exit_code);

}  // namespace adh::server
