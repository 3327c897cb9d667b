#include "predict/gp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace adh::predict {
namespace {

constexpr double kMinNoiseVar = 1e-12;  // keeps K + noise positive definite where s_i = 0

void check(const GpData& d) {
  const auto n = d.y.size();
  if (n == 0) throw std::invalid_argument("a Gaussian process needs at least one observation");
  if (d.x.rows() != n || d.noise_var.size() != n)
    throw std::invalid_argument("a Gaussian process needs one row of coordinates and one noise per observation");
  if (d.x.cols() == 0) throw std::invalid_argument("a Gaussian process needs at least one coordinate");
  if (!d.x.allFinite() || !d.y.allFinite() || !d.noise_var.allFinite() || (d.noise_var.array() < 0).any())
    throw std::invalid_argument("Gaussian-process data must be finite, with non-negative noise");
}

double weighted_mean(const GpData& d) {
  double sw = 0, swy = 0;
  for (Eigen::Index i = 0; i < d.y.size(); ++i) {
    const double w = 1.0 / std::max(d.noise_var[i], kMinNoiseVar);
    sw += w;
    swy += w * d.y[i];
  }
  return swy / sw;
}

Eigen::MatrixXd kernel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const GpHyper& h) {
  const Eigen::RowVectorXd inv_l = h.length_scale.cwiseInverse().transpose();
  const Eigen::MatrixXd as = a.array().rowwise() * inv_l.array(), bs = b.array().rowwise() * inv_l.array();
  const Eigen::VectorXd an = as.rowwise().squaredNorm(), bn = bs.rowwise().squaredNorm();
  Eigen::MatrixXd d2 = (-2.0 * as * bs.transpose()).colwise() + an;
  d2.rowwise() += bn.transpose();
  const double s2 = h.signal_sd * h.signal_sd;
  return (s2 * (-0.5 * d2.array().max(0.0)).exp()).matrix();
}

Eigen::MatrixXd covariance_with_noise(const GpData& d, const GpHyper& h) {
  Eigen::MatrixXd k = kernel(d.x, d.x, h);
  const double tau2 = h.extra_noise_sd * h.extra_noise_sd;
  for (Eigen::Index i = 0; i < k.rows(); ++i) k(i, i) += std::max(d.noise_var[i] + tau2, kMinNoiseVar);
  return k;
}

// The hyperparameters as one vector of logs, clamped to their box on the way back.
struct Box {
  Eigen::VectorXd lo, hi;
};
GpHyper from_logs(const Eigen::VectorXd& v, const Box& box) {
  const Eigen::VectorXd c = v.cwiseMax(box.lo).cwiseMin(box.hi);
  const auto d = c.size() - 2;
  GpHyper h;
  h.length_scale = c.head(d).array().exp();
  h.signal_sd = std::exp(c[d]);
  h.extra_noise_sd = std::exp(c[d + 1]);
  return h;
}
Eigen::VectorXd to_logs(const GpHyper& h) {
  const auto d = h.length_scale.size();
  Eigen::VectorXd v(d + 2);
  v.head(d) = h.length_scale.array().log();
  v[d] = std::log(h.signal_sd);
  v[d + 1] = std::log(std::max(h.extra_noise_sd, 1e-300));
  return v;
}

