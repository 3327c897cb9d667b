#pragma once
// Waiting for jobs: polls GET /v1/jobs/ID until each is terminal. On a terminal stderr it draws
// one live progress bar per running job (fraction deposited, ETA, simulated time; client/bars.hpp),
// redrawn in place under a line of how many are done and which are queued; otherwise it prints
// plain progress lines. Ctrl-C stops the waiting, never the job.
#include "client/bars.hpp"
#include "client/context.hpp"

#include <chrono>
#include <cstdint>
#include <vector>

namespace adh::client {

inline constexpr std::chrono::milliseconds kPollInterval{250};
inline constexpr std::chrono::milliseconds kPlainProgressEvery{1000};  // at most one line per job per second
inline constexpr std::chrono::milliseconds kQueuedHeartbeat{10000};    // a queued job: position and a line every 10 s
inline constexpr std::size_t kMaxBars = 16;  // running jobs drawn as bars at once; the others are counted

struct WaitResult {
  std::vector<nlohmann::json> jobs;  // last seen job documents, in the order asked
  bool interrupted = false;
  bool timed_out = false;
  bool all_succeeded() const;
};

// timeout_s <= 0: wait for ever (until Ctrl-C).
WaitResult wait_for_jobs(const Context& ctx, const std::vector<std::int64_t>& ids, double timeout_s, bool quiet);

bool is_terminal(const std::string& state);
// When a job is expected to end: "ETA 3m07s" for a running job (its live ETA), "starts in 5m00s,
// done in 12m30s" for a queued one (the daemon's forecast); empty when the daemon gives neither.
std::string expected_text(const nlohmann::json& job);
// Exit code for a finished wait: 0, 3 (some failed/cancelled), 130 (interrupted), 1 (timeout).
int wait_exit_code(const WaitResult& w);
// Summary table of jobs (ID STATE SCENE AD PHI Z_MEAN SETTLED ERROR).
void print_job_summaries(const std::vector<nlohmann::json>& jobs, Format f);

}  // namespace adh::client
