// Gaussian-process regression (common/predict/gp.hpp) against what it must reproduce exactly or
// within stated tolerances.
#include "predict/gp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace adh::predict;

namespace {

// y = sin(2 x0) + 0.5 x1 on [0, 3] x [0, 1], with noise of sd 0.05 and its variance known.
GpData noisy_surface(int n, unsigned seed, double sd = 0.05) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u0(0, 3), u1(0, 1);
  std::normal_distribution<double> e(0, sd);
  GpData d{Eigen::MatrixXd(n, 2), Eigen::VectorXd(n), Eigen::VectorXd::Constant(n, sd * sd)};
  for (int i = 0; i < n; ++i) {
    d.x(i, 0) = u0(rng), d.x(i, 1) = u1(rng);
    d.y[i] = std::sin(2 * d.x(i, 0)) + 0.5 * d.x(i, 1) + e(rng);
  }
  return d;
}

}  // namespace

TEST(GaussianProcess, RecoversASmoothSurfaceWithinItsStatedUncertainty) {
  const auto gp = GaussianProcess::fit(noisy_surface(120, 1));
  int inside = 0, total = 0;
  double worst = 0;
  for (double a = 0.2; a <= 2.8; a += 0.2)
    for (double b = 0.1; b <= 0.9; b += 0.2) {
      const auto p = gp.predict(Eigen::Vector2d(a, b), 0.0);
      const double truth = std::sin(2 * a) + 0.5 * b, err = std::abs(p.mean - truth);
      worst = std::max(worst, err);
      inside += err <= 1.96 * p.latent_sd + 1e-12;
      ++total;
    }
  // The latent 95 % band holds the true surface at (nearly) every lattice point, and 120 runs of
  // noise 0.05 pin it to better than 0.05 everywhere inside the data.
  EXPECT_GE(inside, 0.9 * total) << inside << " of " << total;
  EXPECT_LT(worst, 0.05);
}

TEST(GaussianProcess, FittedHyperparametersBeatTheirStartsOnMarginalLikelihood) {
  const auto d = noisy_surface(60, 2);
  const auto gp = GaussianProcess::fit(d);
  GpHyper start;
  start.length_scale = Eigen::Vector2d(1.5, 0.5);  // the fit's own first start: half each range
  start.signal_sd = 0.7;
  start.extra_noise_sd = 0.07;
  EXPECT_LE(negative_log_marginal_likelihood(d, gp.hyper()), negative_log_marginal_likelihood(d, start));
  EXPECT_NEAR(-negative_log_marginal_likelihood(d, gp.hyper()), gp.log_marginal_likelihood(), 1e-9);
  // The surface varies on x0 at a scale near 1/2 (sin 2x), on x1 barely: the fit says so.
  EXPECT_LT(gp.hyper().length_scale[0], gp.hyper().length_scale[1]);
  EXPECT_GT(gp.hyper().length_scale[0], 0.2);
  EXPECT_LT(gp.hyper().length_scale[0], 2.0);
}

TEST(GaussianProcess, ClosedFormLeaveOneOutEqualsConditioningWithoutThePoint) {
  GpHyper h;
  h.length_scale = Eigen::Vector2d(0.6, 1.2);
  h.signal_sd = 0.8;
  h.extra_noise_sd = 0.02;
  for (int i : {0, 7, 24}) {
    auto d = noisy_surface(25, 3);
    // The held-out value set to the others' mean, so both fits have one prior mean (the closed
    // form keeps the mean of all 25 points) and the two must agree to rounding.
    d.y[i] = (d.y.sum() - d.y[i]) / 24.0;
    const auto loo = GaussianProcess::condition(d, h).leave_one_out();
    GpData rest{Eigen::MatrixXd(24, 2), Eigen::VectorXd(24), Eigen::VectorXd(24)};
    for (int j = 0, k = 0; j < 25; ++j)
      if (j != i) rest.x.row(k) = d.x.row(j), rest.y[k] = d.y[j], rest.noise_var[k] = d.noise_var[j], ++k;
    const auto p = GaussianProcess::condition(rest, h).predict(d.x.row(i).transpose(), d.noise_var[i]);
    EXPECT_NEAR(loo[i].mean, p.mean, 1e-9) << i;
    EXPECT_NEAR(loo[i].sd, p.sd, 1e-9 * p.sd) << i;
    EXPECT_NEAR(loo[i].latent_sd, p.latent_sd, 1e-7) << i;
  }
}

TEST(GaussianProcess, RefusesDataItCannotFit) {
  GpData empty{Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), Eigen::VectorXd(0)};
  EXPECT_THROW(GaussianProcess::fit(empty), std::invalid_argument);
  auto d = noisy_surface(5, 4);
  d.y[2] = std::nan("");
  EXPECT_THROW(GaussianProcess::fit(d), std::invalid_argument);
  d = noisy_surface(5, 4);
  d.noise_var[1] = -1;
  EXPECT_THROW(GaussianProcess::fit(d), std::invalid_argument);
  GpHyper bad;
  bad.length_scale = Eigen::Vector2d(1, -1);
  EXPECT_THROW(GaussianProcess::condition(noisy_surface(5, 4), bad), std::invalid_argument);
}

TEST(GaussianProcess, UncertaintyGrowsAwayFromTheDataToThePrior) {
  const auto gp = GaussianProcess::fit(noisy_surface(60, 5));
  const auto inside = gp.predict(Eigen::Vector2d(1.5, 0.5), 0.0), far = gp.predict(Eigen::Vector2d(40, 30), 0.0);
  EXPECT_LT(inside.latent_sd, 0.5 * far.latent_sd);
  EXPECT_NEAR(far.latent_sd, gp.hyper().signal_sd, 1e-6);
  EXPECT_NEAR(far.mean, gp.prior_mean(), 1e-6);
}
