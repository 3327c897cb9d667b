// The smooth fit of the reproduction's map (reanalysis.py): reads runs as JSON on stdin and fits φ or Z
// over their coordinates with the project's own Gaussian process (common/predict/gp.hpp, the one
// behind POST /v1/predict), each run's noise floored at the seed scatter the caller measured. Prints
// the fitted hyperparameters (τ: the scatter the coordinates leave unexplained beyond the seeds'),
// the in-sample residual RMS of the posterior mean, the closed-form leave-one-out RMS and the
// leave-one-group-out RMS (each group predicted by the GP conditioned on the others at the same
// hyperparameters, so the group's own runs never shape its prediction's mean), and the likelihood
// ratio of τ against τ = 0 (the seed scatter alone): τ sits on its boundary under τ = 0, so the ratio
// is ½χ²₀ + ½χ²₁ there (5 %: 2.71).
//   {"x": [[..], ..], "y": [..], "seed_sd": s, "groups": ["..", ..]} | adh_map_gp
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "predict/gp.hpp"

namespace {

using nlohmann::json;
using adh::predict::GaussianProcess;
using adh::predict::GpData;

GpData read_data(const json& in) {
  const auto& xs = in.at("x");
  const std::size_t n = xs.size(), d = n ? xs.at(0).size() : 0;
  if (n < 3 || d == 0) throw std::invalid_argument("need at least three runs with one coordinate or more");
  const double seed_sd = in.at("seed_sd").get<double>();
  if (!(seed_sd > 0)) throw std::invalid_argument("seed_sd must be > 0");
  GpData data{Eigen::MatrixXd(n, d), Eigen::VectorXd(n), Eigen::VectorXd::Constant(n, seed_sd * seed_sd)};
  for (std::size_t i = 0; i < n; ++i) {
    if (xs.at(i).size() != d) throw std::invalid_argument("every run needs the same number of coordinates");
    for (std::size_t k = 0; k < d; ++k) data.x(i, k) = xs.at(i).at(k).get<double>();
    data.y(i) = in.at("y").at(i).get<double>();
  }
  return data;
}

GpData subset(const GpData& all, const std::vector<std::size_t>& rows) {
  GpData out{Eigen::MatrixXd(rows.size(), all.x.cols()), Eigen::VectorXd(rows.size()), Eigen::VectorXd(rows.size())};
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out.x.row(r) = all.x.row(rows[r]);
    out.y(r) = all.y(rows[r]);
    out.noise_var(r) = all.noise_var(rows[r]);
  }
  return out;
}

double rms(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

json group_out(const GpData& data, const json& groups, const adh::predict::GpHyper& hyper) {
  std::map<std::string, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < groups.size(); ++i) members[groups.at(i).get<std::string>()].push_back(i);
  std::vector<double> errors;
  std::string worst;
  double worst_rms = 0;
  for (const auto& [name, test] : members) {
    std::vector<std::size_t> train;
    for (std::size_t i = 0; i < static_cast<std::size_t>(data.y.size()); ++i)
      if (groups.at(i).get<std::string>() != name) train.push_back(i);
    if (train.size() < 3) continue;
    const GaussianProcess gp = GaussianProcess::condition(subset(data, train), hyper);
    std::vector<double> e;
    for (std::size_t i : test) e.push_back(data.y(i) - gp.predict(data.x.row(i).transpose(), data.noise_var(i)).mean);
    if (rms(e) > worst_rms) worst_rms = rms(e), worst = name;
    errors.insert(errors.end(), e.begin(), e.end());
  }
  return {{"rms", rms(errors)}, {"worst_group", worst}, {"worst_rms", worst_rms}};
}

// A pattern search on the logarithms of ℓ_d, σ_f and (free_tau) τ from `h`, each step halved when no
// move improves, down to 1e-3: the free fit is polished by it as the τ = 0 one is, so the two
// likelihoods compared are both maxima of the same search.
struct Polished {
  adh::predict::GpHyper hyper;
  double nlml;
};

Polished polish(const GpData& data, adh::predict::GpHyper h, bool free_tau, double tau_start) {
  h.extra_noise_sd = free_tau ? std::max(h.extra_noise_sd, tau_start) : 0.0;
  const Eigen::Index d = h.length_scale.size();
  double best = adh::predict::negative_log_marginal_likelihood(data, h);
  for (double step = 0.5; step > 1e-3;) {
    bool moved = false;
    for (Eigen::Index k = 0; k <= d + (free_tau ? 1 : 0); ++k)
      for (double sign : {1.0, -1.0}) {
        adh::predict::GpHyper t = h;
        double& v = k < d ? t.length_scale(k) : (k == d ? t.signal_sd : t.extra_noise_sd);
        v *= std::exp(sign * step);
        const double f = adh::predict::negative_log_marginal_likelihood(data, t);
        if (f < best) best = f, h = t, moved = true;
      }
    if (!moved) step /= 2;
  }
  return {h, best};
}

}  // namespace

int main() {
  try {
    const json in = json::parse(std::string(std::istreambuf_iterator<char>(std::cin), {}));
    const GpData data = read_data(in);
    const double seed_sd = std::sqrt(data.noise_var(0));
    const adh::predict::GpHyper first = GaussianProcess::fit(data).hyper();
    const Polished free = polish(data, first, true, 0.1 * seed_sd);
    const Polished without_tau = polish(data, first, false, 0.0);
    const GaussianProcess gp = GaussianProcess::condition(data, free.hyper);
    std::vector<double> in_sample, loo, latent;
    const auto held_out = gp.leave_one_out();
    for (Eigen::Index i = 0; i < data.y.size(); ++i) {
      in_sample.push_back(data.y(i) - gp.predict(data.x.row(i).transpose(), data.noise_var(i)).mean);
      const auto& h = held_out[static_cast<std::size_t>(i)];
      loo.push_back(data.y(i) - h.mean);
      // what of the held-out sd is the surface's own uncertainty (not the run's noise): more runs shrink it
      const double noise = data.noise_var(i) + gp.hyper().extra_noise_sd * gp.hyper().extra_noise_sd;
      latent.push_back(std::sqrt(std::max(0.0, h.sd * h.sd - noise)));
    }
    json out = {{"n", data.y.size()},
                {"length_scale", std::vector<double>(gp.hyper().length_scale.data(),
                                                      gp.hyper().length_scale.data() + gp.hyper().length_scale.size())},
                {"signal_sd", gp.hyper().signal_sd},
                {"extra_noise_sd", gp.hyper().extra_noise_sd},
                {"rms", rms(in_sample)},
                {"loo_rms", rms(loo)},
                {"loo_latent_rms", rms(latent)},
                {"likelihood_ratio_tau", std::max(0.0, 2.0 * (without_tau.nlml - free.nlml))}};
    if (in.contains("groups")) out["logo"] = group_out(data, in.at("groups"), gp.hyper());
    std::cout << out.dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adh_map_gp: %s\n", e.what());
    return 1;
  }
}
