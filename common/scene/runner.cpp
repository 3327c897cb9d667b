#include "scene/runner.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "api/job_spec.hpp"
#include "scene/measurability.hpp"
#include "scene/regime.hpp"
#include "scene/scenes.hpp"

namespace adh::scene {
namespace {
std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
}
}  // namespace


using nlohmann::json;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The speed that sets t_H and the neck resolution: the impact speed of the scene.
double impact_speed(const json& spec, const SceneParams& p) {
  if (p.scene == "collision") return spec["collision"]["velocity_m_s"];
  if (p.scene == "deposition") return deposition_impact_speed(spec, p);
  return 0.0;  // pull_off: quasi-static, no impact
}

// The effective fidelity knobs of docs/physics.md (7), with where λ came from; a deposition adds the
// scene knobs the user keeps (N, box side, φ0).
json model_with_knobs(const json& spec, const Preflight& pre) {
  json m = model_json(pre.model, pre.params);
  m["fidelity"]["knobs_from_preset"] = pre.params.fidelity.knobs_from_preset;
  if (pre.params.fidelity.time_step_override_s > 0.0) m["fidelity"]["time_step_s"] = pre.params.fidelity.time_step_override_s;
  if (pre.params.scene == "deposition") {
    m["fidelity"]["particle_count"] = spec["particles"]["count"];
    m["fidelity"]["box_side_radii"] = spec["deposition"]["box_side_radii"];
    const json& d = spec["deposition"];
    m["fidelity"]["insertion"] = d["insertion"];
    for (const char* knob : {"initial_volume_fraction", "inlet_volume_fraction", "arrival_rate_per_s", "inlet_height_radii"}) {
      if (d.contains(knob)) m["fidelity"][knob] = d[knob];
    }
  }
  return m;
}

}  // namespace

Heartbeat::Heartbeat(const RunControl& control, std::uint64_t interval)
    : control_(control), interval_(interval), start_(now_s()) {}

std::optional<double> time_left_s(const Progress& p) {
  const double w = p.work_fraction;
  if (w > 1e-6 && w < 1.0) return p.wall_time_s * (1.0 - w) / w;
  const double f = p.fraction;
  if (f > 1e-6 && f <= 1.0) return p.wall_time_s * (1.0 - f) / f;
  return std::nullopt;
}

bool Heartbeat::beat(std::uint64_t steps, double sim_time_s, double fraction, double kinetic_energy_J) {
  return beat(steps, sim_time_s, fraction, kinetic_energy_J, -1.0, 0.0);
}

bool Heartbeat::beat(std::uint64_t steps, double sim_time_s, double fraction, double kinetic_energy_J, double work_fraction,
                     double particle_steps) {
  if (steps < next_) return true;
  next_ = steps + interval_;
  if (control_.cancel && control_.cancel->load(std::memory_order_relaxed)) return false;
  if (control_.on_progress)
    control_.on_progress({fraction, sim_time_s, steps, kinetic_energy_J, wall_time_s(), work_fraction, particle_steps});
  return true;
}

double Heartbeat::wall_time_s() const { return now_s() - start_; }

namespace {
// An Ad whose nominal U0 is below the schema's 1 mm/s for velocity_m_s: refused as that would be,
// with the largest Ad this material allows (a run at 1e-150 m/s was accepted and never ended).
void check_nominal_speed(const json& spec, const SceneParams& p) {
  if (p.scene != "deposition" || spec["deposition"].contains("velocity_m_s")) return;
  const double u0 = deposition_velocity(spec, p);
  if (u0 >= kMinImpactSpeed_m_s) return;
  char msg[256];
  std::snprintf(msg, sizeof msg,
                "Ad = %.3g gives U0 = %.3g m/s for these spheres, below %.3g m/s; at most Ad = %.3g for this radius, "
                "density and work of adhesion", spec["deposition"]["adhesion_number"].get<double>(), u0, kMinImpactSpeed_m_s,
                adhesion_number(p, kMinImpactSpeed_m_s));
  throw api::SpecError("/deposition/adhesion_number", msg);
}
}  // namespace

