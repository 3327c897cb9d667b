#include "server/token_command.hpp"

#include "server/auth/tokens.hpp"
#include "server/config/serve_options.hpp"
#include "server/store/ledger.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>

namespace adh::server {
namespace {

struct TokenOptions {
  std::filesystem::path data = ServeOptions{}.data;
  std::string config;
  std::string name;
};

}  // namespace

// The account that ran the command, as the admin log records it (sudo's caller if under sudo).
std::string admin_actor() {
  if (const char* s = std::getenv("SUDO_USER"); s && *s) return std::string(s) + " (via sudo)";
  if (const passwd* pw = ::getpwuid(::geteuid())) return pw->pw_name;
  return "uid " + std::to_string(::geteuid());
}

std::string utc_time(double unix_s) {
  const auto secs = static_cast<std::time_t>(std::floor(unix_s));
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The data directory from --data, else the "data" key of --config, else the serve default.
std::filesystem::path admin_data_dir(CLI::App* action, const std::filesystem::path& data, const std::string& config) {
  if (config.empty() || action->get_parent()->count("--data") > 0) return data;
  ServeOptions s;
  s.data = data;
  apply_config_file(config, s, ",");
  return s.data;
}

// The ledger of an existing data directory; a typo in --data must not create an empty one.
std::unique_ptr<store::Store> open_existing_ledger(const std::filesystem::path& data, const std::string& command) {
  const auto db = data / "adhpack.sqlite";
  if (!std::filesystem::exists(db))
    throw std::runtime_error("no ledger at " + db.string() + " (is --data the daemon's data directory? run "
                             "`adhpackd serve --data " + data.string() + "` once to create it)");
  // SQLite's -wal and -shm files made by another account (root) would lock the daemon's own
  // account out of its ledger.
  struct stat st {};
  if (::stat(db.c_str(), &st) == 0 && st.st_uid != ::geteuid()) {
    const passwd* owner = ::getpwuid(st.st_uid);
    const std::string name = owner ? owner->pw_name : std::to_string(st.st_uid);
    throw std::runtime_error("the ledger " + db.string() + " belongs to '" + name +
                             "'; run this as that account: sudo -u " + name + " adhpackd " + command + " ...");
  }
  return std::make_unique<store::Store>(db);
}

void run_admin_action(int& exit_code, const char* logger, const std::function<int()>& body) {
  // stdout carries the token, the key and the listings: the ledger's own messages (a migration) go to stderr.
  spdlog::set_default_logger(spdlog::stderr_logger_st(logger));
  try {
    exit_code = body();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    exit_code = 1;
  }
}

namespace {
std::string actor() { return admin_actor(); }
std::string utc(double unix_s) { return utc_time(unix_s); }
std::filesystem::path data_dir(CLI::App* cmd, const TokenOptions& o) { return admin_data_dir(cmd, o.data, o.config); }
std::unique_ptr<store::Store> open_store(const std::filesystem::path& data) { return open_existing_ledger(data, "token"); }

int run_add(const std::filesystem::path& data, const std::string& name) {
  if (auto why = auth::token_name_problem(name); !why.empty()) {
    std::cerr << "error: " << why << "\n";
    return 2;
  }
  auto st = open_store(data);
  const std::string token = auth::new_token();
  if (!st->add_token(name, auth::sha256_hex(token), actor())) {
    std::cerr << "error: '" << name << "' already has a live token; `adhpackd token revoke " << name
              << "` first to replace it\n";
    return 1;
  }
  std::cout << token << "\n";
  std::cerr << "token for '" << name << "' added; it is shown only now (the ledger keeps its SHA-256). "
            << "Give it to " << name << " for ADHPACK_TOKEN or the client's config file. Writes now need a token.\n";
  return 0;
}

int run_revoke(const std::filesystem::path& data, const std::string& name) {
  auto st = open_store(data);
  if (!st->revoke_token(name, actor())) {
    std::cerr << "error: '" << name << "' has no live token (see `adhpackd token list`)\n";
    return 1;
  }
  std::cerr << "token of '" << name << "' revoked; the daemon refuses it from its next request on\n";
  return 0;
}

int run_list(const std::filesystem::path& data) {
  auto st = open_store(data);
  std::cout << "name\tstate\tcreated_at\tcreated_by\trevoked_at\n";
  for (const auto& t : st->tokens())
    std::cout << t.name << '\t' << (t.revoked_at ? "revoked" : "live") << '\t' << utc(t.created_at) << '\t'
              << t.created_by << '\t' << (t.revoked_at ? utc(*t.revoked_at) : "-") << '\n';
  return 0;
}

int run_log(const std::filesystem::path& data) {
  auto st = open_store(data);
  for (const auto& e : st->admin_log(1000)) std::cout << utc(e.at) << '\t' << e.actor << '\t' << e.action << '\t' << e.subject << '\n';
  return 0;
}

// Runs `body`, turning a thrown error into a message and exit status 1.
template <class F>
void guarded(int& exit_code, F body) {
  run_admin_action(exit_code, "adhpackd-token", body);
}
}  // namespace

void add_token_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<TokenOptions>();
  auto* cmd = app.add_subcommand("token", "Named tokens of the lab's users (add, list, revoke, log)");
  cmd->add_option("--data", o->data, "the daemon's data directory")->capture_default_str();
  cmd->add_option("--config", o->config, "the daemon's JSON config file (its \"data\" key)")->check(CLI::ExistingFile);
  cmd->require_subcommand(1);
  cmd->footer("\nExample:\n  adhpackd token --data /var/lib/adhpack add alice > alice.token\n"
              "  adhpackd token --data /var/lib/adhpack revoke alice\n");

  auto* add = cmd->add_subcommand("add", "Make a token for NAME and print it once (only its SHA-256 is stored)");
  add->add_option("NAME", o->name, "user name: letters, digits, . _ - (at most 64)")->required();
  add->fallthrough();  // --data and --config may follow the action too
  add->callback([add, o, &exit_code] { guarded(exit_code, [&] { return run_add(data_dir(add, *o), o->name); }); });

  auto* revoke = cmd->add_subcommand("revoke", "Revoke NAME's token (the daemon refuses it at once)");
  revoke->add_option("NAME", o->name, "user name")->required();
  revoke->fallthrough();  // --data and --config may follow the action too
  revoke->callback([revoke, o, &exit_code] { guarded(exit_code, [&] { return run_revoke(data_dir(revoke, *o), o->name); }); });

  auto* list = cmd->add_subcommand("list", "The tokens: name, live or revoked, when and by whom made");
  list->fallthrough();  // --data and --config may follow the action too
  list->callback([list, o, &exit_code] { guarded(exit_code, [&] { return run_list(data_dir(list, *o)); }); });

  auto* log_cmd = cmd->add_subcommand("log", "The admin log: every token added or revoked and key trusted or untrusted, when and by whom");
  log_cmd->fallthrough();  // --data and --config may follow the action too
  log_cmd->callback([log_cmd, o, &exit_code] { guarded(exit_code, [&] { return run_log(data_dir(log_cmd, *o)); }); });
}

}  // namespace adh::server
