#include "scene/regime.hpp"

#include <cmath>
#include <cstdio>

#include "api/job_spec.hpp"
#include "core/units.hpp"
#include "scene/scene_params.hpp"

namespace adh::scene {
namespace {
using nlohmann::json;

// The JKR loading-unloading loss without damping, in units of F_C δ_C (docs/physics.md (2.3)).
constexpr double kHysteresisLoss = 0.9355;
constexpr int kBracketDoublings = 12;  // the damped threshold lies within 2^12 of the undamped one
constexpr int kBisections = 14;        // a bracket of a factor 2 to 2^-14 of it

std::string two_digits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", x);
  return buf;
}

// Whether two of the spec's spheres stick when they meet head-on at `speed`: the collision scene
// with the spec's material, roles and fidelity. A speed the preflight refuses (an impact too hard
// for the engine) counts as a rebound.
// The collision runs at the spec's preset with its own preflight (its step and stiffness for its
// speed); knobs set by hand for the deposition are not carried over.
bool sticks_at(const json& spec, double speed_m_s) {
  json model = spec["model"];
  model["gravity"] = false;
  const json raw = {{"scene", "collision"},
                    {"particles", {{"radius_um", spec["particles"]["radius_um"]}, {"density_kg_m3", spec["particles"]["density_kg_m3"]}}},
                    {"material", spec["material"]},
                    {"model", model},
                    {"fidelity", {{"preset", spec["fidelity"]["preset"]}}},
                    {"collision", {{"velocity_m_s", speed_m_s}, {"target", "sphere"}}}};
  try {
    const json c = api::normalize_job_spec(raw);
    const Preflight pre = preflight(c);
    const RunOutcome out = run_collision(c, pre, {});
    return out.status == RunStatus::succeeded && out.result.value("stuck", false);
  } catch (const std::exception&) {
    return false;
  }
}

double measured_sticking_speed(const json& spec, double start_m_s) {
  double stuck = 0.0, rebounds = 0.0;
  double v = start_m_s;
  for (int k = 0; k < kBracketDoublings && (stuck == 0.0 || rebounds == 0.0); ++k) {
    if (sticks_at(spec, v)) {
      stuck = v;
      if (rebounds == 0.0) v *= 2.0;
    } else {
      rebounds = v;
      if (stuck == 0.0) v *= 0.5;
    }
    if (stuck > 0.0 && rebounds > 0.0) break;
  }
  if (stuck == 0.0 || rebounds == 0.0) return 0.0;  // not bracketed: say nothing rather than guess
  for (int k = 0; k < kBisections; ++k) {
    const double mid = std::sqrt(stuck * rebounds);
    (sticks_at(spec, mid) ? stuck : rebounds) = mid;
  }
  return std::sqrt(stuck * rebounds);
}

}  // namespace

ContactRegime material_regime(const SceneParams& p) {
  ContactRegime r;
  const contact::Material& m = p.material;
  if (!p.roles.adhesion || m.work_of_adhesion_J_m2 <= 0.0) return r;
  const double R = 0.5 * p.radius_m;
  const double e_star = m.youngs_modulus_Pa / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
  const double z0 = p.equilibrium_separation_m;
  r.tabor_parameter = std::cbrt(R * m.work_of_adhesion_J_m2 * m.work_of_adhesion_J_m2 / (e_star * e_star * z0 * z0 * z0));
  const contact::ContactModel full = contact::compose(m, p.roles, p.radius_m);  // the material, not a reduction
  const auto& c = full.sphere;
  r.a0_over_R = c.adhesive.zero_load_radius_m / c.geometry.radius_m;
  r.dmt = full.flags.normal == contact::roles::Dmt::kName;
  // DMT makes and breaks contact at the same overlap: without damping no energy is lost, so nothing sticks
  // (0: not stated); the damped threshold is measured on the collision scene either way.
  r.sticking_speed_undamped_m_s =
      std::sqrt(2.0 * kHysteresisLoss * c.adhesive.pull_off_force_N * c.adhesive.neck_stretch_m / c.geometry.mass_kg);
  return r;
}

ContactRegime contact_regime(const json& spec, const Preflight& pre, bool measure_sticking) {
  const SceneParams& p = pre.params;
  ContactRegime r = material_regime(p);
  r.impact_speed_m_s = pre.impact_speed_m_s;
  if (r.tabor_parameter == 0.0) return r;
  if (measure_sticking) r.sticking_speed_m_s = measured_sticking_speed(spec, r.sticking_speed_undamped_m_s);
  if (r.dmt && r.tabor_parameter >= kJkrMinTabor) {
    r.warnings.push_back("Tabor parameter " + two_digits(r.tabor_parameter) +
                         " >= 1: these contacts are in the JKR regime, not DMT's (Tabor parameter well below 1), and "
                         "DMT understates their neck and hysteresis; use model.normal \"jkr\", or raise "
                         "material.youngs_modulus_Pa or lower particles.radius_um or material.work_of_adhesion_mJ_m2 "
                         "(docs/physics.md (2.10), (2.11))");
  } else if (!r.dmt && r.tabor_parameter < kJkrMinTabor) {
    r.warnings.push_back("Tabor parameter " + two_digits(r.tabor_parameter) +
                         " < 1: these contacts are outside the JKR regime the contact law assumes (the paper's "
                         "spheres are above 1; toward DMT, JKR overstates the neck and the pull-off); it grows as "
                         "(r_p w^2 / E^2)^(1/3): raise particles.radius_um or material.work_of_adhesion_mJ_m2, or lower "
                         "material.youngs_modulus_Pa (docs/physics.md (2.10))");
  }
  return r;
}

json regime_json(const ContactRegime& r) {
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x) ? json(x) : json(nullptr); };
  auto ratio = [&](double speed) {
    return r.impact_speed_m_s > 0.0 && speed > 0.0 ? json(r.impact_speed_m_s / speed) : json(nullptr);
  };
  return {{"tabor_parameter", positive(r.tabor_parameter)},
          {"jkr_regime", r.tabor_parameter > 0.0 ? json(r.tabor_parameter >= kJkrMinTabor) : json(nullptr)},
          {"a0_over_R", positive(r.a0_over_R)},
          {"sticking_speed_undamped_m_s", positive(r.sticking_speed_undamped_m_s)},
          {"sticking_speed_m_s", positive(r.sticking_speed_m_s)},
          {"impact_over_sticking_undamped", ratio(r.sticking_speed_undamped_m_s)},
          {"impact_over_sticking", ratio(r.sticking_speed_m_s)}};
}

}  // namespace adh::scene
