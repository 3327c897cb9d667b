// CI-sized deposition physics, docs/physics.md (4)-(5): a narrow box (5 r_p) so the slab is not empty,
// draft fidelity, and the Ad trend of the paper in its weakest, established form.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "../validation/physics_helpers.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

// 1 µm spheres from a dilute column (φ0 = 0.05) without gravity: the paper's regime Fr ≫ 1. A
// dense column (φ0 = 0.3) makes high-Ad beds far denser (φ 0.41 against 0.30 at Ad = 50), and
// gravity over a tall column compacts large spheres, so neither is used here.
json bed_spec(double ad, int seed = 11) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 100}, {"radius_um", 1}}},
          {"deposition", {{"adhesion_number", ad}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.05}}},
          {"model", {{"gravity", false}}},
          {"fidelity", {{"preset", "draft"}}}};
}

// Ad = 50 (sticky) against Ad = 1 (the edge of the RLP regime) over three seeds, two runs at a
// time: every bed settles with a valid analysis, the loosest Ad = 1 bed is denser than the densest
// Ad = 50 bed by more than 0.1 (the two sets do not overlap), the mean difference less twice its
// standard error over the seeds (their scatter) exceeds 0.15, and Z is lower at Ad = 50 for every
// seed. Measured when written (seed 11): φ 0.547 (Z 4.08) at Ad = 1 against 0.300 (Z 2.56) at
// Ad = 50; Δφ 0.247, 0.274, 0.265 for seeds 11-13.
TEST(Deposition, HighAdBedIsLooserThanLowAdBedAndBothSettle) {
  const int seeds[] = {11, 12, 13};
  json sticky[3], rlp[3];
  for (int k = 0; k < 3; ++k) {
    std::thread a([&, k] { sticky[k] = run_spec(bed_spec(50.0, seeds[k])); });
    std::thread b([&, k] { rlp[k] = run_spec(bed_spec(1.0, seeds[k])); });
    a.join();
    b.join();
  }
  double loosest_rlp = 1.0, densest_sticky = 0.0, mean_gap = 0.0, gaps[3];
  for (int k = 0; k < 3; ++k) {
    for (const json* r : {&sticky[k], &rlp[k]}) {
      ASSERT_TRUE((*r)["settled"].get<bool>()) << r->dump();
      ASSERT_TRUE((*r)["analysis_valid"].get<bool>()) << (*r)["analysis_reason"];
      EXPECT_GT((*r)["n_in_slab"].get<int>(), 20);
      EXPECT_GT((*r)["phi"].get<double>(), 0.05);
      EXPECT_LT((*r)["phi"].get<double>(), 0.7405);  // below FCC
      EXPECT_NEAR((*r)["phi_voronoi"].get<double>(), (*r)["phi"].get<double>(), 0.05);  // two estimators agree
    }
    const double hi = rlp[k]["phi"].get<double>(), lo = sticky[k]["phi"].get<double>();
    std::printf("seed %d: phi(Ad=1) = %.4f, phi(Ad=50) = %.4f, delta %.4f; Z %.3f vs %.3f\n", seeds[k], hi, lo, hi - lo,
                rlp[k]["z_mean"].get<double>(), sticky[k]["z_mean"].get<double>());
    loosest_rlp = std::min(loosest_rlp, hi);
    densest_sticky = std::max(densest_sticky, lo);
    gaps[k] = hi - lo;
    mean_gap += gaps[k] / 3.0;
    EXPECT_LT(sticky[k]["z_mean"].get<double>(), rlp[k]["z_mean"].get<double>()) << "seed " << seeds[k];
  }
  double variance = 0.0;
  for (double g : gaps) variance += (g - mean_gap) * (g - mean_gap) / 2.0;  // sample variance, 3 seeds
  const double standard_error = std::sqrt(variance / 3.0);
  std::printf("mean delta %.4f, seed-to-seed sd %.4f, standard error %.4f\n", mean_gap, std::sqrt(variance),
              standard_error);
  EXPECT_GT(loosest_rlp - densest_sticky, 0.1);
  EXPECT_GT(mean_gap - 2.0 * standard_error, 0.15);
}

// Low Ad and lively spheres (e = 0.7-0.8), where most landings rebound: a sphere in flight over a
// bed at rest is coasted (Simulation::coast) to the lid and back instead of stepping the whole bed
// with it, and stepping resumes before it lands, so a run ends settled or at its stepped-time cap,
// never stuck in a coast. When written: Ad 0.2 / e 0.8 had 8-9 flights coasted, Ad 0.3 / e 0.7 had
// 11; whether such a lively 8-sphere bed settles before its cap depends on the round-off path (both
// have, and both have not), so that is reported, not asserted. The settling of whole depositions
// with rebounds is measured in docs/performance.md.
json rebound_spec(double ad, double restitution) {
  return {{"scene", "deposition"},
          {"seed", 1},
          {"particles", {{"count", 8}}},
          {"material", {{"restitution", restitution}}},
          {"deposition", {{"adhesion_number", ad}, {"box_side_radii", 8}, {"insertion", "column"}}},
          {"fidelity", {{"preset", "draft"}}}};
}

