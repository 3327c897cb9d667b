#pragma once
// What a submission is expected to cost, and whether to ask before queueing it: `adhpack submit`
// and `adhpack sweep` ask (on a terminal) or refuse (without one) a submission whose dry-run
// estimate is above kConfirmAboveS, unless --yes. Pure functions of their inputs (JSON and
// streams); client/confirm.cpp asks the daemon for the estimates.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace adh::client {

// Above this much expected wall time (summed over a sweep's jobs) a submission asks first (an
// hour, issue 36). The examples and the quickstart's demo are expected to take seconds, a
// 1000-sphere deposition under the reference preset 17 minutes: a spec above an hour is worth a
// second look (a count or a preset mistyped) before it holds a worker of the lab's daemon.
inline constexpr double kConfirmAboveS = 3600.0;

// A time as people say it: "45 s", "12 min 30 s", "2 h 05 min", "3.2 days".
std::string human_duration(double s);

// The expected cost of one submission: its jobs' dry-run estimates added up.
struct Cost {
  std::size_t jobs = 0;
  double wall_s = 0;      // expected wall time, all jobs together
  double max_wall_s = 0;  // at the simulated-time cap and finest step, all jobs together
  double longest_s = 0;   // the longest job's expected wall time
};
// "expected to take 2 h 05 min of wall time (at most 6 h 10 min)"; for several jobs
// "12 jobs, expected to take 3 h 10 min of run time in all (the longest 20 min; at most 9 h 00 min)".
std::string cost_text(const Cost& c);

enum class Decision { submit, declined, refused };
// The rule: at most `threshold_s` (or --yes) submits without a question. Above it, with
// `interactive` (stdin and stderr are a terminal) the question goes to `out` and the answer is read
// from `in` (y or yes submits; anything else, or nothing, declines); without, it is refused.
Decision decide(const Cost& c, double threshold_s, bool yes, bool interactive, std::istream& in, std::ostream& out);

// A spec with its seed and label taken out: replicas of one point cost the same, so a sweep's
// points are estimated once each.
std::string cost_key(const nlohmann::json& spec);

}  // namespace adh::client
