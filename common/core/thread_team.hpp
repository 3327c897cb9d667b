#pragma once
// A fixed team of threads that runs one job per step on every member, the caller being member 0.
// Persistent threads and two barriers per job: starting threads each step would cost more than
// the step of a small system.
#include <atomic>
#include <barrier>
#include <functional>
#include <thread>
#include <vector>

namespace adh {

class ThreadTeam {
 public:
  explicit ThreadTeam(int size) : size_(size < 1 ? 1 : size), start_(size_), done_(size_) {
    for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t] { work(t); });
  }
  ~ThreadTeam() {
    stop_.store(true);
    if (size_ > 1) start_.arrive_and_wait();
    for (auto& w : workers_) w.join();
  }
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const noexcept { return size_; }

  // Runs job(t) for every member t and returns when all have finished.
  void run(const std::function<void(int)>& job) {
    if (size_ == 1) {
      job(0);
      return;
    }
    job_ = &job;
    start_.arrive_and_wait();
    job(0);
    done_.arrive_and_wait();
  }

 private:
  void work(int t) {
    for (;;) {
      start_.arrive_and_wait();
      if (stop_.load()) return;
      (*job_)(t);
      done_.arrive_and_wait();
    }
  }

  int size_;
  std::barrier<> start_;
  std::barrier<> done_;
  std::atomic<bool> stop_{false};
  const std::function<void(int)>* job_ = nullptr;
  std::vector<std::thread> workers_;
};

}  // namespace adh
