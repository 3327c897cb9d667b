// The deposition scene (docs/physics-notes.md, "Deposition"): N spheres enter a periodic box at U0,
// one by one through an inlet above the bed (the paper's protocol) or all at once from a random
// column, and land on the floor; the run ends when the bed is at rest, by its kinetic energy or by
// its structure, or at a simulated-time cap (then reported as not settled), and the bed is measured
// as in docs/analysis.md. The result reports the gravity effect on the impact speed as measured.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <numbers>
#include <limits>

#include "analysis/packing.hpp"
#include "analysis/slab.hpp"
#include "api/job_spec.hpp"
#include "scene/checkpoint.hpp"
#include "scene/fidelity.hpp"
#include "scene/insertion.hpp"
#include "scene/measurability.hpp"
#include "scene/scenes.hpp"
#include "scene/simulation.hpp"
#include "scene/stop_rule.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::scene {

using nlohmann::json;

namespace {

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
// Sleeping islands (docs/physics.md (3.5)) [project]: a sphere rests for 2 r_p / U0 (the time an
// arriving sphere takes to cross its own diameter; arrivals come about every r_p / U0 at the
// default inlet fraction) before it sleeps, and an island is cut at cells of 4 r_p, so that a
// landing wakes the part of the bed around it rather than the whole bed.
constexpr double kSleepHoldRadii = 2.0;
constexpr double kIslandCellRadii = 4.0;

// The stop rule by structure [project]: a tenuous high-Ad network can sway for milliseconds above
// the energy threshold while nothing in it changes (1000 spheres at Ad = 96: spheres swinging by up
// to 0.85 r_p in 20 r_p / U0 with not one contact made or broken, at 8e-5 of N ½ m U0²). Once
// every sphere is in and in the bed (or all but kMaxFlyers in flight above its top:
// structure_watchable), the bed is compared across windows of kStructureWindowRadii
// r_p / U0 of simulated time; it is at rest when, over kStructureQuietWindows windows in a row, at
// most kStructureMaxContactChange contacts per sphere were made or broken (sphere and floor
// contacts; ΔZ ≤ 2 × that), the bed's volume fraction moved by at most kStructureMaxPhiChange and
// the kinetic energy stayed below kStructureEnergyFraction of N ½ m U0²: what is measured (φ, Z,
// the contact network) no longer changes. The largest displacement in the window is reported
// beside them. The result says which rule ended the run, with the figures of the last window.
constexpr double kStructureWindowRadii = 20.0;
constexpr int kStructureQuietWindows = 3;
constexpr double kStructureMaxContactChange = 0.001;
constexpr double kStructureMaxPhiChange = 0.002;
constexpr double kStructureEnergyFraction = 1e-3;
// Contact times of ringing the default cap allows after the last fall [project]: with the twisting
// limit at the original contact radius, a 100-sphere draft bed at Ad = 50 (1 µm, λ = 0.043) met
// the energy rule after 1.6 ms of settling, 13 000 contact times.
constexpr double kCapContactTimes = 20000.0;
// Without adhesion only gravity holds a bed together, and it comes to rest on gravity's time
// √(r_p/g) [project]: a frictionless 1000-sphere bed (5 µm, U0 0.5 m/s, e 0.5) crept for 55 ms,
// 78 √(r_p/g), after its last arrival before the energy rule held (its φ rose from 0.643 to 0.695
// meanwhile), where the contact-time allowance gave 3.7 ms. Such a bed's cap allows this many.
constexpr double kCapGravityTimes = 150.0;
// A run whose mean impact speed exceeds U0 by more than this carries a warning: the paper keeps
// the gravity effect below 3 % (Fr = U0 / √(g H) ≫ 1).
constexpr double kGravityEffectLimit = 0.03;

// Where the spheres enter: the box, and the column or the inlet.
struct Geometry {
  bool inlet = true;
  double box_side_m = 0;
  double base_m = 0;          // column: lowest insertion height of a centre
  double height_m = 0;        // column: height ≈ N V0 / (φ0 L²)
  double inlet_height_m = 0;  // inlet: H, from the bed's surface to the inlet plane of the centres
  double rate_per_s = 0;      // inlet: arrivals per second
  double inlet_volume_fraction = 0;  // inlet: φ_in = rate V0 / (U0 L²)
  // The fall before a first impact: H to the bed's surface (a landing in a valley falls further), or
  // from the column's top.
  double fall_height_m() const { return inlet ? inlet_height_m : base_m + height_m; }
};

Geometry geometry_of(const json& spec, const SceneParams& p, double u0) {
  const json& d = spec["deposition"];
  const double r = p.radius_m;
  const double n = spec["particles"]["count"].get<double>();
  Geometry g;
  g.box_side_m = d["box_side_radii"].get<double>() * r;
  g.inlet = d.value("insertion", "inlet") == "inlet";
  const double area = g.box_side_m * g.box_side_m;
  if (!g.inlet) {
    const double phi0 = d["initial_volume_fraction"];
    g.base_m = 2.0 * r;
    g.height_m = n * sphere_volume(r) / (phi0 * area);
    return g;
  }
  g.inlet_height_m = d["inlet_height_radii"].get<double>() * r;
  if (d.contains("arrival_rate_per_s")) {
    g.rate_per_s = d["arrival_rate_per_s"];
    g.inlet_volume_fraction = g.rate_per_s * sphere_volume(r) / (u0 * area);
  } else {
    g.inlet_volume_fraction = d["inlet_volume_fraction"];
    g.rate_per_s = g.inlet_volume_fraction * u0 * area / sphere_volume(r);
  }
  return g;
}

// Impact speeds as measured: a sphere's state in free flight is recorded at each check, and its
// speed at the last check before its first contact (with anything) is its impact speed. Between
// checks (at most kSettleCheckInterval steps, or a coast) gravity adds at most g × that time, below
// 1e-5 of U0 at the time steps of a deposition. A contact can come and go between two checks (a
// rebound lasts ~100 steps): free flight keeps the horizontal velocity and ½ v² − g·x (a lid
// reflection too), so a change of either beyond round-off (kFreeFlightTolerance of ½ U0², of U0)
// is a contact as well, and the speed before it is the impact speed, not the rebound's.
class ImpactLog {
 public:
  static constexpr double kFreeFlightTolerance = 1e-9;

