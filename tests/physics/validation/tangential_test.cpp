// Sliding, twisting and rolling each hold below and yield at their limit, docs/physics.md (2.5)-(2.7),
// and the sliding spring turns with a contact that rotates as a whole (2.8).
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "driven_pair.hpp"

namespace adh::test {
namespace {

TEST(Tangential, SlidingHoldsThenYieldsAtMuTimesFnePlusTwoFc) {
  DrivenPair pair(only(true, false, false));
  scene::Simulation sim = pair.make();
  const auto& c = pair.model.sphere;
  const double a = c.jkr.s.zero_load_radius_m;  // zero load: A = 1
  const double k_t = c.sliding.stiffness(a);
  const double limit = 0.3 * 2.0 * c.limit_pull_off_N;  // F_ne = 0 at zero load
  const double v = limit / k_t / (1000 * pair.dt_s);     // yields after ~1000 steps
  sim.particles().velocity_m_s[1] = Vec3(0, v, 0);
  double max_force = 0;
  for (int s = 1; s <= 3000; ++s) {
    sim.step();
    const double f = std::abs(sim.particles().force_N[1].y());
    if (s < 900) { EXPECT_NEAR(f / (k_t * v * s * pair.dt_s), 1.0, 1e-3) << "step " << s; }  // elastic, no slip
    max_force = std::max(max_force, f);
  }
  EXPECT_NEAR(max_force / limit, 1.0, 0.01);
  EXPECT_NEAR(std::abs(sim.particles().force_N[1].y()) / limit, 1.0, 0.01);  // still sliding at the limit
}

TEST(Tangential, TwistingHoldsThenYieldsAtThreePiAOverSixteen) {
  DrivenPair pair(only(true, true, false));
  scene::Simulation sim = pair.make();
  const auto& c = pair.model.sphere;
  const double a = c.jkr.s.zero_load_radius_m;
  const double k_q = 0.5 * c.sliding.stiffness(a) * a * a;
  const double limit = 3 * M_PI * a * (0.3 * 2.0 * c.limit_pull_off_N) / 16;
  const double omega = limit / k_q / (1000 * pair.dt_s);
  sim.particles().spin_rad_s[1] = Vec3(omega, 0, 0);  // about n
  double max_moment = 0;
  for (int s = 1; s <= 3000; ++s) {
    sim.step();
    const double m = std::abs(sim.particles().torque_Nm[1].x());
    if (s < 900) { EXPECT_NEAR(m / (k_q * omega * s * pair.dt_s), 1.0, 1e-3) << "step " << s; }
    max_moment = std::max(max_moment, m);
    EXPECT_LT(std::abs(sim.particles().force_N[1].y()), 1e-12 * limit / a);  // no sliding force
  }
  EXPECT_NEAR(max_moment / limit, 1.0, 0.01);
}

TEST(Tangential, RollingHoldsThenYieldsAtFourFcThetaR) {
  DrivenPair pair(only(true, false, true));
  scene::Simulation sim = pair.make();
  const auto& c = pair.model.sphere;
  const double R = DrivenPair::kRadius / 2;
  const double k_r = 4 * c.limit_pull_off_N;  // (a/a0)^1.5 = 1 at zero load
  const double limit = k_r * 0.01 * R;
  const double omega = 0.01 * R / (2 * R) / (1000 * pair.dt_s);  // |v_L| = 2 R ω
  sim.particles().spin_rad_s[0] = Vec3(0, 0, omega);  // counter-rotation: pure rolling, no slip
  sim.particles().spin_rad_s[1] = Vec3(0, 0, -omega);
  double max_moment = 0;
  for (int s = 1; s <= 3000; ++s) {
    sim.step();
    const double m = std::abs(sim.particles().torque_Nm[1].z());
    if (s < 900) { EXPECT_NEAR(m / (k_r * 2 * R * omega * s * pair.dt_s), 1.0, 1e-3) << "step " << s; }
    max_moment = std::max(max_moment, m);
  }
  EXPECT_NEAR(max_moment / limit, 1.0, 0.01);
}

TEST(Tangential, SlidingSpringRotatesWithARigidlyTurningContact) {
  DrivenPair pair(only(true, false, false));
  scene::Simulation sim = pair.make();
  const auto& c = pair.model.sphere;
  const double k_t = c.sliding.stiffness(c.jkr.s.zero_load_radius_m);
  const double limit = 0.3 * 2.0 * c.limit_pull_off_N;
  // Load the spring to half its limit along +y, then stop.
  const double v = 0.5 * limit / k_t / (500 * pair.dt_s);
  sim.particles().velocity_m_s[1] = Vec3(0, v, 0);
  sim.run(500);
  const Vec3 f0 = sim.particles().force_N[1];
  // Turn the pair rigidly by π/2 about z around its midpoint, spin Ω; each step's velocity is
  // the chord to the exact rotated position, so the centre distance (and the overlap) is kept.
  const int turn_steps = 20000;
  const double dphi = M_PI / 2 / turn_steps;
  const Vec3 omega(0, 0, dphi / pair.dt_s);
  const Vec3 x0 = sim.particles().position_m[0], x1 = sim.particles().position_m[1];
  const Vec3 centre = 0.5 * (x0 + x1);
  for (int s = 1; s <= turn_steps; ++s) {
    const Eigen::AngleAxisd turn(s * dphi, Vec3::UnitZ());
    auto& p = sim.particles();
    p.velocity_m_s[0] = (centre + turn * (x0 - centre) - p.position_m[0]) / pair.dt_s;
    p.velocity_m_s[1] = (centre + turn * (x1 - centre) - p.position_m[1]) / pair.dt_s;
    p.spin_rad_s[0] = p.spin_rad_s[1] = omega;
    sim.step();
  }
  const auto& p = sim.particles();
  const Vec3 n = (p.position_m[0] - p.position_m[1]).normalized();
  const Vec3 ft = p.force_N[1] - p.force_N[1].dot(n) * n;
  EXPECT_NEAR(ft.norm() / std::abs(f0.y()), 1.0, 1e-3);  // spring length kept
  // The +y axis turned into -x: the spring went round with the contact.
  const Vec3 expected(-std::copysign(1.0, f0.y()), 0, 0);
  EXPECT_NEAR(ft.normalized().dot(expected), 1.0, 1e-4);
}

}  // namespace
}  // namespace adh::test
