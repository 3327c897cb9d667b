#include "analysis/coordination.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace adh::analysis {
namespace {

std::optional<std::string> pair_problem(std::size_t n, const std::array<std::uint32_t, 2>& c, std::size_t k) {
  std::ostringstream why;
  if (c[0] >= n || c[1] >= n)
    why << "contact " << k << " (" << c[0] << ", " << c[1] << ") names a sphere beyond N = " << n;
  else if (c[0] >= c[1])
    why << "contact " << k << " (" << c[0] << ", " << c[1] << ") breaks the i < j contract";
  else
    return std::nullopt;
  return why.str();
}

// A pair listed twice would count double in Z; sorting a copy finds it in O(M log M).
std::optional<std::string> duplicate_problem(std::span<const std::array<std::uint32_t, 2>> contacts) {
  std::vector<std::array<std::uint32_t, 2>> sorted(contacts.begin(), contacts.end());
  std::sort(sorted.begin(), sorted.end());
  const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
  if (dup == sorted.end()) return std::nullopt;
  std::ostringstream why;
  why << "contact (" << (*dup)[0] << ", " << (*dup)[1] << ") is listed more than once";
  return why.str();
}

}  // namespace

ContactCounts count_contacts(std::size_t n_spheres, std::span<const std::array<std::uint32_t, 2>> contacts) {
  ContactCounts out;
  out.per_sphere.assign(n_spheres, 0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (auto why = pair_problem(n_spheres, contacts[k], k)) {
      out.problem = std::move(why);
      return out;
    }
    ++out.per_sphere[contacts[k][0]];
    ++out.per_sphere[contacts[k][1]];
  }
  out.problem = duplicate_problem(contacts);
  return out;
}

CoordinationStats coordination(std::span<const std::uint32_t> per_sphere, std::span<const std::uint8_t> selected) {
  CoordinationStats s;
  std::uint64_t sum_all = 0, sum_non_rattlers = 0;
  for (std::size_t i = 0; i < per_sphere.size(); ++i) {
    if (!selected[i]) continue;
    const std::uint32_t z = per_sphere[i];
    if (z >= s.z_distribution.size()) s.z_distribution.resize(z + 1, 0);
    ++s.z_distribution[z];
    ++s.n_selected;
    sum_all += z;
    if (z < 2) ++s.n_rattlers;
    else sum_non_rattlers += z;
  }
  const auto n = static_cast<double>(s.n_selected);
  const auto n_rigid = static_cast<double>(s.n_selected - s.n_rattlers);
  s.z_mean = s.n_selected ? static_cast<double>(sum_all) / n : std::nan("");
  s.z_mean_no_rattlers = n_rigid > 0 ? static_cast<double>(sum_non_rattlers) / n_rigid : std::nan("");
  return s;
}

}  // namespace adh::analysis
