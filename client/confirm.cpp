#include "client/confirm.hpp"

#include "client/cost.hpp"
#include "client/output.hpp"

#include <unistd.h>

#include <iostream>
#include <map>

namespace adh::client {
using nlohmann::json;

namespace {
void ask_or_refuse(const Cost& c, double threshold_s, bool spec_from_stdin) {
  const bool interactive = !spec_from_stdin && ::isatty(0) == 1 && stderr_is_tty();
  switch (decide(c, threshold_s, false, interactive, std::cin, std::cerr)) {
    case Decision::submit: return;
    case Decision::declined: throw CliError(kExitError, "not submitted: answered no; nothing was queued");
    case Decision::refused:
      throw CliError(kExitUsage,
                     "not submitted: " + std::string(c.jobs <= 1 ? "this job is " : "this sweep: ") + cost_text(c) +
                         ", above the " + human_duration(threshold_s) + " that a submission without --yes may take",
                     {"add --yes to submit it anyway (without a terminal there is no one to ask)",
                      std::string(c.jobs <= 1 ? "--dry-run shows the whole estimate; " : "") +
                          "--confirm-above SECONDS moves the threshold"});
  }
}
}  // namespace

void confirm_sweep_cost(const Context& ctx, const json& request, double threshold_s, bool yes, bool from_stdin) {
  if (yes) return;
  const HttpResponse r = ctx.raw("POST", "/v1/sweeps?dry_run=true", request.dump());
  if (r.status == 501) {
    note("note: this daemon gives no estimates (POST /v1/sweeps?dry_run=true: 501); submitting without the cost check");
    return;
  }
  if (r.status != 200) return;  // the submission itself reports why (a bad request, the token)
  const json d = parse_reply(r, "POST /v1/sweeps?dry_run=true");
  const json est = d.value("estimate", json::object());
  Cost c;
  c.jobs = d.value("jobs", std::size_t{0});
  c.wall_s = est.value("wall_time_s", 0.0);
  c.max_wall_s = est.value("max_wall_time_s", c.wall_s);
  c.longest_s = est.value("longest_job_wall_time_s", 0.0);
  ask_or_refuse(c, threshold_s, from_stdin);
}

void confirm_cost(const Context& ctx, const std::vector<json>& specs, double threshold_s, bool yes, bool spec_from_stdin) {
  if (yes || specs.empty()) return;
  std::map<std::string, std::size_t> copies;  // replicas of a point cost the same: one dry run each point
  std::map<std::string, const json*> first;
  for (const auto& s : specs) {
    const std::string k = cost_key(s);
    ++copies[k];
    first.emplace(k, &s);
  }
  Cost c;
  c.jobs = specs.size();
  if (copies.size() > 10) note("estimating the cost of " + std::to_string(copies.size()) + " points (a dry run each)...");
  for (const auto& [key, n] : copies) {
    const HttpResponse r = ctx.raw("POST", "/v1/jobs?dry_run=true", first[key]->dump());
    if (r.status == 501) {
      note("note: this daemon gives no estimates (POST /v1/jobs?dry_run=true: 501); submitting without the cost check");
      return;
    }
    if (r.status != 200) return;  // the submission itself reports why (a bad spec, the token)
    const json est = parse_reply(r, "POST /v1/jobs?dry_run=true").value("estimate", json::object());
    const double wall = est.value("wall_time_s", 0.0);
    c.wall_s += wall * static_cast<double>(n);
    c.max_wall_s += est.value("max_wall_time_s", wall) * static_cast<double>(n);
    c.longest_s = std::max(c.longest_s, wall);
  }
  ask_or_refuse(c, threshold_s, spec_from_stdin);
}

}  // namespace adh::client
