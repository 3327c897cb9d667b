// adhpack health: GET /healthz and /readyz (exit 1 when the daemon is up but not ready).
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "json/strict_json.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct HealthOptions {};

int run_health(const HealthOptions&, Context& ctx) {
  json h = ctx.get("/healthz");
  json out{{"url", ctx.url}, {"status", h.value("status", "?")}, {"code_version", h.value("code_version", "")}};
  const auto r = ctx.raw("GET", "/readyz");
  json ready;
  try {
    ready = json_io::read_json(r.body, "GET /readyz");
  } catch (const json_io::JsonReadError&) {
    throw CliError(kExitError, "malformed reply to GET /readyz: not JSON");
  }
  const bool ok = r.status == 200;
  out["ready"] = ok;
  if (ok) out["workers"] = ready.value("workers", 0);
  else out["reason"] = ready.value("detail", std::string("not ready"));
  print_fields(out, ctx.format());
  if (!ok) note("adhpackd at " + ctx.url + " is up but not ready");
  return ok ? kExitOk : kExitError;
}
}  // namespace

void setup_health(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<HealthOptions>(app, ctx, "health", "Is the daemon up and ready? (its version and workers)", run_health);
  sub->footer(example("  adhpack health\n  ADHPACK_URL=http://node7:8080 adhpack health --json"));
}

}  // namespace adh::client
