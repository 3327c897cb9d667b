#pragma once
// The admin's offline commands on a data directory: `adhpackd backup` (beside a serving daemon),
// `adhpackd restore` and `adhpackd import` (each holds the directory's lock while it writes, so
// none runs beside a daemon on the same directory). Each lives in its own file; all print a JSON
// summary on stdout, messages on stderr, and exit 0, 2 for a refusal (bad input, directory in
// use, a corrupt or foreign file) or 1 for any other failure.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>

namespace CLI {
class App;
}

namespace adh::server {

void add_backup_command(CLI::App& app, int& exit_code);
void add_restore_command(CLI::App& app, int& exit_code);
void add_import_command(CLI::App& app, int& exit_code);

// The data directory a command works on: --data when given, else the config file's "data" (the
// daemon's --config file), else the daemon's default.
struct DataDirOption {
  std::filesystem::path data;
  std::string config;
  bool data_given = false;
  std::filesystem::path resolve() const;
};
void add_data_dir_options(CLI::App* cmd, DataDirOption& o);

// Registers `adhpackd NAME` with --data/--config into `dir` and `run` as its exit code; an
// exception `run` lets out is a refusal: "adhpackd NAME: what" on stderr, kAdminExitRefused.
CLI::App* add_admin_command(CLI::App& app, int& exit_code, const std::string& name, const std::string& about,
                            DataDirOption& dir, std::function<int()> run);
// The same with a fresh Options (holding the DataDirOption `dir`) given to `run`; returns the
// command and the options, for the command's own arguments.
template <class Options>
std::pair<CLI::App*, std::shared_ptr<Options>> add_admin_command(CLI::App& app, int& exit_code, const std::string& name,
                                                                 const std::string& about, int (*run)(const Options&)) {
  auto opt = std::make_shared<Options>();
  auto* cmd = add_admin_command(app, exit_code, name, about, opt->dir, [opt, run] { return run(*opt); });
  return {cmd, opt};
}

inline constexpr int kAdminExitOk = 0;
inline constexpr int kAdminExitFailed = 1;
inline constexpr int kAdminExitRefused = 2;

}  // namespace adh::server