Preflight preflight(const json& spec) {
  Preflight pre;
  try {
    pre.params = read_scene_params(spec);
    check_nominal_speed(spec, pre.params);
    pre.impact_speed_m_s = impact_speed(spec, pre.params);  // does not depend on λ
    resolve_preset_reduction(pre.params, pre.impact_speed_m_s);
    pre.model = compose_model(pre.params);
  } catch (const std::invalid_argument& e) {
    throw api::SpecError("", e.what());
  }
  pre.validity = check_validity(pre.model, pre.params, pre.impact_speed_m_s);
  pre.time_step = choose_time_step(pre.params, pre.model, pre.impact_speed_m_s);
  check_time_step(pre.time_step);
  if (pre.params.scene == "deposition") {
    for (auto& w : deposition_warnings(plan_deposition(spec, pre))) pre.validity.warnings.push_back(std::move(w));
  }
  for (auto& w : contact_regime(spec, pre, false).warnings) pre.validity.warnings.push_back(std::move(w));
  return pre;
}

json dry_run(const json& spec, int threads, bool measure_regime) {
  const Preflight pre = preflight(spec);
  json out = {{"scene", pre.params.scene},
              {"time_step", time_step_json(pre.time_step)},
              {"model", model_with_knobs(spec, pre)},
              {"warnings", pre.validity.warnings},
              {"threads", threads},
              {"estimate", estimate_json(estimate_cost(spec, pre, threads))}};
  const json wall = out["estimate"].value("wall_time_s", json());
  if (wall.is_number() && wall.get<double>() > kLongRunWarning_s) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "expected to take %.3g days of wall time on %d thread(s) (max %.3g days): check the spec "
                  "before queueing it", wall.get<double>() / 86400.0, threads,
                  out["estimate"].value("max_wall_time_s", wall.get<double>()) / 86400.0);
    out["warnings"].push_back(buf);
  }
  if (pre.params.scene == "deposition") {
    out["contact_regime"] = regime_json(contact_regime(spec, pre, measure_regime));
    out["analysis_predicted"] = predicted_measurability_json(spec["particles"]["count"].get<std::size_t>(),
                                                             spec["deposition"]["box_side_radii"].get<double>(),
                                                             preset_error_bound(pre.params.fidelity.preset));
  }
  return out;
}

RunOutcome run_job(const json& spec, const RunControl& control) {
  const double start = now_s();
  RunOutcome out;
  Preflight pre;
  try {
    pre = preflight(spec);
  } catch (const api::SpecError& e) {
    out.status = RunStatus::failed;
    out.error = e.what();
    return out;
  }
  try {
    if (pre.params.scene == "collision") out = run_collision(spec, pre, control);
    else if (pre.params.scene == "pull_off") out = run_pull_off(spec, pre, control);
    else out = run_deposition(spec, pre, control);
  } catch (const std::exception& e) {
    out.status = RunStatus::failed;
    out.error = std::string("internal error: ") + e.what();
  }
  json& res = out.result;
  if (!res.is_object()) res = json::object();
  res["scene"] = pre.params.scene;
  res["model"] = model_with_knobs(spec, pre);
  res["time_step"] = time_step_json(pre.time_step);
  res["time_step_s"] = pre.time_step.dt_s;
  // The preflight's warnings, then what the scene measured (a gravity effect above 3 %).
  json warnings = pre.validity.warnings;
  if (res.contains("scene_warnings")) {
    for (const auto& w : res["scene_warnings"]) warnings.push_back(w);
    res.erase("scene_warnings");
  }
  res["warnings"] = warnings;
  if (pre.params.scene == "deposition" && out.status == RunStatus::succeeded) {
    const json regime = regime_json(contact_regime(spec, pre, true));
    res["contact_regime"] = regime;
    for (const char* k : {"tabor_parameter", "a0_over_R", "impact_over_sticking"}) res[k] = regime[k];  // for listings and CSV
  }
  res["wall_time_s"] = now_s() - start;
  // Two-sphere scenes run serially; a resumed deposition on the thread count of its checkpoint.
  res["threads"] = pre.params.scene != "deposition" ? 1 : res.value("threads", control.threads);
  res["provenance"] = {{"code_version", std::string(api::code_version())},
                       {"seed", pre.params.seed},
                       {"spec_hash", api::spec_hash(spec, api::code_version())},
                       {"host", host_name()}};  // where it ran: travels with an exported result
  if (out.status != RunStatus::succeeded) res["error"] = out.error;
  return out;
}

}  // namespace adh::scene
