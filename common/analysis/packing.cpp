#include "analysis/packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include "analysis/coordination.hpp"
#include "analysis/slab.hpp"

namespace adh::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::optional<std::string> options_problem(const AnalysisOptions& o) {
  if (!(o.top_quantile > 0.0 && o.top_quantile <= 1.0)) return "top_quantile must lie in (0, 1]";
  if (!(o.slab_margin_radii >= 0.0)) return "slab_margin_radii must be >= 0";
  if (o.directions_per_sphere == 0) return "directions_per_sphere must be > 0";
  if (o.c_grid.empty() || !std::is_sorted(o.c_grid.begin(), o.c_grid.end()) ||
      std::adjacent_find(o.c_grid.begin(), o.c_grid.end()) != o.c_grid.end())
    return "c_grid must be non-empty and strictly increasing";
  return std::nullopt;
}

// The contract of PackingView: finite centres, x and y in [0, L), nothing below the floor
// (voro++ would silently drop a centre outside its container).
std::optional<std::string> view_problem(const PackingView& v) {
  if (v.position_m.empty()) return "no spheres";
  if (!(v.radius_m > 0.0) || !std::isfinite(v.radius_m)) return "radius_m must be finite and > 0";
  if (!(v.box_side_m > 0.0) || !std::isfinite(v.box_side_m)) return "box_side_m must be finite and > 0";
  for (std::size_t i = 0; i < v.position_m.size(); ++i) {
    const auto& p = v.position_m[i];
    const bool ok = p.allFinite() && p.x() >= 0.0 && p.x() < v.box_side_m && p.y() >= 0.0 &&
                    p.y() < v.box_side_m && p.z() >= 0.0;
    if (!ok) {
      std::ostringstream why;
      why << "sphere " << i << " at (" << p.x() << ", " << p.y() << ", " << p.z()
          << ") m is not finite, not wrapped into [0, L) in x/y, or below the floor";
      return why.str();
    }
  }
  return std::nullopt;
}

PackingResult invalid(PackingResult r, std::string reason) {
  r.valid = false;
  r.reason = std::move(reason);
  r.phi = r.phi_voronoi = r.z_mean = r.z_mean_no_rattlers = kNaN;
  r.z_distribution.clear();
  r.z_fraction.clear();
  r.voronoi_cdf = {};
  return r;
}

std::vector<std::uint8_t> select_slab(std::span<const Eigen::Vector3d> position_m, Slab slab, std::size_t& n_in) {
  std::vector<std::uint8_t> selected(position_m.size(), 0);
  n_in = 0;
  for (std::size_t i = 0; i < position_m.size(); ++i)
    if (in_slab(position_m[i], slab)) {
      selected[i] = 1;
      ++n_in;
    }
  return selected;
}

void fill_coordination(PackingResult& r, const CoordinationStats& z) {
  r.z_mean = z.z_mean;
  r.z_mean_no_rattlers = z.z_mean_no_rattlers;
  r.z_distribution = z.z_distribution;
  r.n_rattlers = z.n_rattlers;
  r.z_fraction.resize(z.z_distribution.size());
  for (std::size_t k = 0; k < z.z_distribution.size(); ++k)
    r.z_fraction[k] = static_cast<double>(z.z_distribution[k]) / static_cast<double>(z.n_selected);
}

}  // namespace

PackingResult analyse_packing(const PackingView& view, const AnalysisOptions& options) {
  PackingResult r;
  if (auto why = options_problem(options)) return invalid(r, *why);
  if (auto why = view_problem(view)) return invalid(r, *why);
  const ContactCounts counts = count_contacts(view.position_m.size(), view.contacts);
  if (counts.problem) return invalid(r, *counts.problem);

  // docs/physics.md (5): top = height below which 95 % of centres lie; slab = [floor + 5 r_p, top - 5 r_p].
  const double margin_m = options.slab_margin_radii * view.radius_m;
  r.bed_height_m = bed_top_m(view.position_m, options.top_quantile);
  const Slab slab{0.0 + margin_m, r.bed_height_m - margin_m};
  r.slab_z_min_m = slab.z_min_m;
  r.slab_z_max_m = slab.z_max_m;
  const auto selected = select_slab(view.position_m, slab, r.n_in_slab);
  if (auto why = slab_problem(slab, r.n_in_slab)) return invalid(r, *why);

  r.phi = slab_volume_fraction(view.position_m, view.radius_m, view.box_side_m, slab);
  fill_coordination(r, coordination(counts.per_sphere, selected));

  const auto directions = fibonacci_directions(options.directions_per_sphere);
  const VoronoiSlabStats vor =
      voronoi_slab(view.position_m, view.radius_m, view.box_side_m, selected, directions, options.c_grid);
  if (vor.problem) return invalid(r, *vor.problem);
  const double v0_m3 = 4.0 / 3.0 * std::numbers::pi * std::pow(view.radius_m, 3);
  r.phi_voronoi = static_cast<double>(r.n_in_slab) * v0_m3 / vor.cell_volume_sum_m3;
  r.voronoi_cdf = vor.cdf;
  r.valid = true;
  return r;
}

}  // namespace adh::analysis
