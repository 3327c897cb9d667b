#include "client/cost.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <istream>
#include <optional>
#include <ostream>

namespace adh::client {
using nlohmann::json;

std::string human_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "an unknown time";
  char buf[64];
  const long long t = std::llround(s);
  if (s < 59.5) std::snprintf(buf, sizeof buf, "%lld s", t);
  else if (t < 3600) std::snprintf(buf, sizeof buf, "%lld min %02lld s", t / 60, t % 60);
  else if (t < 2 * 86400) std::snprintf(buf, sizeof buf, "%lld h %02lld min", t / 3600, (t % 3600) / 60);
  else std::snprintf(buf, sizeof buf, "%.1f days", s / 86400.0);
  return buf;
}

std::string cost_text(const Cost& c) {
  std::string at_most = c.max_wall_s > c.wall_s ? " (at most " + human_duration(c.max_wall_s) + ")" : "";
  if (c.jobs <= 1) return "expected to take " + human_duration(c.wall_s) + " of wall time" + at_most;
  if (!at_most.empty()) at_most = "; at most " + human_duration(c.max_wall_s);
  return std::to_string(c.jobs) + " jobs, expected to take " + human_duration(c.wall_s) + " of run time in all (the longest " +
         human_duration(c.longest_s) + at_most + ")";
}

Decision decide(const Cost& c, double threshold_s, bool yes, bool interactive, std::istream& in, std::ostream& out) {
  if (yes || !(c.wall_s > threshold_s)) return Decision::submit;
  if (!interactive) return Decision::refused;
  out << (c.jobs <= 1 ? "This job is " : "This sweep: ") << cost_text(c) << ", above the " << human_duration(threshold_s)
      << " that asks first.\nSubmit it? [y/N] " << std::flush;
  std::string answer;
  if (!std::getline(in, answer)) {
    out << '\n';
    return Decision::declined;
  }
  std::string a;
  for (char ch : answer)
    if (!std::isspace(static_cast<unsigned char>(ch))) a += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return a == "y" || a == "yes" ? Decision::submit : Decision::declined;
}

std::vector<json> sweep_job_specs(const json& request) {
  const json& base = request.at("base");
  const json axes = request.value("axes", json::object());
  auto axis = [&](const char* name) {
    std::vector<std::optional<double>> out;
    if (!axes.contains(name)) return std::vector<std::optional<double>>{std::nullopt};
    for (const auto& v : axes.at(name)) out.emplace_back(v.get<double>());
    return out;
  };
  const auto ads = axis("adhesion_number"), radii = axis("radius_um");
  const int replicas = axes.value("replicas", 1);
  if (replicas < 1 || ads.size() * radii.size() * static_cast<std::size_t>(replicas) > kMaxSweepJobs) return {};
  const std::int64_t base_seed = base.value("seed", std::int64_t{1});
  std::vector<json> specs;
  for (const auto& ad : ads)
    for (const auto& radius : radii)
      for (int k = 0; k < replicas; ++k) {
        json spec = base;
        if (ad) {
          spec["deposition"]["adhesion_number"] = *ad;
          spec["deposition"].erase("velocity_m_s");
        }
        if (radius) spec["particles"]["radius_um"] = *radius;
        spec["seed"] = base_seed + k;
        specs.push_back(std::move(spec));
      }
  return specs;
}

std::string cost_key(const json& spec) {
  json s = spec;
  if (s.is_object()) {
    s.erase("seed");
    s.erase("label");
  }
  return s.dump();
}

}  // namespace adh::client
