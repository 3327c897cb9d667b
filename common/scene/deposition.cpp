// The deposition scene, MODEL.md (4): N spheres fall at U0 from a dilute random column onto the
// floor of a periodic box; the run ends when the bed is at rest or at a simulated-time cap
// (then reported as not settled), and the bed is measured as in MODEL.md (5).
#include <algorithm>
#include <cmath>

#include "analysis/packing.hpp"
#include "api/job_spec.hpp"
#include "scene/fidelity.hpp"
#include "scene/insertion.hpp"
#include "scene/scenes.hpp"
#include "scene/simulation.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::scene {

using nlohmann::json;

namespace {

constexpr double kGravity_m_s2 = 9.81;
constexpr std::uint64_t kSettleCheckInterval = 200;
// Coasting (Simulation::coast): at most this many spheres in flight (their pairs are checked), a
// flyer's centre at least kCoastEntryRadii radii above the bed's top centre to start and stepping
// resumes at kCoastClearRadii (half a radius before contact); the coast runs in chunks between
// heartbeats, and the simulated time of a run, coasting included, is bounded by kCoastTimeFactor
// times the cap (which counts stepped time only).
constexpr std::size_t kMaxFlyers = 16;
constexpr double kCoastEntryRadii = 3.0;
constexpr double kCoastClearRadii = 2.5;
constexpr std::uint64_t kCoastChunkSteps = 1'000'000;
constexpr double kCoastTimeFactor = 20.0;

struct Column {
  double box_side_m;
  double base_m;    // lowest insertion height of a centre
  double height_m;  // column height ≈ N V0 / (φ0 L²)
};

Column column_of(const json& spec, const SceneParams& p) {
  const json& d = spec["deposition"];
  const double r = p.radius_m;
  const double n = spec["particles"]["count"].get<double>();
  const double side = d["box_side_radii"].get<double>() * r;
  const double phi0 = d["initial_volume_fraction"];
  return {side, 2.0 * r, n * sphere_volume(r) / (phi0 * side * side)};
}

// Spheres that belong to the bed: joined to the floor through bonded contacts. A cluster that
// rebounded off the bed whole (two spheres stuck together on the way up) is in flight, not bed.
std::vector<std::uint8_t> in_bed(const Simulation& sim) {
  const std::size_t n = sim.particles().size();
  const auto bonds = sim.bonded_pairs();
  std::vector<std::uint32_t> start(n + 1, 0), neighbour(2 * bonds.size());
  for (const auto& b : bonds) ++start[b.i + 1], ++start[b.j + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& b : bonds) neighbour[fill[b.i]++] = b.j, neighbour[fill[b.j]++] = b.i;
  std::vector<std::uint8_t> bed(n, 0);
  std::vector<std::uint32_t> frontier;
  const auto& floor = sim.floor_history();
  for (std::uint32_t i = 0; i < n; ++i) {
    if (floor[i].bonded) bed[i] = 1, frontier.push_back(i);
  }
  while (!frontier.empty()) {
    const std::uint32_t i = frontier.back();
    frontier.pop_back();
    for (std::uint32_t e = start[i]; e < start[i + 1]; ++e) {
      if (!bed[neighbour[e]]) bed[neighbour[e]] = 1, frontier.push_back(neighbour[e]);
    }
  }
  return bed;
}

// At rest: kinetic energy below the threshold and every sphere in the bed (none still falling).
bool settled(const Simulation& sim, double rest_energy_J, const std::vector<std::uint8_t>& bed) {
  if (sim.kinetic_energy_J() > rest_energy_J) return false;
  return std::all_of(bed.begin(), bed.end(), [](std::uint8_t b) { return b != 0; });
}

// The spheres in flight over a bed at rest (alone or in clusters), when coasting them is safe: the
// bed's kinetic energy below the stop rule's threshold, at most kMaxFlyers spheres outside it,
// each clear above the bed's top. Empty otherwise.
std::vector<std::uint32_t> flyers_over_resting_bed(const Simulation& sim, const std::vector<std::uint8_t>& bed,
                                                   double rest_energy_J, double radius_m, double& clear_height_m) {
  const Particles& p = sim.particles();
  std::vector<std::uint32_t> flyers;
  double bed_energy = 0.0, bed_top = -radius_m;  // an empty bed: the floor's reach is at r
  for (std::size_t i = 0; i < bed.size(); ++i) {
    if (!bed[i]) {
      if (flyers.size() == kMaxFlyers) return {};
      flyers.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    bed_energy += 0.5 * p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() + 0.5 * p.inertia_kg_m2[i] * p.spin_rad_s[i].squaredNorm();
    bed_top = std::max(bed_top, p.position_m[i].z());
  }
  if (flyers.empty() || bed_energy > rest_energy_J) return {};
  for (std::uint32_t i : flyers) {
    if (p.position_m[i].z() < bed_top + kCoastEntryRadii * radius_m) return {};
  }
  clear_height_m = bed_top + kCoastClearRadii * radius_m;
  return flyers;
}

// Progress: the fraction of spheres that have joined the bed.
double deposited_fraction(const Simulation& sim) {
  const auto bed = in_bed(sim);
  return static_cast<double>(std::count(bed.begin(), bed.end(), std::uint8_t{1})) / static_cast<double>(bed.size());
}

json packing_json(const analysis::PackingResult& a) {
  auto number = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"phi", number(a.phi)},
          {"phi_voronoi", number(a.phi_voronoi)},
          {"z_mean", number(a.z_mean)},
          {"z_mean_no_rattlers", number(a.z_mean_no_rattlers)},
          {"z_distribution", a.z_distribution},
          {"n_in_slab", a.n_in_slab},
          {"n_rattlers", a.n_rattlers},
          {"bed_height_m", a.bed_height_m},
          {"slab_z_min_m", a.slab_z_min_m},
          {"slab_z_max_m", a.slab_z_max_m},
          {"voronoi_cdf", {{"c", a.voronoi_cdf.c}, {"p", a.voronoi_cdf.p}}},
          {"analysis_valid", a.valid},
          {"analysis_reason", a.reason}};
}

