// adhpack results [filters]: GET /v1/results (JSON pages, or the server's CSV with --csv).
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct ResultsOptions {
  std::optional<double> ad_min, ad_max, radius_um, w, w_min, w_max;
  std::string fidelity, scene, label;
  SubmitterFilter who;
  int limit = 1000;
};

Query filters(const ResultsOptions& o, const std::string& submitter) {
  Query q;
  q.add("submitter", submitter);
  q.add("ad_min", o.ad_min).add("ad_max", o.ad_max).add("radius_um", o.radius_um);
  q.add("work_of_adhesion_mJ_m2", o.w).add("work_of_adhesion_min", o.w_min).add("work_of_adhesion_max", o.w_max);
  q.add("fidelity", o.fidelity).add("scene", o.scene).add("label", o.label);
  return q;
}

int run_results(const ResultsOptions& o, Context& ctx) {
  const std::string submitter = submitter_of(o.who, ctx);
  if (ctx.format() == Format::csv) {
    Query q = filters(o, submitter);
    q.add("format", std::string("csv")).add("limit", std::optional<long long>(o.limit));
    const auto r = ctx.raw("GET", "/v1/results" + q.str());
    if (r.status != 200) throw_http_error(r, "GET /v1/results");
    if (r.content_type().find("text/csv") == std::string::npos)
      throw CliError(kExitError, "malformed reply to GET /v1/results?format=csv: content type '" + r.content_type() + "', not text/csv");
    std::string out;
    out.reserve(r.body.size());
    for (char c : r.body)
      if (c != '\r') out += c;
    std::cout << out;
    if (!r.header("x-next-cursor").empty()) note("more results than --limit " + std::to_string(o.limit));
    return kExitOk;
  }
  json items = json::array();
  std::string cursor;
  do {
    Query q = filters(o, submitter);
    q.add("limit", std::optional<long long>(std::min(1000, o.limit - static_cast<int>(items.size())))).add("cursor", cursor);
    json page = ctx.get("/v1/results" + q.str());
    for (auto& j : page.at("items")) items.push_back(std::move(j));
    cursor = page.contains("next_cursor") && page["next_cursor"].is_string() ? page["next_cursor"].get<std::string>() : "";
  } while (!cursor.empty() && static_cast<int>(items.size()) < o.limit);
  if (ctx.format() == Format::json) return print_json(items), kExitOk;
  // A deposition whose bed has no measurement slab has no φ or Z; the note says why, in place of
  // blank columns (docs/physics.md (5.1)).
  Table t{{"job", "scene", "ad", "radius_um", "fidelity", "phi", "z_mean", "settled", "sim_time_s", "label", "submitter", "note"}, {}};
  for (const auto& r : items) {
    std::string phi = cell_at(r, "/phi"), z = cell_at(r, "/z_mean"), why;
    const json* valid = r.contains("/result/analysis_valid"_json_pointer) ? &r.at("/result/analysis_valid"_json_pointer) : nullptr;
    if (valid && valid->is_boolean() && !valid->get<bool>()) {
      const std::string reason = cell_at(r, "/result/analysis_reason");
      why = "no phi/Z: " + (reason.empty() ? std::string("analysis invalid") : reason);
      if (phi.empty()) phi = "-";
      if (z.empty()) z = "-";
    }
    t.rows.push_back({cell_at(r, "/job_id"), cell_at(r, "/scene"), cell_at(r, "/ad"), cell_at(r, "/radius_um"),
                      cell_at(r, "/fidelity"), phi, z, cell_at(r, "/result/settled"), cell_at(r, "/result/sim_time_s"),
                      cell_at(r, "/label"), cell_at(r, "/submitter"), why});
  }
  print_table(t, ctx.format());
  if (!cursor.empty()) note("more results than --limit " + std::to_string(o.limit) + "; raise --limit to see them");
  return kExitOk;
}
}  // namespace

void setup_results(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<ResultsOptions>();
  auto* sub = app.add_subcommand("results", "Stored results: packing fraction phi and coordination Z per run");
  sub->add_option("--ad-min", opt->ad_min, "adhesion number Ad >= X")->check(CLI::NonNegativeNumber);
  sub->add_option("--ad-max", opt->ad_max, "adhesion number Ad <= Y")->check(CLI::NonNegativeNumber);
  sub->add_option("--radius-um", opt->radius_um, "sphere radius in um (exact)")->check(CLI::PositiveNumber);
  sub->add_option("--w", opt->w, "work of adhesion in mJ/m^2 (exact)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-min", opt->w_min, "work of adhesion >= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-max", opt->w_max, "work of adhesion <= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  sub->add_option("--fidelity", opt->fidelity, "fidelity preset")->check(CLI::IsMember({"draft", "standard", "reference"}));
  sub->add_option("--scene", opt->scene, "scene")->check(CLI::IsMember({"collision", "pull_off", "deposition"}));
  sub->add_option("--label", opt->label, "only results of jobs with exactly this label");
  add_submitter_flags(sub, opt->who, "results of jobs");
  sub->add_option("--limit", opt->limit, "at most this many results")->check(CLI::Range(1, 100000))->capture_default_str();
  sub->footer(example("  adhpack results --scene deposition --ad-min 1 --ad-max 100\n"
                      "  adhpack results --radius-um 5 --csv > phi_z.csv\n"
                      "  adhpack results --mine\n  adhpack results --by alice"));
  on_run(sub, ctx, opt, run_results);
}

}  // namespace adh::client
