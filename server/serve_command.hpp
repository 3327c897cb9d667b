#pragma once
// `adhpackd serve`: the HTTP daemon, run from options however they were given (serve_cli.cpp
// reads them from the command line).
#include "server/config/serve_options.hpp"

namespace adh::server {

// Runs the daemon; returns the process exit code (0 after a clean drain).
int run_serve(const ServeOptions& options);

}  // namespace adh::server
