// adhpack results [filters]: GET /v1/results (JSON pages, or the server's CSV with --csv).
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct ResultsOptions {
  ResultFilterFlags filter;
  std::optional<double> w, w_min, w_max;
  SubmitterFilter who;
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

Query filters(const ResultsOptions& o, const std::string& submitter) {
  Query q;
  o.filter.add_to(q.add("submitter", submitter));
  q.add("work_of_adhesion_mJ_m2", o.w).add("work_of_adhesion_min", o.w_min).add("work_of_adhesion_max", o.w_max);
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
  const auto [items, more] = ctx.get_pages("/v1/results", filters(o, submitter), o.limit);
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
  add_result_filter_flags(sub, opt->filter);
  sub->add_option("--w", opt->w, "work of adhesion in mJ/m^2 (exact)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-min", opt->w_min, "work of adhesion >= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-max", opt->w_max, "work of adhesion <= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  add_submitter_flags(sub, opt->who, "results of jobs");
  sub->add_option("--limit", opt->limit, "at most this many results")->check(CLI::Range(1, 100000))->capture_default_str();
  sub->add_flag("--wide", opt->wide, "print labels and notes whole (the table cuts them at " + std::to_string(kMaxTextCell) +
                                         " characters)");
  sub->footer(example("  adhpack results --scene deposition --ad-min 1 --ad-max 100\n"
                      "  adhpack results --radius-um 5 --csv > phi_z.csv\n"
                      "  adhpack results --mine\n  adhpack results --by alice"));
}

}  // namespace adh::client