// One run has no statistical error of its own; the fidelity bound is the preset's measured one,
// and none is claimed once a knob is set by hand (docs/fidelity.md).
json uncertainty_json(const Fidelity& f) {
  json fidelity = {{"preset", f.preset}, {"applies", f.knobs_from_preset}};
  if (f.knobs_from_preset) {
    const ErrorBound bound = preset_error_bound(f.preset);
    fidelity["phi"] = bound.phi;
    fidelity["z_mean"] = bound.z_mean;
    fidelity["basis"] = "largest |dphi| and |dZ| of this preset against the full-stiffness, half-step reference "
                        "on the same seeds, measured at r_p 1-5 um, Ad 0.3-30, 100 spheres (docs/fidelity.md)";
  } else {
    fidelity["phi"] = nullptr;
    fidelity["z_mean"] = nullptr;
    fidelity["basis"] = "fidelity knobs set by hand: no measured bound (docs/fidelity.md has the trade of each knob)";
  }
  return {{"statistical",
           {{"replicas", 1},
            {"phi", nullptr},
            {"z_mean", nullptr},
            {"basis", "a single run; a sweep with replicas reports the standard error over seeds"}}},
          {"fidelity", fidelity}};
}

void write_snapshot(const std::string& path, const Simulation& sim, const Column& col,
                    const std::vector<std::array<std::uint32_t, 2>>& contacts, const json& spec, const json& res) {
  snapshot::Snapshot s;
  s.creator_version = std::string(api::code_version());
  s.box_side_m = col.box_side_m;
  double top = 0;
  for (const Vec3& x : sim.particles().position_m) top = std::max(top, x.z());
  s.box_height_m = top + sim.particles().radius_m.front();
  s.position_m = sim.particles().position_m;
  s.velocity_m_s = sim.particles().velocity_m_s;
  s.radius_m = sim.particles().radius_m;
  s.contacts = contacts;
  s.time_s = sim.time_s();
  s.step = static_cast<std::int64_t>(sim.steps());
  for (const char* key : {"phi", "phi_voronoi", "z_mean", "z_mean_no_rattlers"}) {
    if (res.contains(key) && res[key].is_number()) s.observables[key] = res[key].get<double>();
  }
  s.parameters_json = api::canonical_dump(spec);
  snapshot::write_h5md(s, path);
}

}  // namespace

