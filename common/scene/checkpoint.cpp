#include "scene/checkpoint.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "api/job_spec.hpp"
#include "json/strict_json.hpp"
#include "scene/scene_params.hpp"
#include "snapshot/checkpoint.hpp"

namespace adh::scene {

using nlohmann::json;

namespace {

constexpr const char* kCapPointer = "/deposition/max_sim_time_s";
constexpr std::uint64_t kMaxThreads = 1024;  // a hostile file must not start a team of millions
// A history's fields, each its own array (one array of all nine would pass the snapshot module's
// per-dataset limit on a 200 000-sphere bed's two million pairs): ξ_s, ξ_R, θ_t, the JKR root, its trend.
constexpr std::size_t kHistoryDoubles = 9;
constexpr const char* kHistoryFields[kHistoryDoubles] = {"sliding_x_m", "sliding_y_m", "sliding_z_m", "rolling_x_m", "rolling_y_m",
                                                         "rolling_z_m", "twist_rad",   "jkr_root",    "jkr_root_trend"};

[[noreturn]] void refuse(const std::string& what) { throw std::runtime_error(what); }

// ---- writing ------------------------------------------------------------------------------------

struct Packer {
  snapshot::Checkpoint& c;
  void real(const std::string& name, double x) { c.reals[name] = {x}; }
  void integer(const std::string& name, std::uint64_t x) { c.integers[name] = {x}; }
  void reals(const std::string& name, std::vector<double> v) { c.reals[name] = std::move(v); }
  void vectors(const std::string& name, const std::vector<Vec3>& v) {
    std::vector<double>& out = c.reals[name];
    out.reserve(3 * v.size());
    for (const Vec3& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  }
  template <class T>
  void integers(const std::string& name, const std::vector<T>& v) {
    c.integers[name].assign(v.begin(), v.end());
  }
  void histories(const std::string& name, const std::vector<contact::ContactHistory>& v) {
    for (std::size_t f = 0; f < kHistoryDoubles; ++f) {
      std::vector<double>& out = c.reals[name + "_" + kHistoryFields[f]];
      out.reserve(v.size());
      for (const auto& h : v) {
        const double fields[kHistoryDoubles] = {h.sliding_m.x(), h.sliding_m.y(), h.sliding_m.z(), h.rolling_m.x(), h.rolling_m.y(),
                                                h.rolling_m.z(), h.twist_rad,     h.jkr_root,      h.jkr_root_trend};
        out.push_back(fields[f]);
      }
    }
  }
};

void pack_engine(Packer& put, const EngineState& e) {
  const Particles& p = e.particles;
  put.vectors("position_m", p.position_m);
  put.vectors("velocity_m_s", p.velocity_m_s);
  put.vectors("spin_rad_s", p.spin_rad_s);
  put.vectors("force_N", p.force_N);
  put.vectors("torque_Nm", p.torque_Nm);
  put.integers("driven", p.driven);
  std::vector<std::uint64_t> first, second;
  for (const auto& q : e.pairs) first.push_back(q.i), second.push_back(q.j);
  put.integers("pair_i", first);
  put.integers("pair_j", second);
  put.integers("pair_bonded", e.pair_bonded);
  put.histories("pair_history", e.pair_history);
  std::vector<std::uint8_t> floor_bonded;
  std::vector<contact::ContactHistory> floor_history;
  for (const auto& r : e.floor_history) floor_bonded.push_back(r.bonded ? 1 : 0), floor_history.push_back(r.history);
  put.integers("floor_bonded", floor_bonded);
  put.histories("floor_history", floor_history);
  put.vectors("moved_since_build_m", e.moved_since_build_m);
  put.integers("near_floor", e.near_floor);
  put.integer("neighbor_builds", e.neighbor_builds);
  put.integer("rung", e.rung);
  put.real("time_step_s", e.time_step_s);
  put.real("near_pair_m", e.near_pair_m);
  put.reals("time_step_tally_s", {e.tally.min_s, e.tally.max_s});
  put.integers("time_step_tally_counts", std::vector<std::uint64_t>{e.tally.changes, e.tally.steps_at_floor_needing_less});
  put.real("time_s", e.time_s);
  put.integer("steps", e.steps);
  put.integer("lid_reflections", e.lid_reflections);
  put.integer("coasted_steps", e.coasted_steps);
  put.real("coasted_time_s", e.coasted_time_s);
  put.real("lid_m", e.lid_m);
  put.real("ceiling_m", e.ceiling_m);
  put.integer("threads", static_cast<std::uint64_t>(e.threads));
}

void pack_deposition(Packer& put, const DepositionState& s) {
  pack_engine(put, s.engine);
  put.integer("inlet_inserted", s.inlet.inserted);
  put.integer("inlet_deferred", s.inlet.deferred);
  put.c.texts["inlet_rng"] = s.inlet.rng;
  put.real("loop_lid_m", s.loop.lid_m);
  put.real("loop_inlet_z_m", s.loop.inlet_z_m);
  put.real("loop_next_window_s", s.loop.next_window_s);
  put.real("loop_particle_steps", s.loop.particle_steps);
  put.integer("loop_flights", s.loop.flights);
  put.integer("loop_flyers_at_stop", s.loop.flyers_at_stop);
  const ImpactLogState& im = s.impacts;
  put.integers("impact_seen", im.seen);
  put.reals("impact_free_speed_m_s", im.speed_m_s);
  put.reals("impact_free_vx_m_s", im.vx_m_s);
  put.reals("impact_free_vy_m_s", im.vy_m_s);
  put.reals("impact_free_energy_J_kg", im.energy_J_kg);
  put.reals("impact_speed_m_s", im.impact_speed_m_s);
  const StructureWatchState& st = s.structure;
  put.vectors("structure_reference_m", st.reference_m);
  put.integers("structure_contacts", st.contacts);
  put.reals("structure_reading", {st.phi, st.contact_change_per_sphere, st.phi_change, st.energy_fraction, st.max_move_radii});
  put.integer("structure_quiet_windows", st.quiet_windows);
}

// ---- reading ------------------------------------------------------------------------------------

constexpr std::size_t kAny = std::numeric_limits<std::size_t>::max();

struct Unpacker {
  const snapshot::Checkpoint& c;

