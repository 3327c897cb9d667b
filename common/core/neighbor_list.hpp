#pragma once
// Verlet list built from a cell list: every pair closer than (2 r_max + skin), found in O(N).
// The owner rebuilds it once some particle has moved more than skin/2 since the last build, which
// keeps it valid in between (the standard Verlet-skin argument); Simulation sums each sphere's
// drift for that test.
#include <cstdint>
#include <span>
#include <vector>

#include "core/box.hpp"
#include "core/vec.hpp"

namespace adh {

struct NeighborPair {
  std::uint32_t i;  // i < j
  std::uint32_t j;
  friend bool operator<(const NeighborPair& a, const NeighborPair& b) noexcept {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  }
  friend bool operator==(const NeighborPair&, const NeighborPair&) = default;
};

class NeighborList {
 public:
  // cutoff_m: largest centre distance at which two particles can interact (2 r + neck stretch);
  // skin_m: extra margin that lets the list stay valid for several steps.
  NeighborList(double cutoff_m, double skin_m);

  // Rebuilds the pair list, sorted by (i, j) so that downstream loops are deterministic.
  void build(std::span<const Vec3> positions, const Box& box);

  const std::vector<NeighborPair>& pairs() const noexcept { return pairs_; }
  double list_radius_m() const noexcept { return cutoff_m_ + skin_m_; }
  double skin_m() const noexcept { return skin_m_; }
  std::uint64_t builds() const noexcept { return builds_; }
  // Puts back a list saved from build() (a restart file): the same pairs in the same order and the
  // build count, so a resumed run rebuilds at the same steps as the run it continues. The caller
  // checks the pairs (sorted, i < j < N).
  void restore(std::vector<NeighborPair> pairs, std::uint64_t builds) {
    pairs_ = std::move(pairs);
    builds_ = builds;
  }

 private:
  double cutoff_m_;
  double skin_m_;
  std::vector<NeighborPair> pairs_;
  std::uint64_t builds_ = 0;
  // Scratch of the cell list, kept between builds to avoid reallocation.
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_particles_;
  std::vector<std::uint32_t> particle_cell_;
};

}  // namespace adh