double deposition_velocity(const json& spec, const SceneParams& p) {
  const json& d = spec["deposition"];
  if (d.contains("velocity_m_s")) return d["velocity_m_s"];
  // Ad = w / (2 ρ U0² r_p), MODEL.md (1), with the material as given (not reduced).
  const double ad = d["adhesion_number"];
  return std::sqrt(p.material.work_of_adhesion_J_m2 / (2.0 * p.material.density_kg_m3 * ad * p.radius_m));
}

double deposition_impact_speed(const json& spec, const SceneParams& p) {
  const double u0 = deposition_velocity(spec, p);
  const Column col = column_of(spec, p);
  const double g = p.gravity ? kGravity_m_s2 : 0.0;
  return std::sqrt(u0 * u0 + 2.0 * g * (col.base_m + col.height_m));
}

DepositionPlan plan_deposition(const json& spec, const Preflight& pre) {
  DepositionPlan plan;
  const Column col = column_of(spec, pre.params);
  plan.velocity_m_s = deposition_velocity(spec, pre.params);
  plan.particle_count = spec["particles"]["count"].get<std::size_t>();
  plan.column_top_m = col.base_m + col.height_m;
  const double g = pre.params.gravity ? kGravity_m_s2 : 0.0;
  const double u0 = plan.velocity_m_s, h = plan.column_top_m;
  plan.fall_time_s = g > 0.0 ? (std::sqrt(u0 * u0 + 2.0 * g * h) - u0) / g : h / u0;
  const TimeStep& t = pre.time_step;
  const double contact_time = std::max(t.hertz_s, std::isfinite(t.neck_period_s) ? t.neck_period_s : 0.0);
  const json& d = spec["deposition"];
  plan.sim_time_cap_s = d.contains("max_sim_time_s") ? d["max_sim_time_s"].get<double>()
                                                      : 3.0 * h / u0 + 5000.0 * contact_time;
  return plan;
}

