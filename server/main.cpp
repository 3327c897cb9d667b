// adhpackd: `serve` runs the lab's daemon; `run` runs one job spec here (batch schedulers);
// `backup`, `restore` (and `import`) are the admin's commands on a data directory; `token`
// manages the lab's named tokens, `key` its bundle-signing key and the other labs' keys it trusts.
#include <CLI/CLI.hpp>

#include "server/admin_commands.hpp"
#include "server/key_command.hpp"
#include "server/run_command.hpp"
#include "server/serve_cli.hpp"
#include "server/token_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"adhpackd: adhesive DEM simulation service"};
  app.require_subcommand(1);
  int exit_code = 0;
  adh::server::add_run_command(app, exit_code);
  adh::server::add_serve_command(app, exit_code);
  adh::server::add_backup_command(app, exit_code);
  adh::server::add_restore_command(app, exit_code);
  adh::server::add_import_command(app, exit_code);
  adh::server::add_token_command(app, exit_code);
  adh::server::add_key_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // usage errors exit 2, as everywhere in adhpack
  }
  return exit_code;
}
