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

// Spheres a thread needs before the team pays for its two barriers a step [project, this VM: a
// 1000-sphere paper-scale deposition took 51 s on one thread and over 7 min on two, the barriers'
// wake-ups costing more than the step's work; the full-bed step was 1.1-2.0x on two threads at 1e4
// spheres and 2.0x at 1e5, docs/performance.md "Threads"].
inline constexpr double kSpheresPerAutoThread = 20000.0;

// `auto`'s count for a job of `spheres` spheres: the free cores, but one thread for every
// kSpheresPerAutoThread spheres at most (one for the two-sphere scenes and a paper-scale bed).
inline int threads_worth_using(int free_threads, double spheres) {
  const double by_size = std::isfinite(spheres) ? std::floor(std::max(0.0, spheres) / kSpheresPerAutoThread) : 1.0;
  return std::clamp(static_cast<int>(std::min<double>(free_threads, by_size)), 1, std::max(1, free_threads));
}

}  // namespace adh
