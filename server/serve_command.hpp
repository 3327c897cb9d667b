#pragma once
// `adhpackd serve`: the HTTP daemon. main.cpp registers it with add_serve_command.
#include "server/config/serve_options.hpp"

namespace CLI {
class App;
}

namespace adh::server {

// Adds the `serve` subcommand (flags: --listen, --data, --workers, --io-threads, --token-file,
// --config, --drain-timeout, --log-level); its callback runs the daemon until SIGTERM/SIGINT.
void add_serve_command(CLI::App& app);

// Runs the daemon; returns the process exit code (0 after a clean drain).
int run_serve(const ServeOptions& options);

}  // namespace adh::server
