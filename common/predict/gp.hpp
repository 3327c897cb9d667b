#pragma once
// Gaussian-process regression of one output (φ or Z) over a few dimensionless coordinates,
// docs/predict.md. Rasmussen & Williams, "Gaussian Processes for Machine Learning" (2006), ch. 2
// and 5, is the reference for every formula here:
//   prior      f ~ GP(m, k),  k(x, x') = σ_f² exp(-½ Σ_d (x_d - x'_d)² / ℓ_d²)   (squared exponential, ARD)
//   noise      y_i = f(x_i) + ε_i,  ε_i ~ N(0, s_i² + τ²)
// where s_i² is the seed scatter the caller measured (a floor the fit never goes below) and τ² the
// part of the residual the coordinates do not explain, fitted with ℓ and σ_f by maximising the log
// marginal likelihood (R&W (2.30)). The constant mean m is the noise-weighted mean of y.
// The linear algebra is Eigen's Cholesky (LLT); nothing here knows what the coordinates mean.
#include <Eigen/Dense>

#include <cstddef>
#include <optional>
#include <vector>

namespace adh::predict {

struct GpData {
  Eigen::MatrixXd x;          // n runs × d coordinates
  Eigen::VectorXd y;          // n observations
  Eigen::VectorXd noise_var;  // n: each observation's measured variance (the seed scatter squared)
};

struct GpHyper {
  Eigen::VectorXd length_scale;  // ℓ_d, in the coordinates' own units
  double signal_sd = 1;          // σ_f
  double extra_noise_sd = 0;     // τ
};

struct GpFitOptions {
  // Hyperparameters are fitted on at most this many runs (an even spread of them, by index);
  // the final model conditions on all of them. Each likelihood costs a Cholesky of this size.
  std::size_t max_fit_points = 250;
  int max_evaluations = 400;                // per start of the simplex search
  double min_length_scale = 0.05, max_length_scale = 20;  // in coordinate units (decades for log10)
  std::optional<GpHyper> start;             // a previous fit's hyperparameters: one more start
};

struct GpPrediction {
  double mean = 0;
  double latent_sd = 0;  // of f(x): how well the surface is known there
  double sd = 0;         // of a new run at x: latent, seed scatter and τ together
};

class GaussianProcess {
 public:
  // Conditions on `data` with hyperparameters fitted by marginal likelihood. Throws
  // std::invalid_argument on empty or mismatched data.
  static GaussianProcess fit(GpData data, const GpFitOptions& options = {});
  // Conditions on `data` with the given hyperparameters (no search).
  static GaussianProcess condition(GpData data, const GpHyper& hyper);

  // `noise_var` is the seed scatter squared at x (what a new run there would scatter by).
  GpPrediction predict(const Eigen::VectorXd& x, double noise_var) const;
  // Leave-one-out mean and sd of each run from all the others, in closed form at these
  // hyperparameters (R&W (5.12)): the sd includes that run's own noise.
  std::vector<GpPrediction> leave_one_out() const;
  // Posterior covariance of f between points (rows of `a`, `b`): for choosing the next runs.
  Eigen::MatrixXd latent_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const;
  Eigen::MatrixXd prior_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const;

  const GpHyper& hyper() const { return hyper_; }
  double prior_mean() const { return mean_; }
  double log_marginal_likelihood() const { return log_ml_; }
  std::size_t size() const { return static_cast<std::size_t>(data_.y.size()); }
  const GpData& data() const { return data_; }

 private:
  GaussianProcess(GpData data, GpHyper hyper);
  GpData data_;
  GpHyper hyper_;
  double mean_ = 0;
  double log_ml_ = 0;
  Eigen::LLT<Eigen::MatrixXd> chol_;  // of K + diag(s² + τ²)
  Eigen::VectorXd alpha_;             // (K + noise)^-1 (y - m)
};

// -log marginal likelihood of `data` at `hyper` (+inf where the covariance is not positive definite).
double negative_log_marginal_likelihood(const GpData& data, const GpHyper& hyper);

}  // namespace adh::predict
