#pragma once
// `threads: "auto"` (adhpackd run's default, and each job of the daemon's local workers): the
// cores a job may use beside the work already on the machine, docs/performance.md "Threads".
#include <algorithm>
#include <cmath>

namespace adh {

// The cores left free by `cores_busy_elsewhere` (other processes' load: the load average for a
// one-shot run; 0 in the daemon, whose own workers are the machine's load), rounded to the nearest
// core, shared evenly by `workers` jobs that may run at once (1 for a one-shot run). At least one
// thread, at most every core. A run is bit-identical per thread count, and the result records it.
inline int auto_threads(int hardware_cores, int workers, double cores_busy_elsewhere) {
  const int cores = std::max(1, hardware_cores);
  const double busy = std::isfinite(cores_busy_elsewhere) ? std::max(0.0, cores_busy_elsewhere) : 0.0;
  const int free_cores = static_cast<int>(std::lround(std::max(0.0, cores - busy)));
  return std::clamp(free_cores / std::max(1, workers), 1, cores);
}

}  // namespace adh
