// adhpack import BUNDLE: checks a results bundle here (format, version, every checksum), then
// sends it to POST /v1/import, which checks it again, deduplicates by spec hash and code version
// and stores it in one transaction: all of it or, on any refusal, nothing.
#include "bundle/bundle.hpp"
#include "client/commands/commands.hpp"
#include "client/output.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct ImportOptions {
  std::string bundle;
};

int run_import(const ImportOptions& o, Context& ctx) {
  bundle::Bundle b;
  try {
    b = bundle::read_bundle(o.bundle);
  } catch (const bundle::BundleError& e) {
    throw CliError(kExitUsage, "refused " + o.bundle + ": " + e.what(), {"nothing was sent to the server"});
  }
  const json summary = ctx.post("/v1/import", bundle::to_wire(b));
  if (ctx.format() == Format::json) return print_json(summary), kExitOk;
  print_fields({{"records", summary.value("records", 0)},
                {"imported", summary.value("imported", 0)},
                {"existing", summary.value("existing", 0)},
                {"snapshots", summary.value("snapshots", 0)}},
               ctx.format());
  note("imported " + std::to_string(summary.value("imported", 0)) + " of " + std::to_string(summary.value("records", 0)) +
       " result(s); " + std::to_string(summary.value("existing", 0)) + " were already in the server's ledger");
  return kExitOk;
}
}  // namespace

void setup_import(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<ImportOptions>(app, ctx, "import", "Merge a results bundle (adhpack export, adhpackd run --out) into the server", run_import);
  sub->add_option("BUNDLE", opt->bundle, "a bundle directory")->required();
  sub->footer(example("  adhpackd run spec.json --out laptop-run && adhpack import laptop-run\n"
                      "  adhpack --url http://other-lab:8080 export theirs && adhpack import theirs"));
}

}  // namespace adh::client
