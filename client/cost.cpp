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

std::string cost_key(const json& spec) {
  json s = spec;
  if (s.is_object()) {
    s.erase("seed");
    s.erase("label");
  }
  return s.dump();
}

}  // namespace adh::client
