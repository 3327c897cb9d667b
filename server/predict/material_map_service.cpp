#include "server/predict/material_map_service.hpp"

#include "api/job_spec.hpp"
#include "scene/regime.hpp"
#include "scene/scene_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace adh::server {
namespace {
using nlohmann::json;
using predict::GroupModel;

constexpr int kReadPage = 5000;  // results read per query while catching up

std::string fidelity_of(const std::string& group) { return group.substr(0, group.find(';')); }

std::string f3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", x);
  return buf;
}

// A reason without its figures, to count candidates by.
std::string reason_kind(const std::string& why) {
  if (why.rfind("Tabor parameter", 0) == 0) return "Tabor parameter below 1 (outside the JKR regime)";
  if (why.rfind("gravity", 0) == 0) return "gravity effect above 3 %";
  return why.substr(0, why.find(':'));
}

json coordinates_json(const predict::SpecCoordinates& c) {
  return {{"ad", c.ad},
          {"ad_nominal", c.ad_nominal},
          {"log10_ad", c.at.log10_ad},
          {"a0_over_R", c.a0_over_r},
          {"log10_a0_over_R", c.at.log10_a0_over_r},
          {"tabor_parameter", c.tabor},
          {"gravity_effect", c.gravity_effect}};
}

json hyper_json(const predict::GaussianProcess& gp) {
  return {{"length_scale_log10_ad", gp.hyper().length_scale[0]},
          {"length_scale_log10_a0_over_R", gp.hyper().length_scale[1]},
          {"signal_sd", gp.hyper().signal_sd},
          {"unexplained_sd", gp.hyper().extra_noise_sd},
          {"prior_mean", gp.prior_mean()}};
}

json map_json(const GroupModel& m, std::uint64_t generation) {
  return {{"group", m.group},
          {"runs", m.runs.size()},
          {"pooled", m.pooled},
          {"results_generation", generation},
          {"seed_scatter",
           {{"phi_sd", std::sqrt(m.scatter.phi_var)},
            {"z_mean_sd", std::sqrt(m.scatter.z_var)},
            {"degrees_of_freedom", m.scatter.degrees_of_freedom},
            {"replicate_sets", m.scatter.replicate_sets},
            {"basis", m.scatter_basis}}},
          {"range", {{"log10_ad", {m.lo.log10_ad, m.hi.log10_ad}}, {"log10_a0_over_R", {m.lo.log10_a0_over_r, m.hi.log10_a0_over_r}}}},
          {"hyperparameters", {{"phi", hyper_json(*m.phi)}, {"z_mean", hyper_json(*m.z)}}}};
}

MapRefusal not_on_map(const std::string& why) {
  return {422, "not-on-the-map", "Not on the material map", "the map cannot place this spec: " + why, {}};
}

// Where the map stands on a spec before any surface: a refusal when it has no coordinates.
std::variant<predict::SpecCoordinates, MapRefusal> coordinates_of(const json& spec) {
  try {
    auto c = predict::spec_coordinates(spec);
    if (c.ad <= 0 || c.a0_over_r <= 0) return not_on_map(c.outside.empty() ? "it has no adhesion number" : c.outside.front());
    return c;
  } catch (const std::exception& e) {
    return not_on_map(e.what());
  }
}

}  // namespace

std::uint64_t MaterialMapService::refresh(store::Store& store) {
  const std::uint64_t generation = store.results_generation();
  store::ResultFilter f;
  f.scene = "deposition";
  f.with_spec = true;
  f.limit = kReadPage;
  for (;;) {
    f.after_seq = after_seq_;
    const auto rows = store.results(f);
    for (const auto& r : rows) {
      std::string why;
      if (auto run = predict::map_run(r.job_id, r.spec, r.summary, &why)) runs_[run->group].push_back(std::move(*run));
      else ++excluded_[why];
      after_seq_ = std::max(after_seq_, r.stored_seq);
    }
    if (rows.size() < static_cast<std::size_t>(kReadPage)) break;
  }
  return generation;
}

json MaterialMapService::groups_json() const {
  json out = json::array();
  for (const auto& [name, runs] : runs_) out.push_back({{"group", name}, {"runs", runs.size()}});
  return out;
}

