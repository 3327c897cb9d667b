#pragma once
// `adhpackd serve`: the HTTP daemon. main.cpp registers it with add_serve_command.
#include "server/config/serve_options.hpp"

namespace CLI {
class App;
}

namespace adh::server {

// Adds the `serve` subcommand (flags: --listen, --data, --workers, --io-threads, --token-file,
// --config, --drain-timeout, --log-level); its callback runs the daemon until SIGTERM/SIGINT
// and writes its exit status to `exit_code` (0 after a clean drain, 2 bad options or data
// directory in use, 1 any other start-up failure), like add_run_command.
void add_serve_command(CLI::App& app, int& exit_code);
// Same, for a main() that does not collect exit codes: a failure ends the process with
// std::exit(status) once the daemon has shut down.
void add_serve_command(CLI::App& app);

// Runs the daemon; returns the process exit code (0 after a clean drain).
int run_serve(const ServeOptions& options);

}  // namespace adh::server
