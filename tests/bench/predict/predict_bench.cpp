// The material map on the lab's own campaign (docs/data/reproduction), docs/predict.md:
//   1. per map group with enough runs: leave-one-out coverage of the 68 % and 95 % intervals and the
//      LOO RMS of phi and Z beside the measured seed scatter;
//   2. the map's held-out error against the number of runs, `suggest`-driven against a regular
//      grid on the same budget, from the same start (the stored runs are the pool both draw from);
//   3. predict latency and refit cost at 10^3 and 10^4 runs (synthetic runs on the map's surface).
// Prints figures; never run by ctest.  predict_bench [DATA_DIR]
#include "predict/material_map.hpp"
#include "tests/support/reproduction_runs.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>

using namespace adh;
using predict::MapRun;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::map<std::string, std::vector<MapRun>> by_group(const std::vector<MapRun>& runs) {
  std::map<std::string, std::vector<MapRun>> g;
  for (const auto& r : runs) g[r.group].push_back(r);
  return g;
}

void coverage(const std::map<std::string, std::vector<MapRun>>& groups) {
  std::printf("\n== leave-one-out by map group (groups of >= %zu runs) ==\n", predict::kMinRunsToFit);
  for (const auto& [name, runs] : groups) {
    if (runs.size() < predict::kMinRunsToFit) continue;
    const auto s = predict::seed_scatter(runs);
    if (s.degrees_of_freedom < predict::kMinScatterDegrees) {
      std::printf("%s: %zu runs, %d replicate dof: scatter not measurable, skipped\n", name.c_str(), runs.size(), s.degrees_of_freedom);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto m = predict::fit_group(name, runs, s, "this group");
    const double fit_s = seconds_since(t0);
    int in68p = 0, in95p = 0, in68z = 0, in95z = 0;
    double ssp = 0, ssz = 0;
    for (const auto& l : predict::leave_one_out(m)) {
      const double dp = l.run->phi - l.phi.mean, dz = l.run->z - l.z.mean;
      ssp += dp * dp, ssz += dz * dz;
      in68p += std::abs(dp) <= l.phi.sd, in95p += std::abs(dp) <= 1.96 * l.phi.sd;
      in68z += std::abs(dz) <= l.z.sd, in95z += std::abs(dz) <= 1.96 * l.z.sd;
    }
    const double n = static_cast<double>(runs.size());
    std::printf("%s\n  runs %zu, replicate sets %d (dof %d), fit %.2f s\n"
                "  phi: LOO RMS %.4f, seed scatter %.4f, tau %.4f, l(log Ad) %.2f, l(log a0/R) %.2f, covered 68 %% %.0f %%, 95 %% %.0f %%\n"
                "  Z:   LOO RMS %.3f,  seed scatter %.3f,  tau %.3f,  l(log Ad) %.2f, l(log a0/R) %.2f, covered 68 %% %.0f %%, 95 %% %.0f %%\n",
                name.c_str(), runs.size(), s.replicate_sets, s.degrees_of_freedom, fit_s, std::sqrt(ssp / n), std::sqrt(s.phi_var),
                m.phi->hyper().extra_noise_sd, m.phi->hyper().length_scale[0], m.phi->hyper().length_scale[1], 100 * in68p / n,
                100 * in95p / n, std::sqrt(ssz / n), std::sqrt(s.z_var), m.z->hyper().extra_noise_sd, m.z->hyper().length_scale[0],
                m.z->hyper().length_scale[1], 100 * in68z / n, 100 * in95z / n);
  }
}

// RMS error in phi of a map fitted to `chosen` over the pool's other runs.
double held_out_rms(const std::vector<MapRun>& pool, const std::set<std::size_t>& chosen, const predict::SeedScatter& s) {
  std::vector<MapRun> train;
  for (auto i : chosen) train.push_back(pool[i]);
  const auto m = predict::fit_group("", train, s, "");
  double ss = 0;
  int n = 0;
  for (std::size_t i = 0; i < pool.size(); ++i) {
    if (chosen.count(i)) continue;
    const double d = pool[i].phi - predict::predict_at(m, pool[i].at, 0).phi.mean;
    ss += d * d, ++n;
  }
  return n ? std::sqrt(ss / n) : 0.0;
}

std::size_t nearest_unchosen(const std::vector<MapRun>& pool, const std::set<std::size_t>& chosen, const predict::MapPoint& at) {
  std::size_t best = pool.size();
  double best_d = 1e300;
  for (std::size_t i = 0; i < pool.size(); ++i) {
    if (chosen.count(i)) continue;
    const double d = std::hypot(pool[i].at.log10_ad - at.log10_ad, pool[i].at.log10_a0_over_r - at.log10_a0_over_r);
    if (d < best_d) best_d = d, best = i;
  }
  return best;
}

void learning_curve(const std::vector<MapRun>& pool, const std::string& name) {
  std::printf("\n== held-out phi RMS against runs used: suggest against a regular grid (%s, pool %zu) ==\n", name.c_str(), pool.size());
  const auto s = predict::seed_scatter(pool);
  predict::MapPoint lo = pool[0].at, hi = pool[0].at;
  for (const auto& r : pool) {
    lo.log10_ad = std::min(lo.log10_ad, r.at.log10_ad), hi.log10_ad = std::max(hi.log10_ad, r.at.log10_ad);
    lo.log10_a0_over_r = std::min(lo.log10_a0_over_r, r.at.log10_a0_over_r), hi.log10_a0_over_r = std::max(hi.log10_a0_over_r, r.at.log10_a0_over_r);
  }
  // The same start: the pool's four corners' nearest runs.
  std::set<std::size_t> start;
  for (double a : {lo.log10_ad, hi.log10_ad})
    for (double b : {lo.log10_a0_over_r, hi.log10_a0_over_r}) start.insert(nearest_unchosen(pool, start, {a, b}));
  std::printf("runs   suggest   grid\n");
  for (std::size_t budget : {8, 12, 16, 24, 32}) {
    if (budget >= pool.size()) break;
    std::set<std::size_t> active = start, grid = start;
    while (active.size() < budget) {
      std::vector<MapRun> train;
      for (auto i : active) train.push_back(pool[i]);
      const auto m = predict::fit_group("", train, s, "");
      const auto next = predict::suggest(m, predict::lattice_over(lo, hi), 1);
      active.insert(nearest_unchosen(pool, active, next[0].at));
    }
    const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(budget))));
    for (int i = 0; i < k && grid.size() < budget; ++i)
      for (int j = 0; j < k && grid.size() < budget; ++j)
        grid.insert(nearest_unchosen(pool, grid, {lo.log10_ad + (hi.log10_ad - lo.log10_ad) * (i + 0.5) / k,
                                                  lo.log10_a0_over_r + (hi.log10_a0_over_r - lo.log10_a0_over_r) * (j + 0.5) / k}));
    std::printf("%4zu   %.4f    %.4f\n", budget, held_out_rms(pool, active, s), held_out_rms(pool, grid, s));
  }
}

