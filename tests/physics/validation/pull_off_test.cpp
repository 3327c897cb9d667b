// Quasi-static pull-off through the full engine, docs/physics.md (2.1)-(2.3).
#include <gtest/gtest.h>

#include <cmath>

#include "physics_helpers.hpp"

namespace adh::test {
namespace {

TEST(PullOff, ForceIsOnePointFivePiWRAndBreakIsAtMinusDeltaC) {
  for (double radius_um : {1.0, 5.0, 50.0}) {
    for (double w_mJ : {5.0, 30.0}) {
      SCOPED_TRACE(testing::Message() << "r = " << radius_um << " um, w = " << w_mJ << " mJ/m2");
      const nlohmann::json res = run_spec({{"scene", "pull_off"},
                                           {"particles", {{"radius_um", radius_um}}},
                                           {"material", {{"work_of_adhesion_mJ_m2", w_mJ}}},
                                           {"model", {{"gravity", false}}}});
      const double R = radius_um * 1e-6 / 2;
      EXPECT_NEAR(res["pull_off_force_N"].get<double>() / (1.5 * M_PI * w_mJ * 1e-3 * R), 1.0, 0.01);
      EXPECT_NEAR(res["separation_overlap_m"].get<double>() / -res["critical_overlap_m"].get<double>(), 1.0, 0.02);
    }
  }
}

TEST(PullOff, RefusedWithoutAdhesion) {
  EXPECT_THROW(api::normalize_job_spec({{"scene", "pull_off"}, {"material", {{"work_of_adhesion_mJ_m2", 0}}}}),
               api::SpecError);
}

}  // namespace
}  // namespace adh::test