// Nelder & Mead's simplex search (Lagarias et al. 1998 coefficients) on a small smooth problem:
// a handful of hyperparameters, where a gradient is not worth its code.
template <class F>
Eigen::VectorXd minimise(const F& f, Eigen::VectorXd x0, double step, int max_evaluations) {
  const auto n = x0.size();
  std::vector<Eigen::VectorXd> p(n + 1, x0);
  std::vector<double> fp(n + 1);
  for (Eigen::Index i = 0; i < n; ++i) p[i + 1][i] += step;
  int evaluations = 0;
  for (Eigen::Index i = 0; i <= n; ++i) fp[i] = f(p[i]), ++evaluations;
  std::vector<Eigen::Index> order(n + 1);
  while (evaluations < max_evaluations) {
    for (Eigen::Index i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return fp[a] < fp[b]; });
    const auto best = order[0], worst = order[n], second = order[n - 1];
    if (std::abs(fp[worst] - fp[best]) < 1e-7 * (1.0 + std::abs(fp[best]))) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i) centroid += p[order[i]];
    centroid /= static_cast<double>(n);
    const Eigen::VectorXd reflected = centroid + (centroid - p[worst]);
    const double fr = f(reflected);
    ++evaluations;
    if (fr < fp[best]) {
      const Eigen::VectorXd expanded = centroid + 2.0 * (centroid - p[worst]);
      const double fe = f(expanded);
      ++evaluations;
      if (fe < fr) p[worst] = expanded, fp[worst] = fe;
      else p[worst] = reflected, fp[worst] = fr;
    } else if (fr < fp[second]) {
      p[worst] = reflected, fp[worst] = fr;
    } else {
      const bool outside = fr < fp[worst];
      const Eigen::VectorXd contracted = outside ? Eigen::VectorXd(centroid + 0.5 * (reflected - centroid))
                                                 : Eigen::VectorXd(centroid + 0.5 * (p[worst] - centroid));
      const double fc = f(contracted);
      ++evaluations;
      if (fc < (outside ? fr : fp[worst])) {
        p[worst] = contracted, fp[worst] = fc;
      } else {
        for (Eigen::Index i = 1; i <= n; ++i) {
          p[order[i]] = p[best] + 0.5 * (p[order[i]] - p[best]);
          fp[order[i]] = f(p[order[i]]);
          ++evaluations;
        }
      }
    }
  }
  return p[std::min_element(fp.begin(), fp.end()) - fp.begin()];
}

GpData every_kth(const GpData& d, std::size_t at_most) {
  const auto n = static_cast<std::size_t>(d.y.size());
  if (n <= at_most) return d;
  GpData s{Eigen::MatrixXd(at_most, d.x.cols()), Eigen::VectorXd(at_most), Eigen::VectorXd(at_most)};
  for (std::size_t k = 0; k < at_most; ++k) {
    const auto i = static_cast<Eigen::Index>(k * n / at_most);
    s.x.row(k) = d.x.row(i);
    s.y[k] = d.y[i];
    s.noise_var[k] = d.noise_var[i];
  }
  return s;
}

}  // namespace

double negative_log_marginal_likelihood(const GpData& d, const GpHyper& h) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance_with_noise(d, h));
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd r = d.y.array() - weighted_mean(d);
  const Eigen::VectorXd a = llt.solve(r);
  const double log_det_half = llt.matrixLLT().diagonal().array().log().sum();
  return 0.5 * r.dot(a) + log_det_half + 0.5 * static_cast<double>(r.size()) * std::log(2.0 * std::numbers::pi);
}

GaussianProcess::GaussianProcess(GpData data, GpHyper hyper) : data_(std::move(data)), hyper_(std::move(hyper)) {
  check(data_);
  if (hyper_.length_scale.size() != data_.x.cols() || (hyper_.length_scale.array() <= 0).any() || hyper_.signal_sd <= 0)
    throw std::invalid_argument("Gaussian-process hyperparameters must be positive, one length scale per coordinate");
  mean_ = weighted_mean(data_);
  chol_.compute(covariance_with_noise(data_, hyper_));
  if (chol_.info() != Eigen::Success) throw std::invalid_argument("the Gaussian process's covariance is not positive definite");
  const Eigen::VectorXd r = data_.y.array() - mean_;
  alpha_ = chol_.solve(r);
  log_ml_ = -(0.5 * r.dot(alpha_) + chol_.matrixLLT().diagonal().array().log().sum() +
              0.5 * static_cast<double>(r.size()) * std::log(2.0 * std::numbers::pi));
}

GaussianProcess GaussianProcess::condition(GpData data, const GpHyper& hyper) { return {std::move(data), hyper}; }

