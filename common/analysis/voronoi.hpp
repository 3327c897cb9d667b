#pragma once
// Voronoi measurements of docs/physics.md (5): cell volumes (phi_voronoi) and the boundary-distance
// CDF P(c). voro++ stays inside voronoi.cpp; this header speaks only std and Eigen.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace adh::analysis {

struct VoronoiCdf {
  std::vector<double> c;  // units of r_p
  std::vector<double> p;  // P(c) = fraction of (sphere, direction) samples with c(s) > c
};

// c_min, c_min + step, ... up to c_max (inclusive within step/1000); throws on a bad grid.
std::vector<double> uniform_c_grid(double c_min, double c_max, double step);
// 1, 1.05, ..., 4 in units of r_p.
std::vector<double> default_c_grid();

// n unit vectors on a Fibonacci (golden-angle) sphere: deterministic and near-uniform, so every
// sphere is sampled the same way and results do not depend on a seed.
std::vector<Eigen::Vector3d> fibonacci_directions(std::size_t n);

// c(s) = min over planes k with w_k.s > 0 of 1/(w_k.s), where w_k = 2 r_k/|r_k|^2 for the
// neighbour vectors r_k: the same as min |r_k|^2/(2 r_k.s) of docs/physics.md (5). Infinite when no
// neighbour lies ahead of s (a cell closed only by a container wall in that direction).
double boundary_distance(std::span<const Eigen::Vector3d> plane_w, const Eigen::Vector3d& s);

struct VoronoiSlabStats {
  double cell_volume_sum_m3 = 0.0;  // sum over selected spheres
  std::size_t n_cells = 0;
  VoronoiCdf cdf;
  std::optional<std::string> problem;  // set when a cell could not be built
};

// One voro++ tessellation: periodic x, y over [0, L); walls at z = 0 and z = max z + r_p.
// Cells are computed only for the selected (slab) spheres. The boundary planes come from the
// cell's Voronoi neighbours, each taken at every periodic image near enough to bound the cell,
// so c(s) is exact even in boxes a few diameters wide.
VoronoiSlabStats voronoi_slab(std::span<const Eigen::Vector3d> position_m, double radius_m, double box_side_m,
                              std::span<const std::uint8_t> selected, std::span<const Eigen::Vector3d> directions,
                              std::span<const double> c_grid);

}  // namespace adh::analysis
