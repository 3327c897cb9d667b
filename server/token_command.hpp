#pragma once
// `adhpackd token add NAME | list | revoke NAME | log`: the lab's named tokens, in the data
// directory's ledger. Safe while the daemon serves: it sees an added or revoked token on the
// next request.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}
namespace adh::store {
class Store;
}

namespace adh::server {

// What `adhpackd key` (key_command.cpp) shares with this command:
// the account that ran the command, as the admin log records it (sudo's caller if under sudo);
std::string admin_actor();
// a time as the listings print it (2026-12-15T13:54:18Z);
std::string utc_time(double unix_s);
// the data directory of an action: --data, else the "data" key of --config, else the serve default;
std::filesystem::path admin_data_dir(CLI::App* action, const std::filesystem::path& data, const std::string& config);
// the ledger of an existing data directory, owned by this account (`command` names the command
// the refusal tells the owner to run);
std::unique_ptr<store::Store> open_existing_ledger(const std::filesystem::path& data, const std::string& command);
// `body`'s exit status into exit_code, a thrown error as "error: ..." and 1; log lines to stderr.
void run_admin_action(int& exit_code, const char* logger, const std::function<int()>& body);

// Registers the subcommand; its exit status is written to `exit_code` (0 done, 1 refused, 2 usage).
void add_token_command(CLI::App& app, int& exit_code);

}  // namespace adh::server