std::variant<std::shared_ptr<const GroupModel>, MapRefusal> MaterialMapService::model_for(const std::string& group,
                                                                                           std::uint64_t generation) {
  const auto it = runs_.find(group);
  const std::size_t have = it == runs_.end() ? 0 : it->second.size();
  if (have < predict::kMinRunsToFit) {
    json extra = {{"group", group}, {"runs", have}, {"needed", predict::kMinRunsToFit}, {"groups", groups_json()},
                  {"excluded", excluded_}};
    return MapRefusal{409, "too-few-results", "Too few results to predict from",
                      "the map group holds " + std::to_string(have) + " settled, valid runs and needs " +
                          std::to_string(predict::kMinRunsToFit) + " (group: " + group + ")",
                      extra};
  }
  Fitted& fit = fitted_[group];
  // Results are only appended: a group's run count says whether its fit is current.
  if (fit.model && fit.model->runs.size() == have) return fit.model;
  predict::SeedScatter scatter = predict::seed_scatter(it->second);
  std::string basis = "this group's replicates";
  if (scatter.degrees_of_freedom < predict::kMinScatterDegrees) {
    std::vector<predict::MapRun> same_fidelity;
    for (const auto& [name, runs] : runs_)
      if (fidelity_of(name) == fidelity_of(group)) same_fidelity.insert(same_fidelity.end(), runs.begin(), runs.end());
    scatter = predict::seed_scatter(same_fidelity);
    basis = "pooled over every group at fidelity " + fidelity_of(group) + " (this group has too few replicates)";
  }
  if (scatter.degrees_of_freedom < predict::kMinScatterDegrees)
    return MapRefusal{409, "seed-scatter-unmeasured", "Seed scatter not measured",
                      "the stored runs at fidelity " + fidelity_of(group) + " have " + std::to_string(scatter.degrees_of_freedom) +
                          " replicate degrees of freedom and the map needs " + std::to_string(predict::kMinScatterDegrees) +
                          " to know how far a run scatters: run a few points with axes.replicas 2 or more",
                      {{"group", group}, {"degrees_of_freedom", scatter.degrees_of_freedom}, {"needed", predict::kMinScatterDegrees}}};
  fit.model = std::make_shared<const GroupModel>(predict::fit_group(group, it->second, scatter, basis, fit.model.get()));
  fit.generation = generation;
  return fit.model;
}

MapAnswer MaterialMapService::predict(store::Store& store, const json& spec) {
  auto c = coordinates_of(spec);
  if (auto* r = std::get_if<MapRefusal>(&c)) return *r;
  const auto& at = std::get<predict::SpecCoordinates>(c);
  std::lock_guard lk(mu_);
  const std::uint64_t generation = refresh(store);
  auto m = model_for(at.group, generation);
  if (auto* r = std::get_if<MapRefusal>(&m)) return *r;
  const GroupModel& model = *std::get<std::shared_ptr<const GroupModel>>(m);
  const auto p = predict::predict_at(model, at.at, kNearestRuns);
  std::vector<std::string> outside = at.outside;
  outside.insert(outside.end(), p.outside.begin(), p.outside.end());
  json nearest = json::array();
  for (const auto& [run, distance] : p.nearest)
    nearest.push_back({{"job_id", run->job_id},
                       {"ad", std::pow(10.0, run->at.log10_ad)},
                       {"a0_over_R", std::pow(10.0, run->at.log10_a0_over_r)},
                       {"phi", run->phi},
                       {"z_mean", run->z},
                       {"distance_length_scales", distance}});
  const std::string summary = "expected phi " + f3(p.phi.mean) + " +- " + f3(p.phi.sd) + ", Z " + f3(p.z.mean) + " +- " +
                              f3(p.z.sd) + " (68 %; from " + std::to_string(model.runs.size()) + " stored runs" +
                              (outside.empty() ? ")" : "; outside the map: " + outside.front() + ")");
  return json{{"phi", predict::output_json(p.phi)},
              {"z_mean", predict::output_json(p.z)},
              {"inside_map", outside.empty()},
              {"outside_reasons", outside},
              {"coordinates", coordinates_json(at)},
              {"map", map_json(model, generation)},
              {"nearest", nearest},
              {"summary", summary}};
}

