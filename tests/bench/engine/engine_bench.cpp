// Engine throughput: the force evaluation of one contact, and a full step of a dense random bed
// of 1000 and 10000 spheres with all roles on, in particle-steps per second.
// Run: build/tests/bench/engine/adh_bench_engine
#include <benchmark/benchmark.h>

#include <random>

#include "contact/contact_kernel.hpp"
#include "core/units.hpp"
#include "scene/insertion.hpp"
#include "scene/simulation.hpp"

namespace {

using namespace adh;

contact::ContactModel default_model() { return contact::compose(contact::Material{}, contact::ModelFlags{}, 5e-6); }

template <class... Roles>
void BM_ContactEvaluation(benchmark::State& state) {
  const contact::ContactModel model = default_model();
  contact::ContactRecord h;
  contact::PairLoad load;
  const double delta0 = model.sphere.jkr.s.critical_overlap_m;
  contact::PairKinematics k{Vec3(1, 0, 0), delta0, Vec3(-1e-3, 2e-4, 1e-4), Vec3(1e-6, 2e-6, 0), Vec3(0.3, 0.2, 0.1),
                            5e-6, 5e-6};
  double sink = 0;
  for (auto _ : state) {
    contact::ContactEvaluator<Roles...>::evaluate(model.sphere, h, k, 1e-9, load);
    sink += load.force_i.x();
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations());
}
namespace r = contact::roles;
using contact::Off;
BENCHMARK(BM_ContactEvaluation<r::Hertz, Off<r::Damping>, Off<r::Sliding>, Off<r::Twisting>, Off<r::Rolling>>)
    ->Name("contact/hertz");
BENCHMARK(BM_ContactEvaluation<r::Hertz, r::Damping, Off<r::Sliding>, Off<r::Twisting>, Off<r::Rolling>>)
    ->Name("contact/hertz+damping");
BENCHMARK(BM_ContactEvaluation<r::Hertz, r::Damping, r::Sliding, Off<r::Twisting>, Off<r::Rolling>>)
    ->Name("contact/hertz+damping+sliding");
BENCHMARK(BM_ContactEvaluation<r::Hertz, r::Damping, r::Sliding, r::Twisting, Off<r::Rolling>>)
    ->Name("contact/hertz+damping+sliding+twisting");
BENCHMARK(BM_ContactEvaluation<r::Jkr, r::Damping, r::Sliding, r::Twisting, Off<r::Rolling>>)
    ->Name("contact/jkr+damping+sliding+twisting");
BENCHMARK(BM_ContactEvaluation<r::Jkr, r::Damping, r::Sliding, r::Twisting, r::Rolling>)->Name("contact/jkr+all");

// A dense bed: a simple-cubic stack at the JKR zero-load spacing with a little random jitter,
// so every sphere has ~6 live contacts (Z ≈ 6, φ ≈ 0.52) and the state stays finite.
scene::Simulation dense_bed(std::size_t n, int threads = 1) {
  const double r = 5e-6;
  const contact::ContactModel model = default_model();
  const double spacing = 2 * r - 2.0 / 3.0 * kCbrt6 * model.sphere.jkr.s.critical_overlap_m;
  const int side = 10;
  const int layers = static_cast<int>((n + side * side - 1) / (side * side));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> jitter(-1e-5 * r, 1e-5 * r);
  Particles p;
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side && p.size() < n; ++i)
        p.add(Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, r + k * spacing) + Vec3(jitter(rng), jitter(rng), 0),
              Vec3::Zero(), r, 2500);
  scene::SimulationSetup s;
  s.model = model;
  s.time_step_s = 2e-9;
  s.box = Box{side * spacing};
  s.threads = threads;
  return scene::Simulation(s, std::move(p));
}

// Steps `sim` for the benchmark and reports particle-steps/s (range(0) is N) and the live contacts.
void step_and_count(benchmark::State& state, scene::Simulation& sim) {
  for (auto _ : state) sim.step();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * state.range(0), benchmark::Counter::kIsRate);
  state.counters["contacts"] = static_cast<double>(sim.bonded_pairs().size());
}

void BM_FullStep(benchmark::State& state) {
  scene::Simulation sim = dense_bed(static_cast<std::size_t>(state.range(0)));
  step_and_count(state, sim);
}
BENCHMARK(BM_FullStep)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// The same step on a team of threads: the speed-up is the ratio to threads = 1 at equal N.
void BM_FullStepThreads(benchmark::State& state) {
  scene::Simulation sim = dense_bed(static_cast<std::size_t>(state.range(0)), static_cast<int>(state.range(1)));
  step_and_count(state, sim);
}
BENCHMARK(BM_FullStepThreads)->Args({10000, 1})->Args({10000, 2})->Args({100000, 1})->Args({100000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Spheres in free flight: a dilute column (φ0 = 0.05, as a deposition starts) falling at 1 m/s far
// above the floor, so no pair ever touches. Its cost per particle-step against BM_FullStep's bed is
// what a sphere still falling costs.
void BM_FreeFlight(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double r = 5e-6, side = 20 * r;
  const double height = static_cast<double>(n) * 4.0 / 3.0 * kPi * r * r * r / (0.05 * side * side);
  Particles p;
  for (const Vec3& x : scene::insert_column(n, r, {side, 1000 * r, height}, 1)) p.add(x, Vec3(0, 0, -1.0), r, 2500);
  scene::SimulationSetup s;
  s.model = default_model();
  s.time_step_s = 2e-9;
  s.box = Box{side};
  scene::Simulation sim(s, std::move(p));
  step_and_count(state, sim);
}
BENCHMARK(BM_FreeFlight)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// Insertion of a deposition's column (random sequential addition on a hashed grid), O(N).
void BM_InsertColumn(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double r = 5e-6, side = 20 * r;
  const double height = static_cast<double>(n) * 4.0 / 3.0 * kPi * r * r * r / (0.05 * side * side);
  for (auto _ : state) benchmark::DoNotOptimize(scene::insert_column(n, r, {side, 2 * r, height}, 1));
  state.counters["spheres_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * state.range(0), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InsertColumn)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