TEST(Deposition, ReboundFlightsOverABedAtRestAreCoastedAndSteppingResumes) {
  json runs[2];
  std::thread a([&] { runs[0] = run_spec(rebound_spec(0.2, 0.8)); });
  std::thread b([&] { runs[1] = run_spec(rebound_spec(0.3, 0.7)); });
  a.join();
  b.join();
  int settled = 0;
  for (const json& r : runs) {
    ASSERT_TRUE(r.contains("coasting")) << r.dump();
    const json& c = r["coasting"];
    EXPECT_TRUE(c["enabled"].get<bool>());
    const auto coasted = c["steps"].get<std::uint64_t>(), steps = r["steps"].get<std::uint64_t>();
    const auto flights = c["flights"].get<std::uint64_t>();
    EXPECT_GE(flights, 1u) << r.dump();
    EXPECT_GT(coasted, 0u);
    EXPECT_LT(coasted, steps);
    // A coast takes the step of the moment it starts: the rule's, or a rung of the adaptive ladder.
    const double coasted_s = c["sim_time_s"].get<double>(), k = static_cast<double>(coasted);
    if (r.contains("adaptive_time_step")) {
      EXPECT_GE(coasted_s, k * r["adaptive_time_step"]["finest_s"].get<double>() * (1 - 1e-9));
      EXPECT_LE(coasted_s, k * r["adaptive_time_step"]["coarsest_s"].get<double>() * (1 + 1e-9));
    } else {
      EXPECT_NEAR(coasted_s, k * r["time_step_s"].get<double>(), 1e-9 * r["sim_time_s"].get<double>());
    }
    EXPECT_GT(r["lid_reflections"].get<std::uint64_t>(), 0u);  // the flights went up to the lid
    if (!r["settled"].get<bool>()) {  // then it stepped its whole cap: no coast was left hanging
      EXPECT_NE(r["settled_reason"].get<std::string>().find("simulated-time cap reached"), std::string::npos);
      const double stepped_s = r["sim_time_s"].get<double>() - c["sim_time_s"].get<double>();
      EXPECT_GE(stepped_s, r["sim_time_cap_s"].get<double>() * (1.0 - 1e-9));
    }
    settled += r["settled"].get<bool>() ? 1 : 0;
    std::printf("Ad %.1f: settled %d, %llu steps, %llu coasted in %llu flights, lid reflections %llu\n",
                r["ad"].get<double>(), r["settled"].get<bool>(), static_cast<unsigned long long>(steps),
                static_cast<unsigned long long>(coasted), static_cast<unsigned long long>(flights),
                static_cast<unsigned long long>(r["lid_reflections"].get<std::uint64_t>()));
  }
  std::printf("%d of 2 settled before the cap\n", settled);

  // Switched off, nothing is coasted (a short capped run is enough to show it).
  json off = rebound_spec(0.2, 0.8);
  off["fidelity"]["coast_flights"] = false;
  off["deposition"]["max_sim_time_s"] = 2e-4;
  const json r = run_spec(off);
  EXPECT_FALSE(r["coasting"]["enabled"].get<bool>());
  EXPECT_EQ(r["coasting"]["steps"], 0);
  EXPECT_EQ(r["model"]["fidelity"]["coast_flights"], false);
}

TEST(Deposition, ProgressIsReportedAndCancellationStopsTheRun) {
  const json spec = api::normalize_job_spec(bed_spec(50.0));
  std::atomic<bool> cancel{false};
  int calls = 0;
  double last_fraction = -1, last_time = -1;
  std::uint64_t last_steps = 0;
  bool monotone = true, in_range = true;
  scene::RunControl control;
  control.cancel = &cancel;
  control.on_progress = [&](const scene::Progress& p) {
    ++calls;
    // Each report later than the one before, in steps and in simulated time.
    monotone = monotone && p.steps > last_steps && p.sim_time_s > last_time;
    in_range = in_range && p.fraction >= 0.0 && p.fraction <= 1.0;
    last_steps = p.steps;
    last_time = p.sim_time_s;
    last_fraction = p.fraction;
    if (p.steps > 20000) cancel = true;
  };
  const scene::RunOutcome out = scene::run_job(spec, control);
  EXPECT_EQ(out.status, scene::RunStatus::cancelled);
  EXPECT_GT(calls, 5);
  EXPECT_TRUE(monotone);
  EXPECT_TRUE(in_range);
  EXPECT_GE(last_fraction, 0.0);
  EXPECT_LT(out.result["steps"].get<double>(), 30000);  // stopped within a heartbeat of the request
}

TEST(Deposition, SnapshotHoldsTheFinalPackingAsH5md) {
  json raw = bed_spec(50.0);
  raw["deposition"]["max_sim_time_s"] = 2e-4;  // a capped run: enough to check the file
  const json spec = api::normalize_job_spec(raw);
  const std::string path = (std::filesystem::temp_directory_path() / "adh_deposition_test.h5").string();
  scene::RunControl control;
  control.snapshot_path = path;
  const scene::RunOutcome out = scene::run_job(spec, control);
  ASSERT_EQ(out.status, scene::RunStatus::succeeded) << out.error;
  EXPECT_FALSE(out.result["settled"].get<bool>());  // the cap is reported, not hidden
  const snapshot::Snapshot s = snapshot::read_h5md(path);
  EXPECT_EQ(s.position_m.size(), 100u);
  EXPECT_EQ(s.step, out.result["steps"].get<std::int64_t>());
  EXPECT_DOUBLE_EQ(s.box_side_m, out.result["box_side_m"].get<double>());
  EXPECT_NEAR(s.radius_m.front(), 1e-6, 1e-18);
  EXPECT_EQ(json::parse(s.parameters_json), spec);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace adh::test
