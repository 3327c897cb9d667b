#pragma once
// Bed top, measurement slab and the exact slab volume fraction of docs/physics.md (5).

#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

namespace adh::analysis {

struct Slab {
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

// Height below which `quantile` of the centres lie: the ceil(q N)-th smallest z. O(N) (nth_element).
double bed_top_m(std::span<const Eigen::Vector3d> position_m, double quantile);

// Volume of the part of a sphere (centre height z, radius r) between the planes z_lo < z_hi,
// integrated in closed form (pi * int (r^2 - t^2) dt), so cut spheres count exactly.
double sphere_volume_between_m3(double centre_z_m, double radius_m, double z_lo_m, double z_hi_m);

// phi = solid volume between the planes / (L^2 (z_hi - z_lo)). x,y periodic: no lateral cuts.
double slab_volume_fraction(std::span<const Eigen::Vector3d> position_m, double radius_m,
                            double box_side_m, Slab slab);

// A reason when the slab holds nothing to measure (inverted, empty, or no centre inside).
std::optional<std::string> slab_problem(Slab slab, std::size_t n_centres_inside);

inline bool in_slab(const Eigen::Vector3d& p, Slab s) { return p.z() >= s.z_min_m && p.z() <= s.z_max_m; }

}  // namespace adh::analysis
