// The particle store's contract with the contact model: one radius and one density per run.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/particles.hpp"

using adh::Particles;
using adh::Vec3;

TEST(Particles, MassAndInertiaOfASphere) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 5e-6, 2500);
  const double m = 2500 * 4.0 / 3.0 * M_PI * std::pow(5e-6, 3);
  EXPECT_NEAR(p.mass_kg[0] / m, 1.0, 1e-12);
  EXPECT_NEAR(p.inertia_kg_m2[0] / (0.4 * m * 25e-12), 1.0, 1e-12);
}

// The engine derives its pair coefficients at one radius: a second size (or density) is refused
// rather than simulated with the first one's contact law, and the store is left as it was.
TEST(Particles, ASecondRadiusOrDensityIsRefused) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 5e-6, 2500);
  p.add(Vec3(1e-5, 0, 0), Vec3::Zero(), 5e-6, 2500);
  EXPECT_THROW(p.add(Vec3(2e-5, 0, 0), Vec3::Zero(), 5.0001e-6, 2500), std::invalid_argument);
  EXPECT_THROW(p.add(Vec3(2e-5, 0, 0), Vec3::Zero(), 5e-6, 2600), std::invalid_argument);
  EXPECT_EQ(p.size(), 2u);
  EXPECT_EQ(p.radius_m.size(), 2u);
}
