// adhpack: the command-line client of adhpackd (HTTP/JSON). Global --url/--token (or
// ADHPACK_URL/ADHPACK_TOKEN, or $XDG_CONFIG_HOME/adhpack/config.json), data on stdout,
// messages on stderr, exit codes 0 ok, 1 error, 2 usage, 3 job failed/cancelled, 4 auth,
// 5 not found (130 when Ctrl-C stops a wait).
#include "client/commands/commands.hpp"
#include "client/context.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

using namespace adh::client;

int main(int argc, char** argv) {
  Context ctx;
  CLI::App app{"adhpack: submit adhesive-DEM jobs to adhpackd and read back their results"};
  app.set_version_flag("--version", std::string("adhpack ") + ADH_CODE_VERSION);
  app.footer(
      "\nServer: --url, else ADHPACK_URL, else \"url\" in $XDG_CONFIG_HOME/adhpack/config.json, else " +
      std::string(kDefaultUrl) +
      ".\nToken (write endpoints): --token, else ADHPACK_TOKEN, else \"token\" in the config file.\n"
      "CA for https:// (default: the system's): --ca-file, else ADHPACK_CA_FILE, else \"ca_file\" in the config file.\n"
      "Exit codes: 0 ok, 1 error, 2 usage, 3 job failed or cancelled, 4 auth, 5 not found, 130 interrupted wait.\n"
      "\nExample:\n  adhpack --url http://127.0.0.1:8080 submit examples/collision.json --wait\n"
      "  adhpack results --ad-min 1 --csv > phi_z.csv\n");
  app.require_subcommand(1);
  app.fallthrough();  // global options are accepted after the subcommand too
  app.add_option("--url", ctx.g.url, "adhpackd base URL (http://HOST:PORT or https://HOST:PORT)");
  app.add_option("--token", ctx.g.token, "bearer token for write endpoints");
  app.add_option("--config", ctx.g.config_file, "config file (JSON: {\"url\": ..., \"token\": ..., \"ca_file\": ...})");
  app.add_option("--ca-file", ctx.g.ca_file, "PEM CA certificate(s) to verify an https:// daemon with (default: the system's)");
  auto* json_flag = app.add_flag("--json", ctx.g.json, "print JSON (for scripts)");
  app.add_flag("--csv", ctx.g.csv, "print CSV with a header row (for scripts)")->excludes(json_flag);
  app.add_option("--timeout", ctx.g.timeout_s, "seconds to wait for each HTTP reply")
      ->check(CLI::Range(0.1, 86400.0))
      ->capture_default_str();
  app.add_option("--connect-timeout", ctx.g.connect_timeout_s, "seconds to wait for the TCP connection")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();

  setup_submit(app, ctx);
  setup_sweep(app, ctx);
  setup_status(app, ctx);
  setup_wait(app, ctx);
  setup_list(app, ctx);
  setup_results(app, ctx);
  setup_eos(app, ctx);
  setup_mlp(app, ctx);
  setup_phase_diagram(app, ctx);
  setup_cancel(app, ctx);
  setup_download(app, ctx);
  setup_health(app, ctx);
  setup_plot(app, ctx);
  setup_export(app, ctx);
  setup_import(app, ctx);
  setup_predict(app, ctx);
  setup_suggest(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  if (!ctx.run) return kExitUsage;
  try {
    ctx.resolve();
    return ctx.run();
  } catch (const CliError& e) {
    std::cerr << "error: " << e.what() << '\n';
    for (const auto& d : e.details()) std::cerr << "  " << d << '\n';
    return e.code();
  } catch (const nlohmann::json::exception& e) {
    // A reply that parsed as JSON but does not have the shape the API promises.
    std::cerr << "error: unexpected reply from the server (" << e.what() << ")\n";
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitError;
  }
}