  template <class Map>
  static const auto& find(const Map& map, const std::string& group, const std::string& name, std::size_t length) {
    const auto it = map.find(name);
    if (it == map.end()) refuse("missing array " + group + "/" + name);
    if (length != kAny && it->second.size() != length)
      refuse(group + "/" + name + " holds " + std::to_string(it->second.size()) + " values, expected " + std::to_string(length));
    return it->second;
  }
  // Doubles, finite; a NaN is allowed only where the state holds one (a reading not yet taken).
  const std::vector<double>& reals(const std::string& name, std::size_t length, bool nan_allowed = false) const {
    const auto& v = find(c.reals, "/real", name, length);
    for (double x : v)
      if (std::isinf(x) || (std::isnan(x) && !nan_allowed)) refuse("/real/" + name + " holds a value that is not finite");
    return v;
  }
  double real(const std::string& name, double lo = 0.0, double hi = std::numeric_limits<double>::max()) const {
    const double x = reals(name, 1).front();
    if (!(x >= lo && x <= hi)) refuse("/real/" + name + " = " + std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  const std::vector<std::uint64_t>& integers(const std::string& name, std::size_t length, std::uint64_t max_value) const {
    const auto& v = find(c.integers, "/integer", name, length);
    for (std::uint64_t x : v)
      if (x > max_value) refuse("/integer/" + name + " holds " + std::to_string(x) + ", above its bound " + std::to_string(max_value));
    return v;
  }
  std::uint64_t integer(const std::string& name, std::uint64_t max_value = std::numeric_limits<std::int64_t>::max()) const {
    return integers(name, 1, max_value).front();
  }
  template <class T>
  std::vector<T> narrow(const std::string& name, std::size_t length, std::uint64_t max_value) const {
    const auto& v = integers(name, length, max_value);
    return std::vector<T>(v.begin(), v.end());
  }
  std::vector<Vec3> vectors(const std::string& name, std::size_t count) const {
    const auto& v = reals(name, count == kAny ? kAny : 3 * count);
    if (v.size() % 3 != 0) refuse("/real/" + name + " is not a list of 3-vectors");
    std::vector<Vec3> out(v.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    return out;
  }
  std::vector<contact::ContactHistory> histories(const std::string& name, std::size_t count) const {
    const std::vector<double>* field[kHistoryDoubles];
    for (std::size_t f = 0; f < kHistoryDoubles; ++f) field[f] = &reals(name + "_" + kHistoryFields[f], count);
    std::vector<contact::ContactHistory> out(count);
    for (std::size_t k = 0; k < count; ++k) {
      auto at = [&](std::size_t f) { return (*field[f])[k]; };
      out[k].sliding_m = Vec3(at(0), at(1), at(2));
      out[k].rolling_m = Vec3(at(3), at(4), at(5));
      out[k].twist_rad = at(6), out[k].jkr_root = at(7), out[k].jkr_root_trend = at(8);
    }
    return out;
  }
};

// The spheres: positions give N (at least 1, at most the spec's count); radius, mass and inertia
// are the spec's, derived as the run derived them (Particles::add).
Particles unpack_particles(const Unpacker& get, std::size_t max_count, double radius_m, double density_kg_m3) {
  const std::vector<Vec3> position = get.vectors("position_m", kAny);
  const std::size_t n = position.size();
  if (n == 0 || n > max_count) refuse("it holds " + std::to_string(n) + " spheres, this job has 1 to " + std::to_string(max_count));
  const std::vector<Vec3> velocity = get.vectors("velocity_m_s", n);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) p.add(position[i], velocity[i], radius_m, density_kg_m3);
  p.spin_rad_s = get.vectors("spin_rad_s", n);
  p.force_N = get.vectors("force_N", n);
  p.torque_Nm = get.vectors("torque_Nm", n);
  p.driven = get.narrow<std::uint8_t>("driven", n, 1);
  return p;
}

EngineState unpack_engine(const Unpacker& get, std::size_t max_count, double radius_m, double density_kg_m3) {
  EngineState e;
  e.particles = unpack_particles(get, max_count, radius_m, density_kg_m3);
  const std::size_t n = e.particles.size();
  const auto& first = get.integers("pair_i", kAny, n - 1);
  const std::size_t np = first.size();
  const auto& second = get.integers("pair_j", np, n - 1);
  for (std::size_t k = 0; k < np; ++k)
    e.pairs.push_back({static_cast<std::uint32_t>(first[k]), static_cast<std::uint32_t>(second[k])});
  e.pair_bonded = get.narrow<std::uint8_t>("pair_bonded", np, 1);
  e.pair_history = get.histories("pair_history", np);
  const auto floor_bonded = get.narrow<std::uint8_t>("floor_bonded", n, 1);
  const auto floor_history = get.histories("floor_history", n);
  for (std::size_t i = 0; i < n; ++i) e.floor_history.push_back({floor_bonded[i] != 0, floor_history[i]});
  e.moved_since_build_m = get.vectors("moved_since_build_m", n);
  e.near_floor = get.narrow<std::uint32_t>("near_floor", kAny, n - 1);
  e.neighbor_builds = get.integer("neighbor_builds");
  e.rung = get.integer("rung", 1000);
  e.time_step_s = get.real("time_step_s", 0.0, 1.0);
  e.near_pair_m = get.real("near_pair_m");
  const auto& tally_s = get.reals("time_step_tally_s", 2);
  const auto& tally_n = get.integers("time_step_tally_counts", 2, std::numeric_limits<std::int64_t>::max());
  e.tally = {tally_s[0], tally_s[1], tally_n[0], tally_n[1]};
  e.time_s = get.real("time_s");
  e.steps = get.integer("steps");
  e.lid_reflections = get.integer("lid_reflections");
  e.coasted_steps = get.integer("coasted_steps");
  e.coasted_time_s = get.real("coasted_time_s");
  e.lid_m = get.real("lid_m");
  e.ceiling_m = get.real("ceiling_m");
  e.threads = static_cast<int>(get.integer("threads", kMaxThreads));
  if (e.threads < 1) refuse("/integer/threads is 0");
  return e;
}

DepositionState unpack_deposition(const Unpacker& get, std::size_t count, double radius_m, double density_kg_m3) {
  DepositionState s;
  s.engine = unpack_engine(get, count, radius_m, density_kg_m3);
  const std::size_t n = s.engine.particles.size();
  s.inlet.inserted = get.integer("inlet_inserted", count);
  s.inlet.deferred = get.integer("inlet_deferred");
  const auto rng = get.c.texts.find("inlet_rng");
  if (rng == get.c.texts.end()) refuse("missing /text/inlet_rng");
  s.inlet.rng = rng->second;
  s.loop.lid_m = get.real("loop_lid_m");
  s.loop.inlet_z_m = get.real("loop_inlet_z_m");
  s.loop.next_window_s = get.real("loop_next_window_s");
  s.loop.particle_steps = get.real("loop_particle_steps");
  s.loop.flights = get.integer("loop_flights");
  s.loop.flyers_at_stop = get.integer("loop_flyers_at_stop", count);
  ImpactLogState& im = s.impacts;
  im.seen = get.narrow<std::uint8_t>("impact_seen", kAny, 1);
  const std::size_t logged = im.seen.size();
  if (logged > n) refuse("the impact log holds " + std::to_string(logged) + " spheres of " + std::to_string(n));
  im.speed_m_s = get.reals("impact_free_speed_m_s", logged);
  im.vx_m_s = get.reals("impact_free_vx_m_s", logged);
  im.vy_m_s = get.reals("impact_free_vy_m_s", logged);
  im.energy_J_kg = get.reals("impact_free_energy_J_kg", logged);
  im.impact_speed_m_s = get.reals("impact_speed_m_s", logged);
  StructureWatchState& st = s.structure;
  st.reference_m = get.vectors("structure_reference_m", kAny);
  if (!st.reference_m.empty() && st.reference_m.size() != n) refuse("the structure watch's reference is not of every sphere");
  st.contacts = get.integers("structure_contacts", kAny, std::uint64_t{n} * n + n);
  const auto& reading = get.reals("structure_reading", 5, true);
  st.phi = reading[0], st.contact_change_per_sphere = reading[1], st.phi_change = reading[2];
  st.energy_fraction = reading[3], st.max_move_radii = reading[4];
  st.quiet_windows = get.integer("structure_quiet_windows", 1000);
  return s;
}

// The pointers at which two specs differ, in RFC 6902 order.
std::vector<std::string> differing_fields(const json& saved, const json& spec) {
  std::vector<std::string> out;
  for (const json& op : json::diff(saved, spec)) out.push_back(op.value("path", std::string("?")));
  return out;
}

// The header against this job: same format (checked by the reader), same code, same spec (its cap
// aside), a hash that is its spec's.
void check_identity(const snapshot::Checkpoint& c, const json& spec, ResumeInfo& info) {
  const std::string code(api::code_version());
  if (c.code_version != code)
    refuse("written by adhpack " + c.code_version + ", this is " + code + " (a run resumes only on the code that wrote it)");
  const json saved = json_io::read_json(c.job_spec, "its job spec");
  if (c.spec_hash != api::spec_hash(saved, c.code_version)) refuse("its spec hash does not match the spec it holds");
  const std::vector<std::string> fields = differing_fields(saved, spec);
  std::string list;
  bool cap_only = true;
  for (const auto& f : fields) {
    list += (list.empty() ? "" : ", ") + f;
    cap_only = cap_only && f == kCapPointer;
  }
  if (!cap_only)
    refuse("it belongs to another job (spec hash " + c.spec_hash.substr(0, 12) + "...): the specs differ at " + list +
           " (only " + kCapPointer + " may change on a resume)");
  info.cap_changed = !fields.empty();
}

}  // namespace

std::string checkpoint_refusal(const json& spec) {
  const SceneParams p = read_scene_params(spec);
  if (p.scene != "deposition") return "checkpoints: only a deposition is checkpointed (a " + p.scene + " runs in seconds)";
  if (!(p.fidelity.sleep_bound > 0.0)) return "";
  return "checkpoints: a run with sleeping islands (fidelity.sleep_bound = " + three_digits(p.fidelity.sleep_bound) +
         ") cannot be checkpointed or resumed: the islands' state is not saved in a restart file; set "
         "fidelity.sleep_bound 0 or run without --checkpoint and --resume";
}

void write_deposition_checkpoint(const std::string& path, const DepositionState& state, const json& spec) {
  snapshot::Checkpoint c;
  c.code_version = std::string(api::code_version());
  c.spec_hash = api::spec_hash(spec, c.code_version);
  c.job_spec = api::canonical_dump(spec);
  Packer put{c};
  pack_deposition(put, state);
  snapshot::write_checkpoint(c, path);
}

DepositionState read_deposition_checkpoint(const std::string& path, const json& spec, double radius_m,
                                           double density_kg_m3, ResumeInfo& info) {
  const snapshot::Checkpoint c = snapshot::read_checkpoint(path);  // names the file itself
  try {
    check_identity(c, spec, info);
    const std::size_t count = spec["particles"]["count"].get<std::size_t>();
    DepositionState s = unpack_deposition(Unpacker{c}, count, radius_m, density_kg_m3);
    info.sim_time_s = s.engine.time_s;
    info.steps = s.engine.steps;
    return s;
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path + "' refused: " + e.what());
  }
}

}  // namespace adh::scene
