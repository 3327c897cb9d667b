// The default preset against the fixed step on a soft, strongly damped material (docs/physics.md
// (3.4)): the LAMMPS peer's spheres (5 um, E 1e8 Pa, w 30 mJ/m^2, e 0.3, mu 0.3, Theta_crit 0.01, Ad 96,
// L 20 r_p, inlet) at 300 spheres. Before the dashpot bound, `standard`'s adaptive step ran the
// resting bed at 0.98 m_t / eta_T and the bed collapsed: at 300 spheres it was 8.9 r_p tall with an
// empty slab (no phi at all; at 1000, phi 0.361 and Z 4.62 against 0.175 and 2.21 with the fixed
// step and LAMMPS's 0.19). Now both give the same bed within the preset's stated bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include "../validation/physics_helpers.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

json peer_spec(bool adaptive) {
  json spec = {{"scene", "deposition"},
               {"seed", 9623},
               {"particles", {{"count", 300}, {"radius_um", 5}, {"density_kg_m3", 2500}}},
               {"material",
                {{"youngs_modulus_Pa", 1e8},
                 {"poisson_ratio", 0.3},
                 {"work_of_adhesion_mJ_m2", 30},
                 {"friction_coefficient", 0.3},
                 {"critical_rolling_angle_rad", 0.01},
                 {"restitution", 0.3}}},
               {"deposition", {{"adhesion_number", 96}, {"box_side_radii", 20}, {"insertion", "inlet"}}},
               {"fidelity", {{"preset", "standard"}}}};
  if (!adaptive) spec["fidelity"]["adaptive_time_step"] = false;
  return spec;
}

// Both settle with a valid slab of at least 80 spheres (measured: 114 with the fixed step), and
// phi and Z agree within the default preset's stated bound (phi_fidelity_bound of the result, 0.02)
// and 0.1 in Z (measured: fixed 0.2046 / 2.202, the adaptive step before the bound had no slab).
TEST(DefaultPreset, SoftDampedBedMatchesTheFixedStep) {
  json adaptive, fixed;
  std::thread a([&] { adaptive = run_spec(peer_spec(true)); });
  std::thread b([&] { fixed = run_spec(peer_spec(false)); });
  a.join();
  b.join();
  for (const json* r : {&adaptive, &fixed}) {
    ASSERT_TRUE((*r)["settled"].get<bool>()) << r->dump();
    ASSERT_TRUE((*r)["analysis_valid"].get<bool>()) << (*r)["analysis_reason"];
    EXPECT_GE((*r)["n_in_slab"].get<int>(), 80);
  }
  const double bound = adaptive["phi_fidelity_bound"].get<double>();
  std::printf("phi %.4f (adaptive) vs %.4f (fixed), Z %.3f vs %.3f, stated bound %.3f\n", adaptive["phi"].get<double>(),
              fixed["phi"].get<double>(), adaptive["z_mean"].get<double>(), fixed["z_mean"].get<double>(), bound);
  EXPECT_LE(bound, 0.05);
  EXPECT_NEAR(adaptive["phi"].get<double>(), fixed["phi"].get<double>(), bound);
  EXPECT_NEAR(adaptive["z_mean"].get<double>(), fixed["z_mean"].get<double>(), 0.1);
}

}  // namespace
}  // namespace adh::test
