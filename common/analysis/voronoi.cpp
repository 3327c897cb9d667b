#include "analysis/voronoi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <voro++/voro++.hh>

namespace adh::analysis {

std::vector<double> uniform_c_grid(double c_min, double c_max, double step) {
  if (!(step > 0.0) || !(c_max >= c_min) || !std::isfinite(c_min) || !std::isfinite(c_max))
    throw std::invalid_argument("uniform_c_grid needs finite c_min <= c_max and step > 0");
  std::vector<double> grid;
  // Index-based so the points are c_min + k*step exactly, without accumulated rounding.
  const auto n = static_cast<std::size_t>(std::floor((c_max - c_min) / step + 1e-3)) + 1;
  for (std::size_t k = 0; k < n; ++k) grid.push_back(c_min + static_cast<double>(k) * step);
  return grid;
}

std::vector<double> default_c_grid() { return uniform_c_grid(1.0, 4.0, 0.05); }

std::vector<Eigen::Vector3d> fibonacci_directions(std::size_t n) {
  std::vector<Eigen::Vector3d> dirs;
  dirs.reserve(n);
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double theta = golden_angle * static_cast<double>(i);
    dirs.emplace_back(rho * std::cos(theta), rho * std::sin(theta), z);
  }
  return dirs;
}

double boundary_distance(std::span<const Eigen::Vector3d> plane_w, const Eigen::Vector3d& s) {
  double best = 0.0;  // max of w.s over planes ahead of s; c = 1/best
  for (const auto& w : plane_w) best = std::max(best, w.dot(s));
  return best > 0.0 ? 1.0 / best : std::numeric_limits<double>::infinity();
}

namespace {

// Counts, for each sample, how many grid points lie strictly below its c; P follows by a suffix sum.
class CdfAccumulator {
 public:
  explicit CdfAccumulator(std::span<const double> grid) : grid_(grid), below_(grid.size() + 1, 0) {}
  void add(double c) {
    const auto k = std::lower_bound(grid_.begin(), grid_.end(), c) - grid_.begin();  // grid[0..k) < c
    ++below_[static_cast<std::size_t>(k)];
    ++total_;
  }
  VoronoiCdf finish() const {
    VoronoiCdf out{{grid_.begin(), grid_.end()}, std::vector<double>(grid_.size(), 0.0)};
    std::uint64_t above = 0;  // samples with c > grid[m]: those with more than m grid points below
    for (std::size_t m = grid_.size(); m-- > 0;) {
      above += below_[m + 1];
      out.p[m] = total_ ? static_cast<double>(above) / static_cast<double>(total_) : std::nan("");
    }
    return out;
  }

