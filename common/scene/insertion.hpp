#pragma once
// How a deposition's spheres enter the box (docs/physics-notes.md, "Deposition"): all at once from
// a random column (insert_column), or one by one through an inlet plane above the bed (Inlet).
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "core/box.hpp"

#include "core/vec.hpp"

namespace adh::scene {

struct ColumnGeometry {
  double box_side_m;
  double base_m;    // lowest insertion height of a centre
  double height_m;  // column height
};

// n centres of spheres of radius r, none closer than 2r (periodic in x and y); throws
// std::runtime_error when the column is too dense to hold them.
std::vector<Vec3> insert_column(std::size_t n, double r, const ColumnGeometry& col, std::uint64_t seed);

// The inlet of the paper's protocol: sphere k (k = 0 .. count-1) is due at k / rate and enters at
// the inlet height at a random horizontal position, clear of every sphere already in the box
// (none may be inserted overlapping another). When every one of kInletTries random spots is taken
// it waits for the next call, and the delay is counted.
class Inlet {
 public:
  static constexpr int kInletTries = 64;

  Inlet(std::size_t count, double rate_per_s, double radius_m, double box_side_m, std::uint64_t seed);

  std::size_t remaining() const noexcept { return count_ - inserted_; }
  std::size_t inserted() const noexcept { return inserted_; }
  double next_arrival_s() const noexcept {
    return remaining() > 0 ? static_cast<double>(inserted_) / rate_per_s_ : std::numeric_limits<double>::infinity();
  }
  // The centres of the spheres due by `time_s` that fit at height `inlet_z_m` among `existing`.
  std::vector<Vec3> take_due(double time_s, double inlet_z_m, std::span<const Vec3> existing, const Box& box);
  std::uint64_t deferred_insertions() const noexcept { return deferred_; }

  // What the inlet carries between calls, for a restart file: the spheres taken, the deferrals and
  // the random stream (its standard text form, which holds the engine's whole state).
  struct State {
    std::uint64_t inserted = 0, deferred = 0;
    std::string rng;
  };
  State save_state() const;
  // Throws std::invalid_argument when the state does not fit this inlet (more spheres than it
  // has, a random stream that does not parse).
  void restore_state(const State& state);

 private:
  std::size_t count_;
  double rate_per_s_;
  double radius_m_;
  double box_side_m_;
  std::mt19937_64 rng_;
  std::size_t inserted_ = 0;
  std::uint64_t deferred_ = 0;
};

}  // namespace adh::scene