json MaterialMapService::brief(store::Store& store, const json& spec) {
  try {
    const auto a = predict(store, spec);
    if (const auto* r = std::get_if<MapRefusal>(&a)) return {{"available", false}, {"reason", r->detail}};
    const json& p = std::get<json>(a);
    return {{"available", true},
            {"phi", {{"mean", p["phi"]["mean"]}, {"sd", p["phi"]["sd"]}}},
            {"z_mean", {{"mean", p["z_mean"]["mean"]}, {"sd", p["z_mean"]["sd"]}}},
            {"inside_map", p["inside_map"]},
            {"summary", p["summary"]}};
  } catch (const std::exception& e) {
    return {{"available", false}, {"reason", std::string("the map failed: ") + e.what()}};
  }
}

MapAnswer MaterialMapService::suggest(store::Store& store, const SuggestRequest& q) {
  auto c = coordinates_of(q.base);
  if (auto* r = std::get_if<MapRefusal>(&c)) return *r;
  const auto base = std::get<predict::SpecCoordinates>(c);
  std::lock_guard lk(mu_);
  const std::uint64_t generation = refresh(store);
  auto m = model_for(base.group, generation);
  if (auto* r = std::get_if<MapRefusal>(&m)) return *r;
  const GroupModel& model = *std::get<std::shared_ptr<const GroupModel>>(m);
  // The box in (log10 Ad, log10 a0/R), the stored range where the caller does not say.
  const double ad_lo = q.ad_min ? std::log10(*q.ad_min) : model.lo.log10_ad, ad_hi = q.ad_max ? std::log10(*q.ad_max) : model.hi.log10_ad;
  const double a_lo = q.a0_over_r_min ? std::log10(*q.a0_over_r_min) : model.lo.log10_a0_over_r;
  const double a_hi = q.a0_over_r_max ? std::log10(*q.a0_over_r_max) : model.hi.log10_a0_over_r;
  // Each lattice point is a spec: Ad through deposition.adhesion_number, a0/R through Young's
  // modulus (a0/R ∝ E*^(-1/3) at the base's w, r_p and ν). Its coordinates are then those of its
  // preflight (the effective Ad), and a spec outside the map's validity is no candidate.
  const double base_youngs = q.base["material"]["youngs_modulus_Pa"].get<double>();
  std::vector<predict::MapPoint> lattice;
  std::vector<json> specs;
  std::map<std::string, int> dropped;
  for (const auto& p : predict::lattice_over({ad_lo, a_lo}, {ad_hi, a_hi}, kSuggestLatticePerAxis)) {
    json s = q.base;
    s["deposition"]["adhesion_number"] = std::pow(10.0, p.log10_ad);
    s["deposition"].erase("velocity_m_s");
    s["material"]["youngs_modulus_Pa"] = base_youngs * std::pow(base.a0_over_r / std::pow(10.0, p.log10_a0_over_r), 3.0);
    try {
      s = api::normalize_job_spec(s);
      const auto at = predict::spec_coordinates(s);
      if (!at.outside.empty()) {
        ++dropped[reason_kind(at.outside.front())];
        continue;
      }
      lattice.push_back(at.at);
      specs.push_back(std::move(s));
    } catch (const api::SpecError& e) {
      ++dropped[std::string("not a valid spec: ") + (e.errors().empty() ? e.what() : e.errors().front().pointer)];
    } catch (const std::exception& e) {
      ++dropped[e.what()];
    }
  }
  if (lattice.empty())
    return MapRefusal{422, "empty-suggestion-box", "No valid run in the box",
                      "no spec in the box is a valid run on the map (Tabor parameter >= 1, gravity effect < 3 %, a valid spec)",
                      {{"dropped", dropped}}};
  const auto chosen = predict::suggest(model, lattice, std::min(q.count, lattice.size()));
  json points = json::array(), sweep_points = json::array();
  for (const auto& s : chosen) {
    const json& spec = specs[s.index];
    const auto p = predict::predict_at(model, s.at, 0);
    const double ad = spec["deposition"]["adhesion_number"].get<double>(), e = spec["material"]["youngs_modulus_Pa"].get<double>();
    points.push_back({{"adhesion_number", ad},
                      {"youngs_modulus_Pa", e},
                      {"ad", std::pow(10.0, s.at.log10_ad)},
                      {"a0_over_R", std::pow(10.0, s.at.log10_a0_over_r)},
                      {"predicted", {{"phi", predict::output_json(p.phi)}, {"z_mean", predict::output_json(p.z)}}},
                      {"variance_reduction", s.variance_reduction}});
    sweep_points.push_back({{"adhesion_number", ad}, {"youngs_modulus_Pa", e}});
  }
  json base_spec = q.base;
  base_spec["deposition"].erase("velocity_m_s");
  return json{{"points", points},
              {"box", {{"log10_ad", {ad_lo, ad_hi}}, {"log10_a0_over_R", {a_lo, a_hi}}}},
              {"candidates", lattice.size()},
              {"dropped", dropped},
              {"map", map_json(model, generation)},
              {"sweep",
               {{"base", base_spec},
                {"points", sweep_points},
                {"axes", {{"replicas", q.replicas}}},
                {"label", "suggested by the material map: " + std::to_string(points.size()) + " points from " +
                              std::to_string(model.runs.size()) + " stored runs"}}}};
}

