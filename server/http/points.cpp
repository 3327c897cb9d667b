#include "server/http/points.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

namespace adh::http {
namespace {
using nlohmann::json;

// A missing radius or w sorts first, as a sweep's points do.
using Key = std::tuple<std::optional<double>, std::optional<double>, double>;  // r_p, w, Ad

struct Point {
  std::vector<double> phi, z;
  std::optional<double> phi_bound, z_bound;
  std::vector<std::int64_t> ids;
  int unsettled = 0;
};

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

struct Stats {
  double mean = 0;
  std::optional<double> sem;  // over two or more replicas
};
Stats mean_and_sem(const std::vector<double>& xs) {
  const double n = static_cast<double>(xs.size());
  double sum = 0, ss = 0;
  for (double x : xs) sum += x;
  const double mean = sum / n;
  for (double x : xs) ss += (x - mean) * (x - mean);
  return {mean, xs.size() >= 2 ? std::optional<double>(std::sqrt(ss / (n - 1) / n)) : std::nullopt};
}
// The error bar the plots draw: the standard error and the bound in quadrature, whichever exist
// (zero when neither does: one replica without a bound claims no error).
double error_bar(const Stats& s, const std::optional<double>& bound) {
  return std::hypot(s.sem.value_or(0.0), bound.value_or(0.0));
}

// The largest bound among the replicas that carry one: the plots' rule since they were first
// drawn (a replica whose knobs were set by hand has none and adds none).
void widen(std::optional<double>& bound, const json& summary, const char* field) {
  if (summary.contains(field) && summary[field].is_number()) bound = std::max(bound.value_or(0.0), summary[field].get<double>());
}

}  // namespace

json points_json(const std::vector<store::ResultRow>& rows, bool truncated) {
  std::map<Key, Point> points;
  int left_out = 0;
  for (const auto& r : rows) {
    const auto& ix = r.index;
    if (!ix.ad || !ix.phi || !ix.z_mean) {
      ++left_out;
      continue;
    }
    Point& p = points[{ix.radius_um, ix.work_of_adhesion_mJ_m2, *ix.ad}];
    p.phi.push_back(*ix.phi);
    p.z.push_back(*ix.z_mean);
    p.ids.push_back(r.job_id);
    widen(p.phi_bound, r.summary, "phi_fidelity_bound");
    widen(p.z_bound, r.summary, "z_fidelity_bound");
    if (r.summary.contains("settled") && r.summary["settled"] == false) ++p.unsettled;
  }
  json c = json::object();
  for (const char* k : {"radius_um", "work_of_adhesion_mJ_m2", "ad", "replicas", "unsettled", "phi", "phi_statistical_error",
                        "phi_fidelity_bound", "phi_error", "z_mean", "z_statistical_error", "z_fidelity_bound", "z_error",
                        "job_ids"})
    c[k] = json::array();
  for (const auto& [key, p] : points) {
    const auto& [radius, w, ad] = key;
    const Stats phi = mean_and_sem(p.phi), z = mean_and_sem(p.z);
    c["radius_um"].push_back(opt(radius));
    c["work_of_adhesion_mJ_m2"].push_back(opt(w));
    c["ad"].push_back(ad);
    c["replicas"].push_back(p.ids.size());
    c["unsettled"].push_back(p.unsettled);
    c["phi"].push_back(phi.mean);
    c["phi_statistical_error"].push_back(opt(phi.sem));
    c["phi_fidelity_bound"].push_back(opt(p.phi_bound));
    c["phi_error"].push_back(error_bar(phi, p.phi_bound));
    c["z_mean"].push_back(z.mean);
    c["z_statistical_error"].push_back(opt(z.sem));
    c["z_fidelity_bound"].push_back(opt(p.z_bound));
    c["z_error"].push_back(error_bar(z, p.z_bound));
    c["job_ids"].push_back(p.ids);
  }
  return {{"count", points.size()}, {"runs", rows.size() - left_out}, {"left_out", left_out}, {"truncated", truncated},
          {"points", c}};
}

}  // namespace adh::http
