#pragma once
// The statistics of a plotted point: the mean of the runs it stands for and the standard error of
// that mean (sample standard deviation / sqrt(n)), as GET /v1/sweeps/{id} reports a point's
// statistical error. One run has a mean but no standard error (NaN), and says so.
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace adh::client {

struct MeanError {
  std::size_t n = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // NaN for n < 2
};

inline MeanError mean_error(const std::vector<double>& v) {
  MeanError m;
  m.n = v.size();
  if (v.empty()) return m;
  double sum = 0;
  for (double x : v) sum += x;
  m.mean = sum / static_cast<double>(v.size());
  if (v.size() < 2) return m;
  double ss = 0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.standard_error = std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  return m;
}

}  // namespace adh::client