MapAnswer MaterialMapService::surface(store::Store& store, const std::optional<std::string>& group, int per_axis) {
  std::lock_guard lk(mu_);
  const std::uint64_t generation = refresh(store);
  std::string name;
  if (group) {
    name = *group;
  } else {
    std::size_t most = 0;
    for (const auto& [g, runs] : runs_)
      if (runs.size() > most) most = runs.size(), name = g;
  }
  if (name.empty())
    return MapRefusal{409, "too-few-results", "Too few results to map",
                      "the ledger holds no settled, valid deposition run the map can use yet (it needs " +
                          std::to_string(predict::kMinRunsToFit) + " in one group)",
                      {{"runs", 0}, {"needed", predict::kMinRunsToFit}, {"groups", groups_json()}, {"excluded", excluded_}}};
  auto m = model_for(name, generation);
  if (auto* r = std::get_if<MapRefusal>(&m)) return *r;
  const GroupModel& model = *std::get<std::shared_ptr<const GroupModel>>(m);
  const int g = std::clamp(per_axis, 2, 100);
  json ad_axis = json::array(), a0_axis = json::array();
  for (int i = 0; i < g; ++i) {
    ad_axis.push_back(model.lo.log10_ad + (model.hi.log10_ad - model.lo.log10_ad) * i / (g - 1));
    a0_axis.push_back(model.lo.log10_a0_over_r + (model.hi.log10_a0_over_r - model.lo.log10_a0_over_r) * i / (g - 1));
  }
  // Rows by a0/R, columns by Ad (as a heat map reads them).
  json phi_mean = json::array(), phi_sd = json::array(), z_mean = json::array(), z_sd = json::array();
  for (const auto& b : a0_axis) {
    json pm = json::array(), ps = json::array(), zm = json::array(), zs = json::array();
    for (const auto& a : ad_axis) {
      const auto p = predict::predict_at(model, {a.get<double>(), b.get<double>()}, 0);
      pm.push_back(p.phi.mean), ps.push_back(p.phi.latent_sd), zm.push_back(p.z.mean), zs.push_back(p.z.latent_sd);
    }
    phi_mean.push_back(pm), phi_sd.push_back(ps), z_mean.push_back(zm), z_sd.push_back(zs);
  }
  json runs = json::array();
  for (const auto& r : model.runs)
    runs.push_back({{"job_id", r.job_id}, {"log10_ad", r.at.log10_ad}, {"log10_a0_over_R", r.at.log10_a0_over_r}, {"phi", r.phi}, {"z_mean", r.z}});
  return json{{"group", model.group},
              {"groups", groups_json()},
              {"runs", runs},
              {"surface",
               {{"log10_ad", ad_axis},
                {"log10_a0_over_R", a0_axis},
                {"phi_mean", phi_mean},
                {"phi_latent_sd", phi_sd},
                {"z_mean", z_mean},
                {"z_latent_sd", z_sd}}},
              {"map", map_json(model, generation)}};
}

}  // namespace adh::server