GaussianProcess GaussianProcess::fit(GpData data, const GpFitOptions& o) {
  check(data);
  const auto d = data.x.cols();
  const double mean = data.y.mean();
  const double sd_y = std::max(std::sqrt((data.y.array() - mean).square().mean()), 1e-6);
  Box box{Eigen::VectorXd(d + 2), Eigen::VectorXd(d + 2)};
  box.lo.head(d).setConstant(std::log(o.min_length_scale));
  box.hi.head(d).setConstant(std::log(o.max_length_scale));
  box.lo[d] = std::log(1e-3 * sd_y), box.hi[d] = std::log(10 * sd_y);
  box.lo[d + 1] = std::log(1e-4 * sd_y), box.hi[d + 1] = std::log(3 * sd_y);
  const GpData sub = every_kth(data, o.max_fit_points);
  auto objective = [&](const Eigen::VectorXd& v) {
    // Outside the box the objective grows with the distance, so the simplex walks back in.
    const double out = (v - v.cwiseMax(box.lo).cwiseMin(box.hi)).squaredNorm();
    return negative_log_marginal_likelihood(sub, from_logs(v, box)) + 1e3 * out;
  };
  std::vector<GpHyper> starts;
  for (const double fraction : {0.5, 0.15}) {
    GpHyper h;
    h.length_scale.resize(d);
    for (Eigen::Index k = 0; k < d; ++k) {
      const double range = data.x.col(k).maxCoeff() - data.x.col(k).minCoeff();
      h.length_scale[k] = std::clamp(range > 0 ? fraction * range : 1.0, o.min_length_scale, o.max_length_scale);
    }
    h.signal_sd = sd_y;
    h.extra_noise_sd = 0.1 * sd_y;
    starts.push_back(h);
  }
  if (o.start && o.start->length_scale.size() == d) starts.push_back(*o.start);
  GpHyper best;
  double best_value = std::numeric_limits<double>::infinity();
  for (const auto& s : starts) {
    const Eigen::VectorXd v = minimise(objective, to_logs(s).cwiseMax(box.lo).cwiseMin(box.hi), 0.7, o.max_evaluations);
    if (const double value = objective(v); value < best_value) best_value = value, best = from_logs(v, box);
  }
  if (!std::isfinite(best_value)) throw std::invalid_argument("no hyperparameters give a positive-definite covariance");
  return {std::move(data), best};
}

GpPrediction GaussianProcess::predict(const Eigen::VectorXd& x, double noise_var) const {
  const Eigen::MatrixXd k = kernel(data_.x, x.transpose(), hyper_);  // n × 1
  const Eigen::VectorXd v = chol_.matrixL().solve(k.col(0));
  const double prior = hyper_.signal_sd * hyper_.signal_sd;
  const double latent = std::max(prior - v.squaredNorm(), 0.0);
  const double tau2 = hyper_.extra_noise_sd * hyper_.extra_noise_sd;
  return {mean_ + k.col(0).dot(alpha_), std::sqrt(latent), std::sqrt(latent + std::max(noise_var, 0.0) + tau2)};
}

std::vector<GpPrediction> GaussianProcess::leave_one_out() const {
  const auto n = data_.y.size();
  const Eigen::MatrixXd inverse = chol_.solve(Eigen::MatrixXd::Identity(n, n));
  const double tau2 = hyper_.extra_noise_sd * hyper_.extra_noise_sd;
  std::vector<GpPrediction> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double var = 1.0 / inverse(i, i);  // of y_i given the others, its own noise included
    const double own_noise = std::max(data_.noise_var[i] + tau2, kMinNoiseVar);
    out[static_cast<std::size_t>(i)] = {data_.y[i] - alpha_[i] * var, std::sqrt(std::max(var - own_noise, 0.0)), std::sqrt(var)};
  }
  return out;
}

Eigen::MatrixXd GaussianProcess::prior_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const {
  return kernel(a, b, hyper_);
}

Eigen::MatrixXd GaussianProcess::latent_covariance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const {
  const Eigen::MatrixXd ka = kernel(data_.x, a, hyper_), kb = kernel(data_.x, b, hyper_);
  const Eigen::MatrixXd va = chol_.matrixL().solve(ka), vb = chol_.matrixL().solve(kb);
  return kernel(a, b, hyper_) - va.transpose() * vb;
}

}  // namespace adh::predict