 private:
  std::span<const double> grid_;
  std::vector<std::uint64_t> below_;
  std::uint64_t total_ = 0;
};

// Everything in units of r_p: voro++ uses an absolute tolerance of 1e-11, which would be
// 1e-6 r_p for micrometre spheres given in metres.
struct ScaledBed {
  std::vector<Eigen::Vector3d> p;
  double side = 0.0;
  double top = 0.0;  // container top: max z + 1
};

ScaledBed scale_bed(std::span<const Eigen::Vector3d> position_m, double radius_m, double box_side_m) {
  ScaledBed bed;
  bed.side = box_side_m / radius_m;
  bed.p.reserve(position_m.size());
  double z_max = 0.0;
  for (const auto& x : position_m) {
    bed.p.push_back(x / radius_m);
    z_max = std::max(z_max, bed.p.back().z());
  }
  bed.top = z_max + 1.0;
  return bed;
}

// About five particles per block, voro++'s sweet spot for search cost against memory.
int blocks_along(double extent, double block_side) {
  return std::max(1, static_cast<int>(std::lround(extent / block_side)));
}

// The plane vectors w = 2 r/|r|^2 of a cell: every periodic image of every Voronoi neighbour
// that can carry a face. A face lies at |r|/2 from the centre and touches a vertex, so only
// images with |r| <= 2 R_max (R_max = farthest vertex) can bound the cell. Extra images would
// still be valid half-spaces (the cell is their intersection), so the filter only saves time.
void cell_planes(voro::voronoicell_neighbor& cell, const ScaledBed& bed, std::size_t i, std::vector<int>& nb,
                 std::vector<double>& verts, std::vector<Eigen::Vector3d>& w) {
  cell.neighbors(nb);
  cell.vertices(verts);
  double r_max2 = 0.0;
  for (std::size_t v = 0; v + 2 < verts.size(); v += 3)
    r_max2 = std::max(r_max2, verts[v] * verts[v] + verts[v + 1] * verts[v + 1] + verts[v + 2] * verts[v + 2]);
  const double cut2 = 4.0 * r_max2 * (1.0 + 1e-9) + 1e-12;
  const int k_max = 1 + static_cast<int>(std::floor(2.0 * std::sqrt(r_max2) / bed.side));
  w.clear();
  for (const int j : nb) {
    if (j < 0) continue;  // a container wall (floor or lid), not a sphere
    const Eigen::Vector3d base = bed.p[static_cast<std::size_t>(j)] - bed.p[i];
    for (int kx = -k_max; kx <= k_max; ++kx)
      for (int ky = -k_max; ky <= k_max; ++ky) {
        const Eigen::Vector3d d = base + Eigen::Vector3d(kx * bed.side, ky * bed.side, 0.0);
        const double d2 = d.squaredNorm();
        if (d2 > 0.0 && d2 <= cut2) w.push_back(2.0 * d / d2);
      }
  }
}

std::string cell_failure(std::size_t i, const Eigen::Vector3d& p_m) {
  std::ostringstream why;
  why << "voro++ could not build the Voronoi cell of sphere " << i << " at (" << p_m.x() << ", " << p_m.y() << ", "
      << p_m.z() << ") m (coincident centres?)";
  return why.str();
}

}  // namespace

VoronoiSlabStats voronoi_slab(std::span<const Eigen::Vector3d> position_m, double radius_m, double box_side_m,
                              std::span<const std::uint8_t> selected, std::span<const Eigen::Vector3d> directions,
                              std::span<const double> c_grid) {
  VoronoiSlabStats out;
  const ScaledBed bed = scale_bed(position_m, radius_m, box_side_m);
  const double n = std::max<double>(1.0, static_cast<double>(bed.p.size()));
  const double block = std::cbrt(bed.side * bed.side * bed.top * 5.0 / n);
  const int nxy = blocks_along(bed.side, block);
  voro::container con(0.0, bed.side, 0.0, bed.side, 0.0, bed.top, nxy, nxy, blocks_along(bed.top, block), true,
                      true, false, 8);
  for (std::size_t i = 0; i < bed.p.size(); ++i) con.put(static_cast<int>(i), bed.p[i].x(), bed.p[i].y(), bed.p[i].z());

  CdfAccumulator cdf(c_grid);
  voro::voronoicell_neighbor cell;
  voro::c_loop_all loop(con);
  std::vector<int> nb;
  std::vector<double> verts;
  std::vector<Eigen::Vector3d> w;
  double volume_sum = 0.0;  // units of r_p^3
  if (loop.start()) do {
      const auto i = static_cast<std::size_t>(loop.pid());
      if (!selected[i]) continue;
      if (!con.compute_cell(cell, loop)) {
        out.problem = cell_failure(i, position_m[i]);
        return out;
      }
      volume_sum += cell.volume();
      ++out.n_cells;
      cell_planes(cell, bed, i, nb, verts, w);
      for (const auto& s : directions) cdf.add(boundary_distance(w, s));
    } while (loop.inc());
  const auto n_selected = static_cast<std::size_t>(std::count(selected.begin(), selected.end(), 1));
  if (out.n_cells != n_selected) {  // voro++ silently drops a particle it cannot place
    std::ostringstream why;
    why << "voro++ built " << out.n_cells << " Voronoi cells for " << n_selected << " slab spheres";
    out.problem = why.str();
    return out;
  }
  out.cell_volume_sum_m3 = volume_sum * radius_m * radius_m * radius_m;
  out.cdf = cdf.finish();
  return out;
}

}  // namespace adh::analysis