RunOutcome run_deposition(const json& spec, const Preflight& pre, const RunControl& control) {
  const SceneParams& p = pre.params;
  const double r = p.radius_m;
  const DepositionPlan plan = plan_deposition(spec, pre);
  const double u0 = plan.velocity_m_s;
  const Column col = column_of(spec, p);
  const std::size_t n = plan.particle_count;

  Particles particles;
  for (const Vec3& x : insert_column(n, r, {col.box_side_m, col.base_m, col.height_m}, p.seed)) particles.add(x, Vec3(0, 0, -u0), r, p.material.density_kg_m3);
  SimulationSetup setup;
  setup.model = pre.model;
  setup.time_step_s = pre.time_step.dt_s;
  setup.gravity_m_s2 = p.gravity ? Vec3(0, 0, -kGravity_m_s2) : Vec3::Zero();
  setup.box = Box{col.box_side_m};
  setup.threads = control.threads;
  setup.lid_m = col.base_m + col.height_m + r;
  setup.ceiling_m = 2.0 * setup.lid_m + 10.0 * r;  // beyond the lid only a numerical blow-up goes
  Simulation sim(setup, std::move(particles));

  const double cap_s = plan.sim_time_cap_s;
  const double mass = sim.particles().mass_kg.front();
  const double rest_energy = p.fidelity.rest_energy_fraction * static_cast<double>(n) * 0.5 * mass * u0 * u0;

  Heartbeat heartbeat(control);
  auto beat = [&] { return heartbeat.beat(sim.steps(), sim.time_s(), deposited_fraction(sim), sim.kinetic_energy_J()); };
  const double dt = setup.time_step_s;
  auto coasted_s = [&] { return static_cast<double>(sim.coasted_steps()) * dt; };
  const double total_time_bound_s = kCoastTimeFactor * cap_s;
  std::uint64_t flights = 0;
  bool at_rest = false, cancelled = false;
  while (sim.ok() && sim.time_s() - coasted_s() < cap_s && sim.time_s() < total_time_bound_s) {
    sim.step();
    if (sim.steps() % kSettleCheckInterval == 0) {
      const auto bed = in_bed(sim);
      if (settled(sim, rest_energy, bed)) {
        at_rest = true;
        break;
      }
      double clear_height = 0.0;
      const auto flyers = p.fidelity.coast_flights ? flyers_over_resting_bed(sim, bed, rest_energy, r, clear_height)
                                                   : std::vector<std::uint32_t>{};
      for (bool clear = !flyers.empty(), first = true; clear && !cancelled; first = false) {
        const auto left = static_cast<std::uint64_t>(std::max(0.0, (total_time_bound_s - sim.time_s()) / dt));
        const std::uint64_t chunk = std::min(kCoastChunkSteps, left);
        const std::uint64_t taken = chunk > 0 ? sim.coast(flyers, chunk, clear_height, kCoastClearRadii * r) : 0;
        if (first && taken > 0) ++flights;
        clear = taken == chunk && chunk > 0;
        cancelled = !beat();
      }
    }
    if (sim.steps() % 500 == 0) cancelled = cancelled || !beat();
    if (cancelled) return {RunStatus::cancelled, {{"steps", sim.steps()}, {"sim_time_s", sim.time_s()}}, "cancelled"};
  }

  RunOutcome out;
  json& res = out.result;
  const double wall = heartbeat.wall_time_s();
  // The requested Ad itself when given (recomputing it from U0 would not round-trip exactly).
  const json& dep = spec["deposition"];
  res["ad"] = dep.contains("adhesion_number")
                  ? dep["adhesion_number"].get<double>()
                  : p.material.work_of_adhesion_J_m2 / (2.0 * p.material.density_kg_m3 * u0 * u0 * r);
  res["velocity_m_s"] = u0;
  res["froude"] = u0 / std::sqrt(kGravity_m_s2 * col.height_m);
  res["radius_um"] = r * 1e6;
  res["work_of_adhesion_mJ_m2"] = p.material.work_of_adhesion_J_m2 * 1e3;
  res["particle_count"] = n;
  res["box_side_m"] = col.box_side_m;
  res["column_height_m"] = col.height_m;
  res["steps"] = sim.steps();
  res["sim_time_s"] = sim.time_s();
  res["sim_time_cap_s"] = cap_s;
  // Coasted steps move a few spheres only; the rate counts the steps of the whole bed.
  const auto stepped = static_cast<double>(sim.steps() - sim.coasted_steps());
  res["particle_steps_per_s"] = wall > 0 ? stepped * static_cast<double>(n) / wall : 0.0;
  res["coasting"] = {{"enabled", p.fidelity.coast_flights},
                     {"flights", flights},
                     {"steps", sim.coasted_steps()},
                     {"sim_time_s", coasted_s()}};
  res["neighbor_builds"] = sim.neighbor_builds();
  res["lid_height_m"] = setup.lid_m;
  res["lid_reflections"] = sim.lid_reflections();
  res["kinetic_energy_J"] = sim.kinetic_energy_J();
  res["rest_energy_threshold_J"] = rest_energy;
  res["settled"] = at_rest;
  if (!sim.ok()) {
    out.status = RunStatus::failed;
    out.error = sim.failure();
    return out;
  }
  if (!at_rest) {
    res["settled_reason"] = sim.time_s() >= total_time_bound_s
                                ? "a sphere in flight had not landed within " + three_digits(kCoastTimeFactor) +
                                      " times the simulated-time cap; φ and Z are of an unsettled bed"
                                : "simulated-time cap reached before the bed came to rest; φ and Z are of an unsettled bed";
  }

  std::vector<std::array<std::uint32_t, 2>> contacts;
  for (const auto& pair : sim.bonded_pairs()) contacts.push_back({pair.i, pair.j});
  analysis::PackingView view{sim.particles().position_m, r, col.box_side_m, contacts};
  const analysis::PackingResult packing = analysis::analyse_packing(view);
  res.update(packing_json(packing));
  res["uncertainty"] = uncertainty_json(p.fidelity);
  res["phi_fidelity_bound"] = res["uncertainty"]["fidelity"]["phi"];  // scalar copies for listings and CSV
  res["z_fidelity_bound"] = res["uncertainty"]["fidelity"]["z_mean"];
  if (!control.snapshot_path.empty()) {
    write_snapshot(control.snapshot_path, sim, col, contacts, spec, res);
    res["snapshot"] = control.snapshot_path;
  }
  out.status = RunStatus::succeeded;
  return out;
}

}  // namespace adh::scene
