#pragma once
// `adhpackd serve`'s command line; main.cpp registers it with add_serve_command.
namespace CLI {
class App;
}

namespace adh::server {

// Adds the `serve` subcommand (flags: --listen, --data, --workers, --io-threads, --token-file,
// --config, --drain-timeout, --log-level, --allowed-host, --allowed-origin, --dashboard-dir); its
// callback runs the daemon (run_serve) until SIGTERM/SIGINT and writes its exit status to
// `exit_code` (0 after a clean drain, 2 bad options or data directory in use, 1 any other start-up
// failure), like add_run_command.
void add_serve_command(CLI::App& app, int& exit_code);

}  // namespace adh::server
