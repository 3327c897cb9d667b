// The selection of stored results that `adhpack results` and `adhpack plot ad` share
// (commands.hpp, ResultSelection): one set of flags, one query, one --sweep filter.
#include "client/commands/commands.hpp"

#include <algorithm>
#include <limits>

namespace adh::client {
using nlohmann::json;

bool ResultSelection::any() const {
  const auto& f = filter;
  return f.ad_min || f.ad_max || f.radius_um || !f.fidelity.empty() || !f.scene.empty() || !f.label.empty() || w || w_min ||
         w_max || who.mine || !who.by.empty() || sweep;
}

void add_result_selection_flags(CLI::App* sub, ResultSelection& s, bool with_scene) {
  add_result_filter_flags(sub, s.filter, with_scene);
  sub->add_option("--w", s.w, "work of adhesion in mJ/m^2 (exact)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-min", s.w_min, "work of adhesion >= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  sub->add_option("--w-max", s.w_max, "work of adhesion <= (mJ/m^2)")->check(CLI::NonNegativeNumber);
  add_submitter_flags(sub, s.who, "results of jobs");
  sub->add_option("--sweep", s.sweep, "only results of this sweep's jobs (its id: adhpack sweep prints it)")
      ->check(CLI::PositiveNumber);
}

Query result_query(const ResultSelection& s, const Context& ctx) {
  Query q;
  s.filter.add_to(q.add("submitter", submitter_of(s.who, ctx)));
  q.add("work_of_adhesion_mJ_m2", s.w).add("work_of_adhesion_min", s.w_min).add("work_of_adhesion_max", s.w_max);
  return q;
}

std::vector<std::int64_t> sweep_job_ids(const ResultSelection& s, const Context& ctx) {
  std::vector<std::int64_t> ids;
  if (!s.sweep) return ids;
  const json sweep = ctx.get("/v1/sweeps/" + std::to_string(*s.sweep));
  for (const auto& j : sweep.at("jobs")) ids.push_back(j.at("id").get<std::int64_t>());
  std::sort(ids.begin(), ids.end());
  return ids;
}

Context::Pages select_results(const ResultSelection& s, const Context& ctx, int limit) {
  const Query q = result_query(s, ctx);
  if (!s.sweep) return ctx.get_pages("/v1/results", q, limit);
  // GET /v1/results has no sweep filter: every page the other filters leave, the sweep's jobs kept.
  const auto ids = sweep_job_ids(s, ctx);
  Context::Pages all = ctx.get_pages("/v1/results", q, std::numeric_limits<int>::max());
  Context::Pages kept;
  for (auto& r : all.items) {
    if (!std::binary_search(ids.begin(), ids.end(), r.value("job_id", std::int64_t{0}))) continue;
    if (static_cast<int>(kept.items.size()) == limit) {
      kept.more = true;
      break;
    }
    kept.items.push_back(std::move(r));
  }
  return kept;
}

}  // namespace adh::client
