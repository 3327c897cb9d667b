// The live ETA of a deposition (scene::time_left_s): from the share of the dry-run estimate's
// particle-steps done. Judged in particle-steps rather than seconds (wall time on a shared machine
// is noise; at a steady throughput the two are proportional), so the test is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../validation/physics_helpers.hpp"

namespace adh::test {
namespace {
using nlohmann::json;

struct Report {
  double fraction, work_fraction, particle_steps;
};

// An inlet bed of 400 soft 5 um spheres at Ad 10 (draft). At each report the work left that the
// ETA implies, done x (1 - w) / w, is set against the work the run went on to do. Once a tenth of
// the estimated work is done it is within a factor 2 (the estimate's own accuracy on the
// campaign, CostEstimate.FollowsTheCampaignsRunsWithinAFactorTwoAtEveryAd); the deposited
// fraction's extrapolation, done x (1 - f) / f, which the ETA used before, is off by more than
// that at the same reports (each arrival costs more than the one before, as the box fills).
TEST(LiveEta, TheShareOfEstimatedWorkPredictsTheWorkLeftWhereTheDepositedFractionCannot) {
  const json spec = api::normalize_job_spec({{"scene", "deposition"},
                                             {"seed", 3},
                                             {"particles", {{"count", 400}, {"radius_um", 5.0}}},
                                             {"material", {{"youngs_modulus_Pa", 1e8}}},
                                             {"deposition", {{"adhesion_number", 10.0}, {"box_side_radii", 10}}},
                                             {"fidelity", {{"preset", "draft"}}}});
  std::vector<Report> reports;
  scene::RunControl control;
  control.on_progress = [&](const scene::Progress& p) { reports.push_back({p.fraction, p.work_fraction, p.particle_steps}); };
  const scene::RunOutcome out = scene::run_job(spec, control);
  ASSERT_EQ(out.status, scene::RunStatus::succeeded) << out.error;
  ASSERT_GT(reports.size(), 20u);
  const double total = reports.back().particle_steps;
  double worst_work = 1.0, worst_deposited = 1.0;  // max over reports of max(ratio, 1 / ratio)
  int judged = 0;
  for (const auto& r : reports) {
    ASSERT_GE(r.work_fraction, 0.0) << "a deposition reports its share of the estimated work";
    if (r.work_fraction < 0.1 || r.work_fraction >= 0.9 || r.fraction <= 0.0 || r.fraction >= 1.0) continue;
    const double left = total - r.particle_steps;
    if (left <= 0.0) continue;
    auto off_by = [&](double predicted) { return std::max(predicted / left, left / predicted); };
    worst_work = std::max(worst_work, off_by(r.particle_steps * (1.0 - r.work_fraction) / r.work_fraction));
    worst_deposited = std::max(worst_deposited, off_by(r.particle_steps * (1.0 - r.fraction) / r.fraction));
    ++judged;
  }
  std::printf("%d reports judged; the work-share ETA off by at most %.2fx, the deposited-fraction one by %.2fx; "
              "work done %.3g of %.3g estimated\n",
              judged, worst_work, worst_deposited, total, total / reports.back().work_fraction);
  ASSERT_GT(judged, 10);
  EXPECT_LE(worst_work, 2.0);
  EXPECT_GT(worst_deposited, worst_work);
}

}  // namespace
}  // namespace adh::test
