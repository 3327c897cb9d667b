// `adhpackd import BUNDLE --data DIR`: merges a results bundle (`adhpack export`, `adhpackd run
// --out`) into a data directory offline, under the directory's lock: with a daemon serving it,
// the lock refuses and the message says to import through the daemon (`adhpack import`).
#include "server/admin_commands.hpp"

#include "server/data_dir_lock.hpp"
#include "server/import.hpp"
#include "server/store/ledger.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace adh::server {
namespace {
struct ImportOptions {
  DataDirOption dir;
  std::filesystem::path bundle;
};

int run_import(const ImportOptions& o) {
  std::filesystem::path data;
  try {
    data = o.dir.resolve();
    const bundle::Bundle b = bundle::read_bundle(o.bundle);  // verified before the ledger is touched
    std::filesystem::create_directories(data / "snapshots");
    std::unique_ptr<DataDirLock> lock;
    try {
      lock = std::make_unique<DataDirLock>(data);
    } catch (const std::exception& e) {
      std::cerr << "adhpackd import: " << e.what() << "; import through it instead: adhpack import "
                << o.bundle.string() << "\n";
      return kAdminExitRefused;
    }
    store::Store store(data / "adhpack.sqlite");
    const ImportSummary s = import_bundle(store, b, data / "snapshots", "adhpackd import (offline)");
    std::cout << s.to_json().dump(2) << std::endl;
    std::cerr << "adhpackd import: " << s.imported << " of " << s.records << " result(s) imported into " << data.string()
              << ", " << s.existing << " already there, " << s.snapshots << " snapshot(s)\n";
    return kAdminExitOk;
  } catch (const bundle::BundleError& e) {
    std::cerr << "adhpackd import: refused " << o.bundle.string() << ": " << e.what() << "; nothing was imported\n";
    return kAdminExitRefused;
  } catch (const std::exception& e) {
    std::cerr << "adhpackd import: " << e.what() << "; nothing was imported\n";
    return kAdminExitFailed;
  }
}
}  // namespace

void add_import_command(CLI::App& app, int& exit_code) {
  auto [cmd, opt] = add_admin_command<ImportOptions>(app, exit_code, "import", "Merge a results bundle into a data directory (the daemon stopped)", run_import);
  cmd->add_option("bundle", opt->bundle, "a bundle directory (adhpack export, adhpackd run --out)")->required();
  cmd->footer("Example:\n  adhpackd import laptop-runs --data /var/lib/adhpack\n"
              "With the daemon serving that directory, use `adhpack import BUNDLE` instead.");
}

}  // namespace adh::server
