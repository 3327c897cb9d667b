#pragma once
// When the queued jobs are expected to start and finish: the workers take the queue in order,
// each job the next worker to come free, and a job takes the wall time of its dry-run estimate
// (scene::estimate_cost). A worker now running a job comes free after that job's remaining time:
// its live ETA, else its estimate less the wall time it has run. A plain list schedule of the
// estimates, so it is as good as they are (docs/fidelity.md, "Cost estimate").
#include <cstddef>
#include <optional>
#include <vector>

namespace adh::jobs {

struct Expected {
  double start_in_s = 0;   // seconds from now until a worker takes the job
  double finish_in_s = 0;  // start_in_s + the job's estimated wall time
};

// `workers`: jobs that run at once (at least 1 is assumed). `running_remaining_s`: the remaining
// wall time of each running job (negative values count as 0: a job past its estimate is taken to
// end now). `queued_wall_s`: the estimated wall time of each queued job, in the order the workers
// take them. Returns one Expected per queued job, in that order.
std::vector<Expected> forecast_queue(int workers, const std::vector<double>& running_remaining_s,
                                     const std::vector<double>& queued_wall_s);

// The remaining wall time of a running job: its live ETA when the engine reports one, else its
// estimate less the wall time it has run so far, never below 0.
double remaining_wall_s(std::optional<double> eta_s, double estimate_wall_s, double elapsed_wall_s);

}  // namespace adh::jobs
