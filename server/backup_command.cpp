// `adhpackd backup DEST`: a consistent copy of the ledger (SQLite's online backup API) and of the
// snapshots its results name, while the daemon serves and jobs run. It takes no lock: it only
// reads, and SQLite orders that read against the daemon's writes, so it works beside the
// daemon's lock on the data directory (which only keeps a second *writer* out).
#include "server/admin_commands.hpp"

#include "server/config/serve_options.hpp"
#include "server/store/backup.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace adh::server {

std::filesystem::path DataDirOption::resolve() const {
  if (data_given || config.empty()) return data;
  ServeOptions o;
  apply_config_file(config, o, ",");
  return o.data;
}

void add_data_dir_options(CLI::App* cmd, DataDirOption& o) {
  o.data = ServeOptions{}.data;
  cmd->add_option("--data", o.data, "the daemon's data directory (adhpack.sqlite, snapshots/)")->capture_default_str()
      ->each([&o](const std::string&) { o.data_given = true; });
  cmd->add_option("--config", o.config, "the daemon's JSON config file: its \"data\" when --data is not given")
      ->check(CLI::ExistingFile);
}

CLI::App* add_admin_command(CLI::App& app, int& exit_code, const std::string& name, const std::string& about,
                            DataDirOption& dir, std::function<int()> run) {
  auto* cmd = app.add_subcommand(name, about);
  add_data_dir_options(cmd, dir);
  cmd->callback([name, run = std::move(run), &exit_code] {
    try {
      exit_code = run();
    } catch (const std::exception& e) {
      std::cerr << "adhpackd " << name << ": " << e.what() << "\n";
      exit_code = kAdminExitRefused;
    }
  });
  return cmd;
}

namespace {
struct BackupOptions {
  DataDirOption dir;
  std::filesystem::path dest;
};

int run_backup(const BackupOptions& o) {
  const auto data = o.dir.resolve();
  const auto s = store::backup_data_dir(data, o.dest);
  std::cout << s.to_json().dump(2) << std::endl;
  std::cerr << "adhpackd backup: " << s.results << " result(s), " << s.jobs << " job(s) and " << s.snapshots
            << " snapshot(s) of " << data.string() << " in " << o.dest.string() << " (integrity_check: " << s.integrity
            << ")\n";
  if (s.snapshots_missing > 0)
    std::cerr << "adhpackd backup: warning: " << s.snapshots_missing
              << " snapshot(s) named by results were already missing from the data directory\n";
  return s.integrity == "ok" ? kAdminExitOk : kAdminExitFailed;
}
}  // namespace

void add_backup_command(CLI::App& app, int& exit_code) {
  auto [cmd, opt] = add_admin_command<BackupOptions>(app, exit_code, "backup", "Copy the ledger and its snapshots to DEST while the daemon serves", run_backup);
  cmd->add_option("dest", opt->dest, "a new (or empty) directory for the backup")->required();
  cmd->footer("Example:\n  adhpackd backup --config /etc/adhpack/adhpackd.json /srv/backup/adhpack-$(date +%F)\n"
              "Restore with `adhpackd restore BACKUP --data NEW_DIR` (the daemon stopped, or on another directory).");
}

}  // namespace adh::server
