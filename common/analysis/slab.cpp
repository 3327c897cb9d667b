#include "analysis/slab.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

namespace adh::analysis {

double bed_top_m(std::span<const Eigen::Vector3d> position_m, double quantile) {
  if (position_m.empty()) return std::nan("");
  std::vector<double> z(position_m.size());
  std::transform(position_m.begin(), position_m.end(), z.begin(), [](const auto& p) { return p.z(); });
  // ceil(q N) centres lie at or below the k-th smallest height (1-based k). The 1e-9 keeps a
  // product that should be whole (0.95 * 20) from rounding up past it.
  const auto n = z.size();
  auto k = static_cast<std::size_t>(std::ceil(quantile * static_cast<double>(n) - 1e-9));
  k = std::clamp<std::size_t>(k, 1, n);
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(k - 1), z.end());
  return z[k - 1];
}

double sphere_volume_between_m3(double centre_z_m, double radius_m, double z_lo_m, double z_hi_m) {
  // Integrate the disc area pi (r^2 - t^2) over t (height relative to the centre) inside both
  // the sphere and the slab; exact, so a plane through a sphere contributes its spherical cap.
  const double lo = std::max(z_lo_m - centre_z_m, -radius_m);
  const double hi = std::min(z_hi_m - centre_z_m, radius_m);
  if (hi <= lo) return 0.0;
  const double r2 = radius_m * radius_m;
  return std::numbers::pi * (r2 * (hi - lo) - (hi * hi * hi - lo * lo * lo) / 3.0);
}

double slab_volume_fraction(std::span<const Eigen::Vector3d> position_m, double radius_m,
                            double box_side_m, Slab slab) {
  double solid_m3 = 0.0;
  for (const auto& p : position_m)
    solid_m3 += sphere_volume_between_m3(p.z(), radius_m, slab.z_min_m, slab.z_max_m);
  return solid_m3 / (box_side_m * box_side_m * (slab.z_max_m - slab.z_min_m));
}

std::optional<std::string> slab_problem(Slab slab, std::size_t n_centres_inside) {
  std::ostringstream why;
  if (!(slab.z_max_m > slab.z_min_m)) {
    why << "slab is empty or inverted: [" << slab.z_min_m << ", " << slab.z_max_m
        << "] m; the bed is too thin for the 5 r_p margins of docs/physics.md (5)";
    return why.str();
  }
  if (n_centres_inside == 0) {
    why << "no sphere centre lies in the slab [" << slab.z_min_m << ", " << slab.z_max_m << "] m";
    return why.str();
  }
  return std::nullopt;
}

}  // namespace adh::analysis
