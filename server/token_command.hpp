#pragma once
// `adhpackd token add NAME | list | revoke NAME | log`: the lab's named tokens, in the data
// directory's ledger. Safe while the daemon serves: it sees an added or revoked token on the
// next request.
namespace CLI {
class App;
}

namespace adh::server {

// Registers the subcommand; its exit status is written to `exit_code` (0 done, 1 refused, 2 usage).
void add_token_command(CLI::App& app, int& exit_code);

}  // namespace adh::server