  ImpactLog(double u0_m_s, const Vec3& gravity_m_s2) : u0_(u0_m_s), g_(gravity_m_s2) {}

  void update(const Simulation& sim, const std::vector<std::uint8_t>& touching) {
    const Particles& p = sim.particles();
    resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (impact_speed_[i] >= 0.0) continue;
      FreeState& f = state_[i];
      const Vec3& v = p.velocity_m_s[i];
      const double energy = energy_of(p, i);
      const bool touched = touching[i] || (f.seen && !still_free(f, v, energy));
      if (touched) impact_speed_[i] = f.seen ? f.speed : v.norm();
      else f = free_state(v, energy);
    }
  }
  // Spheres just inserted (never overlapping) are free: their state is their first, so a contact
  // before the next check (a sphere rising through the inlet, a check interval of coarse adaptive
  // steps) is caught by the free-flight invariants and not read as a faster impact.
  void inserted(const Simulation& sim, std::size_t first) {
    const Particles& p = sim.particles();
    resize(p.size());
    for (std::size_t i = first; i < p.size(); ++i) state_[i] = free_state(p.velocity_m_s[i], energy_of(p, i));
  }
  // Mean first-impact speed and how many spheres it averages; NaN before any impact.
  std::pair<double, std::size_t> mean() const {
    double sum = 0.0;
    std::size_t count = 0;
    for (double v : impact_speed_) {
      if (v >= 0.0) sum += v, ++count;
    }
    return {count > 0 ? sum / static_cast<double>(count) : std::nan(""), count};
  }
  ImpactLogState save() const {
    ImpactLogState s;
    for (std::size_t i = 0; i < state_.size(); ++i) {
      const FreeState& f = state_[i];
      s.seen.push_back(f.seen ? 1 : 0);
      s.speed_m_s.push_back(f.speed), s.vx_m_s.push_back(f.vx), s.vy_m_s.push_back(f.vy), s.energy_J_kg.push_back(f.energy);
    }
    s.impact_speed_m_s = impact_speed_;
    return s;
  }
  void restore(const ImpactLogState& s) {  // lengths checked by read_deposition_checkpoint
    state_.assign(s.seen.size(), FreeState{});
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_[i] = {s.seen[i] != 0, s.speed_m_s[i], s.vx_m_s[i], s.vy_m_s[i], s.energy_J_kg[i]};
    }
    impact_speed_ = s.impact_speed_m_s;
  }

 private:
  void resize(std::size_t n) {
    state_.resize(n);
    impact_speed_.resize(n, -1.0);
  }
  struct FreeState {
    bool seen = false;
    double speed = 0, vx = 0, vy = 0, energy = 0;  // energy per mass: ½ v² − g·x
  };
  static FreeState free_state(const Vec3& v, double energy) { return {true, v.norm(), v.x(), v.y(), energy}; }
  double energy_of(const Particles& p, std::size_t i) const {
    return 0.5 * p.velocity_m_s[i].squaredNorm() - g_.dot(p.position_m[i]);
  }
  bool still_free(const FreeState& f, const Vec3& v, double energy) const {
    const double tol_v = kFreeFlightTolerance * u0_, tol_e = kFreeFlightTolerance * 0.5 * u0_ * u0_;
    return std::abs(v.x() - f.vx) <= tol_v && std::abs(v.y() - f.vy) <= tol_v && std::abs(energy - f.energy) <= tol_e;
  }
  double u0_;
  Vec3 g_;
  std::vector<FreeState> state_;
  std::vector<double> impact_speed_;
};

// Spheres touching anything (the floor or another sphere) through a bonded contact.
std::vector<std::uint8_t> touching_spheres(const Simulation& sim) {
  std::vector<std::uint8_t> t(sim.particles().size(), 0);
  const auto& floor = sim.floor_history();
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = floor[i].bonded ? 1 : 0;
  for (const auto& b : sim.bonded_pairs()) t[b.i] = t[b.j] = 1;
  return t;
}

struct StructureReading {
  double contact_change_per_sphere = std::nan("");  // made + broken in the window, per sphere
  double phi_change = std::nan("");                 // of the bed below its 95 % top
  double energy_fraction = std::nan("");
  double max_move_radii = std::nan("");             // reported, not a criterion
  int quiet_windows = 0;
};

// Volume fraction of the bed below the height of 95 % of its centres, without the 5 r_p margin of
// the floor and the top where the bed is thick enough (the measurement slab's rule), as a cheap
// fingerprint of its density between windows.
double bed_volume_fraction(const Simulation& sim) {
  const auto& x = sim.particles().position_m;
  const double r = sim.particles().radius_m.front();
  const double top = analysis::bed_top_m(x, 0.95);
  const analysis::Slab slab = top - 5.0 * r > 5.0 * r + 2.0 * r ? analysis::Slab{5.0 * r, top - 5.0 * r}
                                                                 : analysis::Slab{0.0, std::max(top, 2.0 * r)};
  return analysis::slab_volume_fraction(x, r, sim.setup().box.side_m, slab);
}

