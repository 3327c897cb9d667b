// Import at scale (issue 37 item 4): N records imported into a fresh ledger through
// Store::import_runs, while another thread submits one job every 20 ms, as a lab member would.
// Prints, per N, the import's wall time, its rate, and the worst and median wait of a submission
// during it. Before the dedup index and the batches: 2k records 0.6 s, 4k 3.1 s, 8k 23.7 s, 100k not
// done in 12 min, and no submission answered meanwhile.
//   adh_bench_import [N ...]      (default 2000 4000 8000 100000)
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <vector>

namespace {
using clock_type = std::chrono::steady_clock;

std::vector<adh::store::ImportedRun> records(long n) {
  std::vector<adh::store::ImportedRun> out(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    auto& r = out[static_cast<std::size_t>(i)];
    r.job.spec = {{"scene", "collision"}, {"seed", i}, {"collision", {{"velocity_m_s", 0.5}}}};
    r.job.spec_hash = "bench-" + std::to_string(i);
    r.job.seed = i;
    r.job.code_version = "bench";
    r.job.scene = "collision";
    r.job.submitter = "alice";
    r.result = {{"scene", "collision"}, {"restitution", 0.5}, {"stuck", false}};
    r.created_at = r.finished_at = 1.7e9 + static_cast<double>(i);
    r.origin = {{"host", "bench"}};
  }
  return out;
}

void run(long n) {
  const auto dir = std::filesystem::temp_directory_path() / ("adh-bench-import-" + std::to_string(n));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "snapshots");
  {
    adh::store::Store store(dir / "adhpack.sqlite");
    const auto runs = records(n);
    std::atomic<bool> importing{true};
    std::vector<double> waits_ms;
    std::thread submitter([&] {
      for (int k = 0; importing; ++k) {
        adh::store::NewJob j;
        j.spec = {{"scene", "collision"}, {"seed", 1000000 + k}};
        j.spec_hash = "live-" + std::to_string(k);
        j.seed = k;
        j.code_version = "bench";
        j.scene = "collision";
        const auto t0 = clock_type::now();
        (void)store.submit({j}, false);
        waits_ms.push_back(std::chrono::duration<double, std::milli>(clock_type::now() - t0).count());
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    const auto t0 = clock_type::now();
    const auto outcomes = store.import_runs(runs, dir / "snapshots");
    const double s = std::chrono::duration<double>(clock_type::now() - t0).count();
    importing = false;
    submitter.join();
    std::sort(waits_ms.begin(), waits_ms.end());
    const double worst = waits_ms.empty() ? 0 : waits_ms.back(), median = waits_ms.empty() ? 0 : waits_ms[waits_ms.size() / 2];
    std::printf("%8ld records  %8.2f s  %9.0f records/s  %4zu submissions during it: median %7.1f ms, worst %7.1f ms\n", n, s,
                static_cast<double>(outcomes.size()) / s, waits_ms.size(), median, worst);
  }
  std::filesystem::remove_all(dir);
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::strtol(argv[i], nullptr, 10));
  if (sizes.empty()) sizes = {2000, 4000, 8000, 100000};
  for (long n : sizes) run(n);
}
