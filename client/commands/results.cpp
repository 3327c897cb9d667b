// adhpack results [filters]: GET /v1/results (JSON pages, or the server's CSV with --csv).
#include "client/commands/commands.hpp"
#include "client/csv_filter.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct ResultsOptions {
  ResultSelection select;
  int limit = 1000;
  bool wide = false;  // labels and notes whole, however wide the table gets
};

// Free text (labels, notes) in a table: cut to this many characters with an ellipsis unless --wide.
constexpr std::size_t kMaxTextCell = 28;

std::string fit(const std::string& text, bool wide) {
  if (wide || text.size() <= kMaxTextCell) return text;
  std::size_t cut = kMaxTextCell - 1;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return text.substr(0, cut) + "\u2026";
}

int run_results(const ResultsOptions& o, Context& ctx) {
  if (ctx.format() == Format::csv) {
    Query q = result_query(o.select, ctx);
    // --sweep: the rows of the sweep's jobs among every row the other filters leave (the CSV
    // listing has no sweep filter), then --limit of them.
    const auto sweep_ids = sweep_job_ids(o.select, ctx);
    q.add("format", std::string("csv")).add("limit", std::optional<long long>(o.select.sweep ? 100000 : o.limit));
    const auto r = ctx.raw("GET", "/v1/results" + q.str());
    if (r.status != 200) throw_http_error(r, "GET /v1/results");
    if (r.content_type().find("text/csv") == std::string::npos)
      throw CliError(kExitError, "malformed reply to GET /v1/results?format=csv: content type '" + r.content_type() + "', not text/csv");
    bool more = !r.header("x-next-cursor").empty();
    const std::string body =
        o.select.sweep ? keep_csv_rows(r.body, sweep_ids, static_cast<std::size_t>(o.limit), &more) : r.body;
    std::string out;
    out.reserve(body.size());
    for (char c : body)
      if (c != '\r') out += c;
    std::cout << out;
    if (more) note("more results than --limit " + std::to_string(o.limit));
    return kExitOk;
  }
  const auto [items, more] = select_results(o.select, ctx, o.limit);
  if (ctx.format() == Format::json) return print_json(items), kExitOk;
  // A deposition whose bed has no measurement slab has no φ or Z, and one too thin or tenuous to
  // measure has numbers that are no measurement; the note says which, in place of bare columns
  // (docs/physics.md (5.1)). TABOR is the Tabor parameter (JKR holds above 1, (2.10)).
  Table t{{"job", "scene", "ad", "radius_um", "w", "fidelity", "phi", "z_mean", "tabor", "settled", "sim_time_s", "label",
           "submitter", "note"},
          {}};
  for (const auto& r : items) {
    std::string phi = cell_at(r, "/phi"), z = cell_at(r, "/z_mean"), why;
    const json* valid = r.contains("/result/analysis_valid"_json_pointer) ? &r.at("/result/analysis_valid"_json_pointer) : nullptr;
    if (valid && valid->is_boolean() && !valid->get<bool>()) {
      const std::string reason = cell_at(r, "/result/analysis_reason");
      why = (phi.empty() ? "no phi/Z: " : "not measurable: ") + (reason.empty() ? std::string("analysis invalid") : reason);
      if (phi.empty()) phi = "-";
      if (z.empty()) z = "-";
    }
    t.rows.push_back({cell_at(r, "/job_id"), cell_at(r, "/scene"), cell_at(r, "/ad"), cell_at(r, "/radius_um"),
                      cell_at(r, "/work_of_adhesion_mJ_m2"), cell_at(r, "/fidelity"), phi, z,
                      cell_at(r, "/result/tabor_parameter"), cell_at(r, "/result/settled"), cell_at(r, "/result/sim_time_s"),
                      fit(cell_at(r, "/label"), o.wide), cell_at(r, "/submitter"), fit(why, o.wide)});
  }
  print_table(t, ctx.format());
  note_if_cut(more, "results", o.limit);
  return kExitOk;
}
}  // namespace

void setup_results(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<ResultsOptions>(app, ctx, "results", "Stored results: packing fraction phi and coordination Z per run", run_results);
  add_result_selection_flags(sub, opt->select);
  sub->add_option("--limit", opt->limit, "at most this many results")->check(CLI::Range(1, 100000))->capture_default_str();
  sub->add_flag("--wide", opt->wide, "print labels and notes whole (the table cuts them at " + std::to_string(kMaxTextCell) +
                                         " characters)");
  sub->footer(example("  adhpack results --scene deposition --ad-min 1 --ad-max 100\n"
                      "  adhpack results --radius-um 5 --csv > phi_z.csv\n"
                      "  adhpack results --mine\n  adhpack results --by alice\n"
                      "  adhpack results --sweep 3    (the results of sweep 3's jobs)"));
}

}  // namespace adh::client
