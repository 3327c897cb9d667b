#pragma once
// `adhpackd key generate | show | trust NAME PUBLIC_KEY | untrust NAME | list`: the daemon's own
// Ed25519 key, which signs the bundles it writes (server/signing_key.hpp), and the other labs'
// keys whose signed bundles its imports store as trusted (the ledger's trusted_keys, schema 6).
// trust, untrust and list work on the ledger beside a serving daemon, as `adhpackd token` does:
// the next import reads the change.
namespace CLI {
class App;
}

namespace adh::server {

// Registers the subcommand; its exit status is written to `exit_code` (0 done, 1 refused, 2 usage).
void add_key_command(CLI::App& app, int& exit_code);

}  // namespace adh::server