void latency(const predict::GroupModel& base) {
  std::printf("\n== refit and predict cost on synthetic runs drawn from the fitted phi and Z surfaces ==\n");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ua(base.lo.log10_ad, base.hi.log10_ad), ub(base.lo.log10_a0_over_r, base.hi.log10_a0_over_r);
  std::normal_distribution<double> noise(0, 1);
  for (std::size_t n : {1000, 10000}) {
    std::vector<MapRun> runs(n);
    for (std::size_t i = 0; i < n; ++i) {
      runs[i].at = {ua(rng), ub(rng)};
      const auto p = predict::predict_at(base, runs[i].at, 0);
      runs[i].phi = p.phi.mean + std::sqrt(base.scatter.phi_var) * noise(rng);
      runs[i].z = p.z.mean + std::sqrt(base.scatter.z_var) * noise(rng);
      runs[i].job_id = static_cast<std::int64_t>(i);
      runs[i].replicate_key = std::to_string(i / 2);
    }
    auto t0 = std::chrono::steady_clock::now();
    const auto m = predict::fit_group("", runs, base.scatter, "");
    const double fit_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    constexpr int kPredicts = 200;
    double sink = 0;
    for (int k = 0; k < kPredicts; ++k) sink += predict::predict_at(m, {ua(rng), ub(rng)}).phi.mean;
    std::printf("%6zu runs: refit %.2f s, predict %.2f ms each (%g)\n", n, fit_s, 1e3 * seconds_since(t0) / kPredicts, sink / kPredicts);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : ADH_REPRODUCTION_DIR;
  const auto data = test::read_reproduction_runs(dir);
  std::printf("%zu runs on the map from %s; excluded:\n", data.runs.size(), dir.string().c_str());
  for (const auto& [why, n] : data.excluded) std::printf("  %4d  %s\n", n, why.c_str());
  const auto groups = by_group(data.runs);
  coverage(groups);
  const std::vector<MapRun>* largest = nullptr;
  for (const auto& [name, runs] : groups)
    if (!largest || runs.size() > largest->size()) largest = &runs;
  if (largest && largest->size() >= 16) {
    learning_curve(*largest, largest->front().group);
    latency(predict::fit_group("", *largest, predict::seed_scatter(*largest), ""));
  }
}
