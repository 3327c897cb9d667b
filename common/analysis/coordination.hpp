#pragma once
// Coordination number Z and its distribution P(z) over the slab spheres (docs/physics.md 5).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace adh::analysis {

// Bonded contacts of every sphere (contacts with any sphere count, in slab or not), or the
// reason the list breaks its contract (index out of range, i >= j, a pair listed twice).
struct ContactCounts {
  std::vector<std::uint32_t> per_sphere;
  std::optional<std::string> problem;
};
ContactCounts count_contacts(std::size_t n_spheres, std::span<const std::array<std::uint32_t, 2>> contacts);

struct CoordinationStats {
  double z_mean = 0.0;
  double z_mean_no_rattlers = 0.0;           // NaN when every selected sphere is a rattler
  std::vector<std::uint64_t> z_distribution;  // counts for z = 0..max
  std::size_t n_selected = 0;
  std::size_t n_rattlers = 0;                 // fewer than 2 contacts (docs/physics.md 5)
};
// Statistics over the spheres whose `selected` flag is set (the slab spheres).
CoordinationStats coordination(std::span<const std::uint32_t> per_sphere, std::span<const std::uint8_t> selected);

}  // namespace adh::analysis
