#pragma once
// Packing measurements of docs/physics.md section 5 on a plain-array view of a settled bed.
// The view is engine-agnostic on purpose: the engine, the tests and offline tools all feed it.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/voronoi.hpp"

namespace adh::analysis {

// Monodisperse spheres; box periodic in x and y over [0, L), floor at z = 0, open top (docs/physics.md 4).
struct PackingView {
  std::span<const Eigen::Vector3d> position_m;             // centres, x and y wrapped into [0, L)
  double radius_m = 0.0;
  double box_side_m = 0.0;                                  // L
  std::span<const std::array<std::uint32_t, 2>> contacts;   // bonded sphere-sphere pairs, i < j, each once
};

struct AnalysisOptions {
  double top_quantile = 0.95;       // bed top: height below which this fraction of centres lie (docs/physics.md 5)
  double slab_margin_radii = 5.0;   // slab = [floor + 5 r_p, top - 5 r_p] (docs/physics.md 5)
  std::size_t directions_per_sphere = 256;  // Fibonacci-sphere directions sampled for P(c)
  std::vector<double> c_grid = default_c_grid();  // P(c) grid, strictly increasing, units of r_p
};

// Field names map 1:1 to JSON keys. When valid is false, reason says why and the
// measured fields are NaN / empty; the bed and slab heights are kept when they were found.
struct PackingResult {
  bool valid = false;
  std::string reason;
  double phi = 0.0;                  // exact slab estimator (spherical caps counted exactly)
  double phi_voronoi = 0.0;          // N_in V0 / sum of Voronoi volumes of slab spheres
  double z_mean = 0.0;               // mean bonded contacts per slab sphere
  double z_mean_no_rattlers = 0.0;   // same over slab spheres with >= 2 contacts (NaN if none)
  std::vector<std::uint64_t> z_distribution;  // z_distribution[z] = slab spheres with z contacts
  std::vector<double> z_fraction;             // z_distribution / n_in_slab
  std::size_t n_in_slab = 0;
  std::size_t n_rattlers = 0;        // slab spheres with < 2 contacts
  double bed_height_m = 0.0;         // top_quantile of centre heights
  double slab_z_min_m = 0.0;
  double slab_z_max_m = 0.0;
  VoronoiCdf voronoi_cdf;
};

// All of docs/physics.md (5) in O(N log N): nth_element for the top, one pass for caps and contacts,
// one voro++ tessellation for the Voronoi volumes and the exact boundary distances.
PackingResult analyse_packing(const PackingView& view, const AnalysisOptions& options = {});

}  // namespace adh::analysis
