// Wall time of the docs/physics.md (5) analysis on random (RSA, phi ~ 0.3) beds of 1e4 and 1e5 spheres,
// whole and by part, so a regression can be traced to the slab, the contacts or voro++.
#include <benchmark/benchmark.h>

#include <map>

#include "analysis/coordination.hpp"
#include "analysis/packing.hpp"
#include "analysis/slab.hpp"
#include "tests/unit/analysis/beds.hpp"

namespace {

using adh::analysis::testing::Bed;

const Bed& bed_of(std::size_t n) {
  static std::map<std::size_t, Bed> cache;  // RSA generation is not what is being timed
  auto it = cache.find(n);
  if (it == cache.end()) {
    const double side_radii = n >= 100000 ? 50.0 : 20.0;
    it = cache.emplace(n, adh::analysis::testing::random_bed(n, side_radii, 0.30, 5e-6, 42)).first;
  }
  return it->second;
}

void BM_AnalysePacking(benchmark::State& state) {
  const Bed& bed = bed_of(static_cast<std::size_t>(state.range(0)));
  adh::analysis::AnalysisOptions options;
  options.directions_per_sphere = static_cast<std::size_t>(state.range(1));
  for (auto _ : state) {
    auto r = adh::analysis::analyse_packing(bed.view(), options);
    if (!r.valid) state.SkipWithError(r.reason.c_str());
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_AnalysePacking)->Args({1000, 256})->Args({10000, 256})->Args({100000, 256})->Args({100000, 64})->Args({100000, 512})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_SlabAndContactsOnly(benchmark::State& state) {
  const Bed& bed = bed_of(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    const double top = adh::analysis::bed_top_m(bed.position_m, 0.95);
    const adh::analysis::Slab slab{5 * bed.radius_m, top - 5 * bed.radius_m};
    benchmark::DoNotOptimize(adh::analysis::slab_volume_fraction(bed.position_m, bed.radius_m, bed.box_side_m, slab));
    benchmark::DoNotOptimize(adh::analysis::count_contacts(bed.position_m.size(), bed.contacts));
  }
}
BENCHMARK(BM_SlabAndContactsOnly)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
