#include "server/jobs/forecast.hpp"

#include "server/config/limits.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

namespace adh::jobs {

std::vector<Expected> forecast_queue(int workers, const std::vector<double>& running_remaining_s,
                                     const std::vector<double>& queued_wall_s) {
  // The time each worker comes free, soonest on top. More running jobs than workers (a Slurm
  // limit lowered under running jobs) each still hold their slot until they end.
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  // Every duration within [0, horizon] (a NaN or an absurd estimate at the horizon), and no time
  // past it: a forecast saturates instead of overflowing.
  auto bounded = [](double t) { return std::isfinite(t) ? std::clamp(t, 0.0, server::limits::kForecastHorizon_s) : server::limits::kForecastHorizon_s; };
  for (double r : running_remaining_s) free_at.push(bounded(r));
  for (int k = static_cast<int>(free_at.size()); k < std::max(1, workers); ++k) free_at.push(0.0);
  std::vector<Expected> out;
  out.reserve(queued_wall_s.size());
  for (double wall : queued_wall_s) {
    const double start = free_at.top();
    free_at.pop();
    const double finish = bounded(start + bounded(wall));
    free_at.push(finish);
    out.push_back({start, finish});
  }
  return out;
}

double remaining_wall_s(std::optional<double> eta_s, double estimate_wall_s, double elapsed_wall_s) {
  if (eta_s) return std::max(0.0, *eta_s);
  return std::max(0.0, estimate_wall_s - elapsed_wall_s);
}

}  // namespace adh::jobs
