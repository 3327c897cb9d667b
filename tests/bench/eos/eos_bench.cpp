// Curve evaluation time of the equation of state (issue 4: "one curve of 200 points in well
// under a second"). Run: build-eos/tests/bench/eos/eos_bench
#include <benchmark/benchmark.h>

#include "eos/eos.hpp"

namespace {

using namespace adh::eos;

void BM_Curve200(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(adhesive_curve({}, 200));
}
BENCHMARK(BM_Curve200)->Unit(benchmark::kMillisecond);

// Single φ(Z) at the loose end, the middle and the RCP end (the integrand's scales differ most).
void BM_SinglePhi(benchmark::State& state) {
  const double z = state.range(0) / 10.0;
  for (auto _ : state) benchmark::DoNotOptimize(adhesive_point(z));
}
BENCHMARK(BM_SinglePhi)->Arg(20)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);

void BM_CalibrateBmlp(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(calibrate_b_mlp(0.125));
}
BENCHMARK(BM_CalibrateBmlp)->Unit(benchmark::kMicrosecond);

void BM_FitC3_20Points(benchmark::State& state) {
  std::vector<DataPoint> pts;
  for (int i = 0; i < 20; ++i) {
    const double z = 2.2 + 3.6 * i / 19.0;
    pts.push_back({z, adhesive_point(z, {1.47, 0.7}).phi, 2.0});
  }
  for (auto _ : state) benchmark::DoNotOptimize(fit_c3(pts));
}
BENCHMARK(BM_FitC3_20Points)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
