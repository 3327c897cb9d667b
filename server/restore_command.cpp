// `adhpackd restore BACKUP --data DIR`: checks a backup (integrity_check, schema version, every
// snapshot its results name) and restores it into a data directory that holds no ledger, under
// the directory's lock, so never beside a daemon serving it.
#include "server/admin_commands.hpp"

#include "server/data_dir_lock.hpp"
#include "server/store/backup.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace adh::server {
namespace {
struct RestoreOptions {
  DataDirOption dir;
  std::filesystem::path backup;
  bool check_only = false;
};

int run_restore(const RestoreOptions& o) {
  if (o.check_only) {
    const auto s = store::check_backup(o.backup);
    std::cout << s.to_json().dump(2) << std::endl;
    return s.snapshots_missing == 0 ? kAdminExitOk : kAdminExitFailed;
  }
  const auto data = o.dir.resolve();
  std::filesystem::create_directories(data);
  DataDirLock lock(data);
  const auto s = store::restore_data_dir(o.backup, data);
  std::cout << s.to_json().dump(2) << std::endl;
  std::cerr << "adhpackd restore: " << s.results << " result(s), " << s.jobs << " job(s) and " << s.snapshots
            << " snapshot(s) in " << data.string() << " (schema version " << s.schema_version
            << ", integrity_check: " << s.integrity << "); start the daemon on it\n";
  return kAdminExitOk;
}
}  // namespace

void add_restore_command(CLI::App& app, int& exit_code) {
  auto [cmd, opt] = add_admin_command<RestoreOptions>(app, exit_code, "restore", "Restore a backup into a data directory that holds no ledger", run_restore);
  cmd->add_option("backup", opt->backup, "a directory written by `adhpackd backup`")->required()->check(CLI::ExistingDirectory);
  cmd->add_flag("--check", opt->check_only, "only check the backup (integrity, schema version, snapshots); write nothing");
  cmd->footer("Example:\n  systemctl stop adhpackd && mv /var/lib/adhpack /var/lib/adhpack.old\n"
              "  adhpackd restore /srv/backup/adhpack-2026-12-15 --data /var/lib/adhpack && chown -R adhpack: /var/lib/adhpack\n"
              "  systemctl start adhpackd");
}

}  // namespace adh::server
