#pragma once
// Counters the daemon exports on /metrics (Prometheus text format 0.0.4).
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace adh::jobs {

class Metrics {
 public:
  static constexpr std::array<double, 9> kDurationBuckets{0.1, 1, 10, 60, 300, 1800, 3600, 21600, 86400};

  void observe_job(const std::string& state, double seconds, double particle_steps, double rate) {
    std::lock_guard lk(mu_);
    for (std::size_t i = 0; i < kDurationBuckets.size(); ++i)
      if (seconds <= kDurationBuckets[i]) ++bucket_[i];
    ++count_;
    sum_ += seconds;
    particle_steps_total_ += particle_steps;
    if (rate > 0) last_rate_ = rate;
    if (state == "succeeded") ++finished_ok_;
    else if (state == "failed") ++finished_failed_;
    else ++finished_cancelled_;
  }
  void count_request(int status) {
    if (status < 400) ++http_ok_;
    else if (status < 500) ++http_4xx_;
    else ++http_5xx_;
  }

  // Connections closed at accept: over the per-client limit, over the total limit; accept errors.
  void count_refused_per_client() { ++refused_per_client_; }
  void count_refused_total() { ++refused_total_; }
  void count_accept_error() { ++accept_errors_; }

  // Appends the job-duration histogram and particle-step figures.
  void render(std::string& out) const;

 private:
  mutable std::mutex mu_;
  std::array<std::uint64_t, kDurationBuckets.size()> bucket_{};
  std::uint64_t count_ = 0;
  double sum_ = 0;
  double particle_steps_total_ = 0;
  double last_rate_ = 0;
  std::uint64_t finished_ok_ = 0, finished_failed_ = 0, finished_cancelled_ = 0;
  std::atomic<std::uint64_t> http_ok_{0}, http_4xx_{0}, http_5xx_{0};
  std::atomic<std::uint64_t> refused_per_client_{0}, refused_total_{0}, accept_errors_{0};
};

}  // namespace adh::jobs