// The bed's contacts as sorted keys: sphere pairs i·N + j, floor contacts N² + i.
std::vector<std::uint64_t> contact_keys(const Simulation& sim) {
  const auto n = static_cast<std::uint64_t>(sim.particles().size());
  std::vector<std::uint64_t> keys;
  for (const auto& b : sim.bonded_pairs()) keys.push_back(std::uint64_t{b.i} * n + b.j);
  const auto& floor = sim.floor_history();
  for (std::uint64_t i = 0; i < floor.size(); ++i) {
    if (floor[i].bonded) keys.push_back(n * n + i);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

std::size_t symmetric_difference_size(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  std::size_t d = 0;
  for (std::size_t i = 0, j = 0; i < a.size() || j < b.size();) {
    if (j == b.size() || (i < a.size() && a[i] < b[j])) ++d, ++i;
    else if (i == a.size() || b[j] < a[i]) ++d, ++j;
    else ++i, ++j;
  }
  return d;
}

// The stop rule by structure (kStructure* above); fed at every window boundary.
class StructureWatch {
 public:
  StructureWatch(double window_s, double radius_m, double reference_energy_J)
      : window_s_(window_s), radius_m_(radius_m), reference_energy_J_(reference_energy_J) {}
  double window_s() const noexcept { return window_s_; }

  // Returns true when the bed has been quiet for kStructureQuietWindows windows.
  bool observe(const Simulation& sim) {
    const auto& x = sim.particles().position_m;
    std::vector<std::uint64_t> contacts = contact_keys(sim);
    const double phi = bed_volume_fraction(sim);
    if (reference_.size() == x.size()) {
      double move2 = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) move2 = std::max(move2, sim.setup().box.separation(x[i], reference_[i]).squaredNorm());
      const auto n = static_cast<double>(x.size());
      reading_.max_move_radii = std::sqrt(move2) / radius_m_;
      reading_.contact_change_per_sphere = static_cast<double>(symmetric_difference_size(contacts, contacts_)) / n;
      reading_.phi_change = std::abs(phi - phi_);
      reading_.energy_fraction = sim.kinetic_energy_J() / reference_energy_J_;
      const bool quiet = reading_.contact_change_per_sphere <= kStructureMaxContactChange &&
                         reading_.phi_change <= kStructureMaxPhiChange &&
                         reading_.energy_fraction <= kStructureEnergyFraction;
      reading_.quiet_windows = quiet ? reading_.quiet_windows + 1 : 0;
    }
    reference_ = x;
    contacts_ = std::move(contacts);
    phi_ = phi;
    return reading_.quiet_windows >= kStructureQuietWindows;
  }
  const StructureReading& reading() const noexcept { return reading_; }
  StructureWatchState save() const {
    return {reference_, contacts_, phi_, reading_.contact_change_per_sphere, reading_.phi_change,
            reading_.energy_fraction, reading_.max_move_radii, static_cast<std::uint64_t>(reading_.quiet_windows)};
  }
  void restore(const StructureWatchState& s) {
    reference_ = s.reference_m;
    contacts_ = s.contacts;
    phi_ = s.phi;
    reading_ = {s.contact_change_per_sphere, s.phi_change, s.energy_fraction, s.max_move_radii,
                static_cast<int>(s.quiet_windows)};
  }

 private:
  double window_s_;
  double radius_m_, reference_energy_J_;
  std::vector<Vec3> reference_;
  std::vector<std::uint64_t> contacts_;
  double phi_ = 0.0;
  StructureReading reading_;
};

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

// Progress: the fraction of all N spheres that have joined the bed.
double deposited_fraction(const Simulation& sim, std::size_t n) {
  const auto bed = in_bed(sim);
  return static_cast<double>(std::count(bed.begin(), bed.end(), std::uint8_t{1})) / static_cast<double>(n);
}

// Height of the bed's surface: the top of its highest sphere, the floor when it is empty.
double bed_surface_m(const Simulation& sim, const std::vector<std::uint8_t>& bed) {
  double top = 0.0;
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < bed.size(); ++i) {
    if (bed[i]) top = std::max(top, p.position_m[i].z() + p.radius_m[i]);
  }
  return top;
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

// The knobs a run used, in one line, for listings and records: beside a preset's name, which alone
// does not say what a knob set by hand, or another revision of the table, changed.
std::string knobs_label(const Fidelity& f, bool adaptive, double crossing_fraction) {
  std::string step = f.time_step_override_s > 0.0 ? "fixed step " + three_digits(f.time_step_override_s) + " s"
                     : adaptive                   ? "adaptive step, crossing " + three_digits(crossing_fraction) + " delta_C"
                                                  : "fixed step";
  return "lambda " + three_digits(f.stiffness_reduction) + ", s " + three_digits(f.time_step_factor) + ", rest " +
         three_digits(f.rest_energy_fraction) + ", " + step +
         (f.sleep_bound > 0.0 ? ", sleep bound " + three_digits(f.sleep_bound) : std::string());
}

// One run has no statistical error of its own; the fidelity bound is the preset's measured one,
// and none is claimed once a knob is set by hand (docs/fidelity.md). The preset's bound was measured
// on slabs of 65-800 spheres; two trajectories of one seed (any change of step or stiffness makes
// one) end in beds that differ by about the seed scatter the slab's count predicts, which on a small
// slab exceeds it (0.022 and 0.031 on 400-sphere beds, docs/fidelity.md), so the φ bound stated is
// never below that scatter (`phi_count_error`).
json uncertainty_json(const Fidelity& f, const Measurability& bed, bool measured, const contact::ModelFlags& roles) {
  json fidelity = {{"preset", f.preset}, {"applies", f.knobs_from_preset}};
  if (roles.adhesion && roles.normal != contact::roles::Jkr::kName) {
    // The presets' bounds were measured on JKR beds; a bed of another law has none until one is measured.
    fidelity["phi"] = nullptr;
    fidelity["z_mean"] = nullptr;
    fidelity["basis"] = "normal law " + roles.normal + ": the presets' bounds were measured with JKR contacts, none is "
                        "stated for this law (docs/physics.md (2.11))";
  } else if (f.knobs_from_preset) {
    const ErrorBound bound = preset_error_bound(f.preset);
    fidelity["phi"] = bound.phi;
    fidelity["z_mean"] = bound.z_mean;
    fidelity["basis"] = "largest |dphi| and |dZ| of this preset against the reference on the same seeds: 100-sphere "
                        "beds at r_p 1-5 um, Ad 0.3-30, and 1000-sphere beds across e 0.3-0.7, E 1e8-1e10 Pa, "
                        "Ad 0.3-96 (docs/fidelity.md)";
    if (measured && bed.phi_count_error > bound.phi) {
      fidelity["phi"] = bed.phi_count_error;
      fidelity["basis"] = fidelity["basis"].get<std::string>() +
                          "; phi widened to the seed scatter this slab's sphere count predicts, the least two "
                          "trajectories of one seed differ by on a slab this small";
    }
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

void write_snapshot(const std::string& path, const Simulation& sim, const Geometry& col,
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
  // Ad = w / (2 ρ U0² r_p), docs/physics.md (1), with the material as given (not reduced).
  const double ad = d["adhesion_number"];
  return std::sqrt(p.material.work_of_adhesion_J_m2 / (2.0 * p.material.density_kg_m3 * ad * p.radius_m));
}

double adhesion_number(const SceneParams& p, double speed_m_s) {
  return p.material.work_of_adhesion_J_m2 / (2.0 * p.material.density_kg_m3 * speed_m_s * speed_m_s * p.radius_m);
}

double deposition_impact_speed(const json& spec, const SceneParams& p) {
  const double u0 = deposition_velocity(spec, p);
  const Geometry geo = geometry_of(spec, p, u0);
  const double g = p.gravity ? kGravity_m_s2 : 0.0;
  return std::sqrt(u0 * u0 + 2.0 * g * geo.fall_height_m());
}

double predicted_gravity_effect(double u0_m_s, double fall_height_m, bool gravity) {
  if (!gravity) return 0.0;
  return std::sqrt(1.0 + 2.0 * kGravity_m_s2 * fall_height_m / (u0_m_s * u0_m_s)) - 1.0;
}

DepositionPlan plan_deposition(const json& spec, const Preflight& pre) {
  DepositionPlan plan;
  plan.velocity_m_s = deposition_velocity(spec, pre.params);
  const Geometry geo = geometry_of(spec, pre.params, plan.velocity_m_s);
  plan.particle_count = spec["particles"]["count"].get<std::size_t>();
  plan.inlet = geo.inlet;
  plan.fall_height_m = geo.fall_height_m();
  plan.column_top_m = geo.inlet ? 0.0 : geo.base_m + geo.height_m;
  plan.arrival_rate_per_s = geo.rate_per_s;
  plan.inlet_volume_fraction = geo.inlet_volume_fraction;
  plan.insertion_time_s = geo.inlet ? static_cast<double>(plan.particle_count - 1) / geo.rate_per_s : 0.0;
  const double g = pre.params.gravity ? kGravity_m_s2 : 0.0;
  const double u0 = plan.velocity_m_s, h = plan.fall_height_m;
  plan.fall_time_s = g > 0.0 ? (std::sqrt(u0 * u0 + 2.0 * g * h) - u0) / g : h / u0;
  plan.structure_window_s = kStructureWindowRadii * pre.params.radius_m / u0;
  plan.structure_quiet_windows = kStructureQuietWindows;
  plan.gravity_effect_predicted = predicted_gravity_effect(u0, h, pre.params.gravity);
  plan.froude = pre.params.gravity ? u0 / std::sqrt(kGravity_m_s2 * h) : std::numeric_limits<double>::infinity();
  const TimeStep& t = pre.time_step;
  const double contact_time = std::max(t.hertz_s, std::isfinite(t.neck_period_s) ? t.neck_period_s : 0.0);
  const json& d = spec["deposition"];
  // Default cap: the arrivals, three falls, kCapContactTimes of ringing, for the stop rule by
  // structure ten of its windows and, for a bed without adhesion under gravity, kCapGravityTimes.
  plan.held_by_gravity_alone = g > 0.0 && !pre.model.flags.adhesion;
  const double settle_s = kCapContactTimes * contact_time + 10.0 * plan.structure_window_s +
                          (plan.held_by_gravity_alone ? kCapGravityTimes * std::sqrt(pre.params.radius_m / g) : 0.0);
  plan.sim_time_cap_s = d.contains("max_sim_time_s") ? d["max_sim_time_s"].get<double>()
                                                      : plan.insertion_time_s + 3.0 * h / u0 + settle_s;
  return plan;
}

std::vector<std::string> deposition_warnings(const DepositionPlan& plan) {
  std::vector<std::string> w;
  if (plan.gravity_effect_predicted > kGravityEffectLimit) {
    w.push_back("gravity: over the fall of " + three_digits(plan.fall_height_m) + " m a sphere lands about " +
                three_digits(100.0 * plan.gravity_effect_predicted) + " % faster than U0 (Fr = " +
                three_digits(plan.froude) + "), above the paper's 3 %: the effective Ad is lower than the nominal one; " +
                (plan.inlet ? "lower deposition.inlet_height_radii (min 4), raise U0, or set model.gravity false"
                            : "use deposition.insertion \"inlet\" (a fall of H, not of the column), raise U0, or set "
                              "model.gravity false"));
  }
  return w;
}

namespace {

// Sleeping islands from the bound b: at rest below b U0 for kSleepHoldRadii r_p / U0, with a net
// force below b times the contacts' force scale: the pull-off force F_C under adhesion (what makes
// or breaks a neck), at least the force m U0 / hold that stops an arrival over the hold time. A
// load that small moves a sphere held by stiff contacts by about b δ_C, far below what opens one.
SimulationSetup::Sleep sleep_setup(double bound, double u0, double r, double mass_kg, const contact::ContactModel& m) {
  SimulationSetup::Sleep s;
  if (!(bound > 0.0)) return s;
  s.rest_speed_m_s = bound * u0;
  s.hold_s = kSleepHoldRadii * r / u0;
  const double pull_off = m.sphere.adhesive.pull_off_force_N;  // 0 without adhesion
  s.rest_force_N = bound * std::max(pull_off, mass_kg * u0 / s.hold_s);
  s.wake_force_N = s.rest_force_N;  // one bound: a load that could not have put it to sleep wakes it
  s.island_cell_m = kIslandCellRadii * r;
  return s;
}

// The deposition's simulation: the spheres of a column, or the first of an inlet's (a Simulation
// needs one sphere to size its list), under the lid.
Simulation make_simulation(const Geometry& geo, const SceneParams& p, const Preflight& pre, int threads, double u0,
                           std::size_t n, Inlet& inlet) {
  const double r = p.radius_m;
  Particles particles;
  std::vector<Vec3> start = geo.inlet ? inlet.take_due(0.0, geo.inlet_height_m + r, {}, Box{geo.box_side_m})
                                      : insert_column(n, r, {geo.box_side_m, geo.base_m, geo.height_m}, p.seed);
  for (const Vec3& x : start) particles.add(x, Vec3(0, 0, -u0), r, p.material.density_kg_m3);
  SimulationSetup setup;
  setup.model = pre.model;
  setup.time_step_s = pre.time_step.dt_s;
  setup.max_time_step_s = pre.time_step.adaptive_max_s;
  setup.resolution_fraction = pre.time_step.resolution_fraction;
  setup.gravity_m_s2 = p.gravity ? Vec3(0, 0, -kGravity_m_s2) : Vec3::Zero();
  setup.box = Box{geo.box_side_m};
  setup.threads = threads;
  setup.lid_m = (geo.inlet ? geo.inlet_height_m + r : geo.base_m + geo.height_m) + r;
  setup.ceiling_m = 2.0 * setup.lid_m + 10.0 * r;  // beyond the lid only a numerical blow-up goes
  const double mass_kg = p.material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  setup.sleep = sleep_setup(p.fidelity.sleep_bound, u0, r, mass_kg, pre.model);
  return Simulation(setup, std::move(particles));
}

}  // namespace

struct RestEnergy {
  double threshold_J;
  const char* basis;  // which bound set it, for the result
};

// The energy rule's threshold (docs/physics.md (4.5)): the preset's fraction of the arrivals'
// energy, or, for a bed without adhesion under gravity, the energy below which its spheres move by
// less than a fraction of the overlap their weight makes, where that is lower (Z is counted from
// overlaps, and those of a bed still ringing open and close).
RestEnergy rest_energy_of(const SimulationSetup& s, std::size_t count, double sphere_mass_kg, double fraction_bound_J) {
  const double g = s.gravity_m_s2.norm();
  if (s.model.flags.adhesion || g == 0.0) return {fraction_bound_J, "rest_energy_fraction"};
  const double weight_bound_J = static_cast<double>(count) *
      weight_rest_energy_J(s.model.sphere.hertz, s.model.sphere.geometry.mass_kg, sphere_mass_kg, g);
  if (weight_bound_J < fraction_bound_J) return {weight_bound_J, "weight_overlap"};
  return {fraction_bound_J, "rest_energy_fraction"};
}

RunOutcome run_deposition(const json& spec, const Preflight& pre, const RunControl& control) {
  const SceneParams& p = pre.params;
  const double r = p.radius_m;
  const DepositionPlan plan = plan_deposition(spec, pre);
  const double u0 = plan.velocity_m_s;
  const Geometry geo = geometry_of(spec, p, u0);
  const std::size_t n = plan.particle_count;
  const bool checkpointing = !control.checkpoint.path.empty();
  if (checkpointing || !control.resume_path.empty()) {
    if (std::string why = checkpoint_refusal(spec); !why.empty()) return {RunStatus::failed, json::object(), why};
  }
  // A resumed run continues on the thread count that wrote its checkpoint: the force sums are
  // bit-identical per count only.
  std::optional<DepositionState> saved;
  ResumeInfo resume;
  if (!control.resume_path.empty()) {
    try {
      saved = read_deposition_checkpoint(control.resume_path, spec, r, p.material.density_kg_m3, resume);
    } catch (const std::exception& e) {
      return {RunStatus::failed, json::object(), e.what()};
    }
  }
  const int threads = saved ? saved->engine.threads : control.threads;
  Inlet inlet(geo.inlet ? n : 0, geo.inlet ? geo.rate_per_s : 1.0, r, geo.box_side_m, p.seed);
  Simulation sim = make_simulation(geo, p, pre, threads, u0, n, inlet);

  const double cap_s = plan.sim_time_cap_s;
  const double mass = sim.particles().mass_kg.front();
  const double reference_energy = static_cast<double>(n) * 0.5 * mass * u0 * u0;
  const RestEnergy rest = rest_energy_of(sim.setup(), n, mass, p.fidelity.rest_energy_fraction * reference_energy);
  const double rest_energy = rest.threshold_J;
  // The rule's step: the finest an adaptive step takes, the step of a fixed one.
  const double dt = pre.time_step.dt_s;
  const auto window_steps = std::max<std::uint64_t>(kSettleCheckInterval, static_cast<std::uint64_t>(std::ceil(plan.structure_window_s / dt)));
  StructureWatch structure(static_cast<double>(window_steps) * dt, r, reference_energy);
  ImpactLog impacts(u0, sim.setup().gravity_m_s2);

  Heartbeat heartbeat(control);
  // The live ETA's basis: the spheres stepped so far against the dry-run estimate's particle-steps.
  const double expected_particle_steps = estimate_cost(spec, pre, control.threads).particle_steps;
  double particle_steps = 0.0;
  auto beat = [&] {
    const double work = expected_particle_steps > 0.0 ? particle_steps / expected_particle_steps : -1.0;
    return heartbeat.beat(sim.steps(), sim.time_s(), deposited_fraction(sim, n), sim.kinetic_energy_J(), work, particle_steps);
  };
  auto coasted_s = [&] { return sim.coasted_time_s(); };
  const double total_time_bound_s = kCoastTimeFactor * cap_s;
  double lid = sim.setup().lid_m, inlet_z = geo.inlet_height_m + r;
  std::uint64_t flights = 0;
  double next_window_s = 0.0;
  std::string settled_by;
  std::size_t flyers_at_stop = 0;  // spheres in flight above the bed when the structure rule last looked
  bool cancelled = false;
  if (saved) {
    try {
      sim.restore_state(std::move(saved->engine));
      inlet.restore_state(saved->inlet);
      const std::size_t expected = geo.inlet ? inlet.inserted() : n;
      if (sim.particles().size() != expected)
        throw std::invalid_argument("restart state: " + std::to_string(sim.particles().size()) + " spheres in the box, the " +
                                    (geo.inlet ? "inlet took " : "column holds ") + std::to_string(expected));
    } catch (const std::invalid_argument& e) {
      return {RunStatus::failed, json::object(), "checkpoint '" + control.resume_path + "' refused: " + e.what()};
    }
    impacts.restore(saved->impacts);
    structure.restore(saved->structure);
    const DepositionLoopState& loop = saved->loop;
    lid = loop.lid_m, inlet_z = loop.inlet_z_m, next_window_s = loop.next_window_s;
    particle_steps = loop.particle_steps, flights = loop.flights, flyers_at_stop = loop.flyers_at_stop;
  }
  // Restart files (scene/checkpoint.hpp): written between two iterations of the loop, so that the
  // loop taken up from one is the loop that was interrupted; every interval of wall time, when
  // the test hook asks, and at the cap. A write that fails leaves the run going, with a warning.
  using Clock = std::chrono::steady_clock;
  auto last_checkpoint = Clock::now();
  std::uint64_t checkpoints_written = 0;
  std::string checkpoint_failure;
  auto save_checkpoint = [&] {
    last_checkpoint = Clock::now();
    try {
      const DepositionState state{sim.save_state(), inlet.save_state(),
                                  {lid, inlet_z, next_window_s, particle_steps, flights, flyers_at_stop},
                                  impacts.save(), structure.save()};
      write_deposition_checkpoint(control.checkpoint.path, state, spec);
    } catch (const std::exception& e) {
      if (checkpoint_failure.empty()) checkpoint_failure = e.what();
      return;
    }
    ++checkpoints_written;
    if (control.checkpoint.written) control.checkpoint.written(control.checkpoint.path, sim.steps(), sim.time_s());
  };
  const auto checkpoint_interval = std::chrono::duration<double>(control.checkpoint.interval_s);
  auto checkpoint_due = [&] {
    if (!checkpointing) return false;
    if (control.checkpoint.due && control.checkpoint.due(sim.steps())) return true;
    return control.checkpoint.interval_s > 0.0 && Clock::now() - last_checkpoint >= checkpoint_interval;
  };
  auto insert_due = [&] {
    if (inlet.remaining() == 0 || sim.time_s() < inlet.next_arrival_s()) return;
    const std::size_t first = sim.particles().size();
    sim.add_spheres(inlet.take_due(sim.time_s(), inlet_z, sim.particles().position_m, sim.setup().box), Vec3(0, 0, -u0), r,
                    p.material.density_kg_m3);
    impacts.inserted(sim, first);
  };
  while (sim.ok() && sim.time_s() - coasted_s() < cap_s && sim.time_s() < total_time_bound_s) {
    insert_due();
    sim.step();
    particle_steps += static_cast<double>(sim.particles().size());
    if (sim.steps() % kSettleCheckInterval == 0) {
      const auto bed = in_bed(sim);
      impacts.update(sim, touching_spheres(sim));
      if (geo.inlet) {
        // The inlet rides the bed's surface at H above it; the lid follows, never down.
        inlet_z = std::max(inlet_z, bed_surface_m(sim, bed) + geo.inlet_height_m);
        if (inlet_z + 2.0 * r > lid) {
          lid = inlet_z + 2.0 * r;
          sim.set_lid(lid, 2.0 * lid + 10.0 * r);
        }
      }
      const bool all_in = inlet.remaining() == 0;
      if (all_in && settled(sim, rest_energy, bed)) {
        settled_by = "kinetic_energy";
        break;
      }
      if (all_in && sim.time_s() >= next_window_s) {
        const StructureWatchable watch = structure_watchable(bed, sim.particles().position_m,
                                                             analysis::bed_top_m(sim.particles().position_m, 0.95), kMaxFlyers);
        if (watch.watchable) {
          // Half a step short of a whole window, so a fixed step meets it at the same step every time.
          next_window_s = sim.time_s() + structure.window_s() - 0.5 * sim.time_step_s();
          flyers_at_stop = watch.flyers;
          if (structure.observe(sim)) {
            settled_by = "structure";
            break;
          }
        }
      }
      double clear_height = 0.0;
      const auto flyers = p.fidelity.coast_flights ? flyers_over_resting_bed(sim, bed, rest_energy, r, clear_height)
                                                   : std::vector<std::uint32_t>{};
      for (bool clear = !flyers.empty(), first = true; clear && !cancelled; first = false) {
        const double step_s = sim.time_step_s();
        const auto left = static_cast<std::uint64_t>(std::max(0.0, (total_time_bound_s - sim.time_s()) / step_s));
        // A coast ends at the next arrival, which is inserted by stepping.
        const double to_arrival = inlet.next_arrival_s() - sim.time_s();
        const auto until_arrival = std::isfinite(to_arrival) ? static_cast<std::uint64_t>(std::max(0.0, to_arrival / step_s)) : left;
        const std::uint64_t chunk = std::min({kCoastChunkSteps, left, until_arrival});
        const std::uint64_t taken = chunk > 0 ? sim.coast(flyers, chunk, clear_height, kCoastClearRadii * r) : 0;
        if (first && taken > 0) ++flights;
        clear = taken == chunk && chunk > 0 && chunk != until_arrival;
        cancelled = !beat();
      }
      if (!flyers.empty()) impacts.update(sim, touching_spheres(sim));
    }
    if (sim.steps() % 500 == 0) cancelled = cancelled || !beat();
    if (cancelled) return {RunStatus::cancelled, {{"steps", sim.steps()}, {"sim_time_s", sim.time_s()}}, "cancelled"};
    if (sim.ok() && checkpoint_due()) save_checkpoint();  // a failed step is the run's end, not a state to resume
  }
  // Stopped by the cap (or the time bound): the last state, from which a larger cap continues.
  if (checkpointing && settled_by.empty() && sim.ok()) save_checkpoint();

  RunOutcome out;
  json& res = out.result;
  const double wall = heartbeat.wall_time_s();
  const double w = p.material.work_of_adhesion_J_m2;
  // The requested Ad itself when given (recomputing it from U0 would not round-trip exactly).
  const json& dep = spec["deposition"];
  res["ad"] = dep.contains("adhesion_number") ? dep["adhesion_number"].get<double>() : adhesion_number(p, u0);
  res["velocity_m_s"] = u0;
  res["insertion"] = geo.inlet ? "inlet" : "column";
  res["gravity"] = p.gravity;
  res["fall_height_m"] = geo.fall_height_m();
  res["froude"] = std::isfinite(plan.froude) ? json(plan.froude) : json(nullptr);
  const auto [impact_mean, impact_count] = impacts.mean();
  const double gravity_effect = impact_mean / u0 - 1.0;
  res["impact_speed_mean_m_s"] = std::isfinite(impact_mean) ? json(impact_mean) : json(nullptr);
  res["impacts_measured"] = impact_count;
  res["gravity_effect"] = std::isfinite(gravity_effect) ? json(gravity_effect) : json(nullptr);
  res["gravity_effect_predicted"] = plan.gravity_effect_predicted;
  res["ad_effective"] = std::isfinite(impact_mean) && w > 0.0 ? json(adhesion_number(p, impact_mean)) : json(nullptr);
  if (std::isfinite(gravity_effect) && gravity_effect > kGravityEffectLimit) {
    res["scene_warnings"].push_back("gravity: the mean impact speed was " + three_digits(100.0 * gravity_effect) +
                                    " % above U0 (measured over " + std::to_string(impact_count) +
                                    " first impacts), above the paper's 3 %: the bed was made at Ad_effective = " +
                                    three_digits(res["ad_effective"].is_number() ? res["ad_effective"].get<double>() : 0.0) +
                                    ", not the nominal Ad");
  }
  res["radius_um"] = r * 1e6;
  res["work_of_adhesion_mJ_m2"] = w * 1e3;
  res["particle_count"] = n;
  res["particles_inserted"] = sim.particles().size();
  res["box_side_m"] = geo.box_side_m;
  if (geo.inlet) {
    res["inlet"] = {{"height_m", geo.inlet_height_m},
                    {"arrival_rate_per_s", geo.rate_per_s},
                    {"volume_fraction", geo.inlet_volume_fraction},
                    {"insertion_time_s", plan.insertion_time_s},
                    {"final_inlet_height_m", inlet_z},
                    {"deferred_insertions", inlet.deferred_insertions()}};
  } else {
    res["column_height_m"] = geo.height_m;
  }
  res["steps"] = sim.steps();
  res["sim_time_s"] = sim.time_s();
  res["sim_time_cap_s"] = cap_s;
  // Coasted steps move a few spheres only; the rate counts the steps of the whole bed.
  const auto stepped = static_cast<double>(sim.steps() - sim.coasted_steps());
  res["particle_steps_per_s"] = wall > 0 ? stepped * static_cast<double>(sim.particles().size()) / wall : 0.0;
  res["coasting"] = {{"enabled", p.fidelity.coast_flights},
                     {"flights", flights},
                     {"steps", sim.coasted_steps()},
                     {"sim_time_s", coasted_s()}};
  if (sim.adaptive()) {
    const TimeStepTally& ts = sim.time_step_tally();
    res["adaptive_time_step"] = {{"finest_s", ts.min_s},
                                 {"coarsest_s", ts.max_s},
                                 {"mean_stepped_s", stepped > 0 ? (sim.time_s() - coasted_s()) / stepped : 0.0},
                                 {"changes", ts.changes},
                                 {"steps_wanting_finer", ts.steps_at_floor_needing_less},
                                 {"crossing_fraction", sim.setup().resolution_fraction}};
  }
  if (sim.sleeping_enabled()) {
    const SleepTally& st = sim.sleep_tally();
    res["sleeping"] = {{"bound", p.fidelity.sleep_bound},
                       {"sphere_steps_skipped", st.sphere_steps_skipped},
                       {"sphere_steps_skipped_fraction",
                        particle_steps > 0 ? static_cast<double>(st.sphere_steps_skipped) / particle_steps : 0.0},
                       {"islands_slept", st.islands_slept},
                       {"wake_ups", st.wake_ups},
                       {"wake_ups_by_contact", st.woken_by_contact},
                       {"spheres_woken", st.spheres_woken},
                       {"asleep_at_end", sim.sleeper_count()}};
  }
  res["neighbor_builds"] = sim.neighbor_builds();
  res["threads"] = threads;
  if (saved) {
    res["resumed"] = {{"sim_time_s", resume.sim_time_s}, {"steps", resume.steps}, {"cap_changed", resume.cap_changed}};
  }
  if (checkpointing) res["checkpoints_written"] = checkpoints_written;
  if (!checkpoint_failure.empty()) res["scene_warnings"].push_back("checkpoint not written: " + checkpoint_failure);
  res["lid_height_m"] = sim.setup().lid_m;
  res["lid_reflections"] = sim.lid_reflections();
  res["kinetic_energy_J"] = sim.kinetic_energy_J();
  res["rest_energy_threshold_J"] = rest_energy;
  res["rest_energy_basis"] = rest.basis;
  res["settled"] = !settled_by.empty();
  res["settled_by"] = settled_by.empty() ? json(nullptr) : json(settled_by);
  const StructureReading& sr = structure.reading();
  auto number = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  res["structure"] = {{"window_s", structure.window_s()},
                      {"quiet_windows", sr.quiet_windows},
                      {"quiet_windows_needed", kStructureQuietWindows},
                      {"max_move_radii", number(sr.max_move_radii)},
                      {"phi_change", number(sr.phi_change)},
                      {"phi_change_bound", kStructureMaxPhiChange},
                      {"contact_change_per_sphere", number(sr.contact_change_per_sphere)},
                      {"contact_change_per_sphere_bound", kStructureMaxContactChange},
                      {"kinetic_energy_fraction", number(sr.energy_fraction)},
                      {"kinetic_energy_fraction_bound", kStructureEnergyFraction},
                      {"flyers_above_bed", flyers_at_stop},
                      {"flyers_above_bed_max", kMaxFlyers}};
  if (!sim.ok()) {
    out.status = RunStatus::failed;
    out.error = sim.failure();
    return out;
  }
  // Spheres not joined to the floor when the run ended: in flight, or loose in a pocket of the bed.
  const auto bed_at_end = in_bed(sim);
  const auto outside_bed = static_cast<std::size_t>(std::count(bed_at_end.begin(), bed_at_end.end(), std::uint8_t{0}));
  res["spheres_outside_bed"] = outside_bed;
  if (settled_by.empty()) {
    res["settled_reason"] = sim.time_s() >= total_time_bound_s
                                ? "a sphere in flight had not landed within " + three_digits(kCoastTimeFactor) +
                                      " times the simulated-time cap; φ and Z are of an unsettled bed"
                            : inlet.remaining() > 0
                                ? "simulated-time cap reached with " + std::to_string(inlet.remaining()) +
                                      " spheres still to enter; φ and Z are of an unfinished bed"
                                : "simulated-time cap reached before the bed came to rest (by its kinetic energy or its "
                                  "structure), with " + std::to_string(outside_bed) + " of " + std::to_string(n) +
                                      " spheres not yet in the bed; φ and Z are of an unsettled bed (deposition."
                                      "max_sim_time_s runs it on)";
  }

  std::vector<std::array<std::uint32_t, 2>> contacts;
  for (const auto& pair : sim.bonded_pairs()) contacts.push_back({pair.i, pair.j});
  analysis::PackingView view{sim.particles().position_m, r, geo.box_side_m, contacts};
  const analysis::PackingResult packing = analysis::analyse_packing(view);
  res.update(packing_json(packing));
  // A thin or tenuous bed gives numbers, not a measurement: flagged, with the reason (physics.md (5.1)).
  const Measurability bed = judge_measured_bed(packing, preset_error_bound(p.fidelity.preset));
  res["analysis_valid"] = bed.valid;
  res["analysis_reason"] = bed.reason;
  res["phi_count_error"] = packing.valid ? json(bed.phi_count_error) : json(nullptr);
  res["z_count_error"] = packing.valid ? json(bed.z_count_error) : json(nullptr);
  res["uncertainty"] = uncertainty_json(p.fidelity, bed, packing.valid, p.roles);
  res["phi_fidelity_bound"] = res["uncertainty"]["fidelity"]["phi"];  // scalar copies for listings and CSV
  res["z_fidelity_bound"] = res["uncertainty"]["fidelity"]["z_mean"];
  res["preset_revision"] = kPresetRevision;
  res["fidelity_knobs_from_preset"] = p.fidelity.knobs_from_preset;
  res["fidelity_knobs"] = knobs_label(p.fidelity, sim.adaptive(), sim.setup().resolution_fraction);
  if (!control.snapshot_path.empty()) {
    write_snapshot(control.snapshot_path, sim, geo, contacts, spec, res);
    res["snapshot"] = control.snapshot_path;
  }
  out.status = RunStatus::succeeded;
  return out;
}

}  // namespace adh::scene
