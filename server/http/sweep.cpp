#include "server/http/sweep.hpp"

#include "server/config/limits.hpp"

namespace adh::http {
namespace {
using nlohmann::json;
namespace lim = adh::server::limits;

Response invalid_sweep(const std::string& detail, const std::vector<FieldError>& errors) {
  return problem(422, "invalid-sweep", "Invalid sweep", detail, errors);
}

// An axis as a list of values; an absent axis is one "leave the base as it is".
std::vector<std::optional<double>> axis(const json& axes, const char* name) {
  if (!axes.contains(name)) return {std::nullopt};
  std::vector<std::optional<double>> out;
  for (const auto& v : axes[name]) out.emplace_back(v.get<double>());
  return out;
}

json job_spec(const json& base, const std::optional<double>& ad, const std::optional<double>& radius, std::int64_t seed) {
  json spec = base;
  if (ad) {
    spec["deposition"]["adhesion_number"] = *ad;
    spec["deposition"].erase("velocity_m_s");  // the axis replaces the base's impact speed
  }
  if (radius) spec["particles"]["radius_um"] = *radius;
  spec["seed"] = seed;
  return spec;
}
}  // namespace

std::vector<FieldError> spec_field_errors(const api::SpecError& e, const std::string& prefix) {
  std::vector<FieldError> out;
  for (const auto& f : e.errors()) out.push_back({prefix + f.pointer, f.message});
  return out;
}

SweepExpansion expand_sweep(const json& request, const SchemaSet& schemas,
                            const std::function<json(const json&)>& normalize) {
  SweepExpansion out;
  if (auto errs = schemas.validate("sweep_request", request); !errs.empty()) {
    // The common slip: an axis written beside `axes` instead of in it.
    for (auto& e : errs)
      for (const char* axis_name : {"replicas", "adhesion_number", "radius_um"})
        if (e.pointer == std::string("/") + axis_name)
          e.message += "; '" + std::string(axis_name) + "' belongs under \"axes\": {\"axes\": {\"" + axis_name + "\": ...}}";
    out.error = invalid_sweep("the sweep request failed validation", errs);
    return out;
  }
  // The sweep schema only says `base` is an object; the expansion reads and writes its
  // sections, so a wrongly typed one must be refused here, at its pointer, not thrown on (500).
  const json& base = request.at("base");
  if (auto errs = schemas.validate("job_spec", base, "/base"); !errs.empty()) {
    out.error = invalid_sweep("the sweep's base is not a valid job spec", errs);
    return out;
  }
  const json axes = request.value("axes", json::object());
  if (request.contains("points") && (axes.contains("adhesion_number") || axes.contains("radius_um"))) {
    out.error = invalid_sweep("a sweep lists its points or spans axes, not both",
                              {{"/points", "points and axes.adhesion_number / axes.radius_um exclude each other"}});
    return out;
  }
  const auto ads = axis(axes, "adhesion_number"), radii = axis(axes, "radius_um");
  const int replicas = axes.value("replicas", 1);
  const std::size_t points = request.contains("points") ? request["points"].size() : ads.size() * radii.size();
  const std::size_t total = points * static_cast<std::size_t>(replicas);
  if (total > lim::kMaxSweepJobs) {
    out.error = problem(422, "sweep-too-large", "Sweep too large",
                        "the sweep expands to " + std::to_string(total) + " jobs; the limit is " +
                            std::to_string(lim::kMaxSweepJobs),
                        {{"/axes", "product of the axis lengths and replicas exceeds the limit"}});
    return out;
  }
  const std::int64_t base_seed = base.value("seed", std::int64_t{1});
  out.specs.reserve(total);
  auto add = [&](const json& point_base, const std::optional<double>& ad, const std::optional<double>& radius,
                 const std::string& where) {
    for (int k = 0; k < replicas; ++k) {
      try {
        out.specs.push_back(normalize(job_spec(point_base, ad, radius, base_seed + k)));
      } catch (const api::SpecError& e) {
        out.specs.clear();
        out.error = invalid_sweep("a job of the sweep failed validation (the first bad one is reported)",
                                  spec_field_errors(e, where));
        return false;
      }
    }
    return true;
  };
  if (request.contains("points")) {
    for (std::size_t i = 0; i < request["points"].size(); ++i) {
      const json& p = request["points"][i];
      json point_base = base;
      if (p.contains("youngs_modulus_Pa")) point_base["material"]["youngs_modulus_Pa"] = p["youngs_modulus_Pa"];
      if (p.contains("work_of_adhesion_mJ_m2")) point_base["material"]["work_of_adhesion_mJ_m2"] = p["work_of_adhesion_mJ_m2"];
      auto num = [&](const char* k) { return p.contains(k) ? std::optional<double>(p[k].get<double>()) : std::nullopt; };
      if (!add(point_base, num("adhesion_number"), num("radius_um"), "/points/" + std::to_string(i))) return out;
    }
    return out;
  }
  for (const auto& ad : ads)
    for (const auto& radius : radii)
      if (!add(base, ad, radius, "/base")) return out;
  return out;
}

}  // namespace adh::http
