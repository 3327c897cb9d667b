#include "core/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace adh {

namespace {

struct Grid {
  int nx = 1, ny = 1, nz = 1;
  double cell_x = 1, cell_y = 1, cell_z = 1;
  double z_min = 0;
  bool periodic = false;
  double x_min = 0, y_min = 0;

  int cell_of(const Vec3& r, int& cx, int& cy, int& cz) const {
    cx = std::clamp(static_cast<int>((r.x() - x_min) / cell_x), 0, nx - 1);
    cy = std::clamp(static_cast<int>((r.y() - y_min) / cell_y), 0, ny - 1);
    cz = std::clamp(static_cast<int>((r.z() - z_min) / cell_z), 0, nz - 1);
    return (cz * ny + cy) * nx + cx;
  }
};

// Cells at least one list radius wide, so the 27 surrounding cells hold every partner.
// Non-periodic axes span the particles' extent; the vertical extent is capped in cell count
// so a few stray particles high above the bed cannot make the grid huge.
Grid make_grid(std::span<const Vec3> positions, const Box& box, double list_radius) {
  Grid g;
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (!positions.empty()) {
    lo = positions[0];
    hi = positions[0];
    for (const Vec3& r : positions) {
      lo = lo.cwiseMin(r);
      hi = hi.cwiseMax(r);
    }
  }
  auto cells_along = [&](double extent) {
    return std::max(1, std::min(1 << 20, static_cast<int>(extent / list_radius)));
  };
  g.periodic = box.periodic();
  if (g.periodic) {
    g.nx = g.ny = cells_along(box.side_m);
    g.cell_x = g.cell_y = box.side_m / g.nx;
  } else {
    g.x_min = lo.x();
    g.y_min = lo.y();
    g.nx = cells_along(hi.x() - lo.x());
    g.ny = cells_along(hi.y() - lo.y());
    g.cell_x = std::max((hi.x() - lo.x()) / g.nx, list_radius);
    g.cell_y = std::max((hi.y() - lo.y()) / g.ny, list_radius);
  }
  g.z_min = lo.z();
  const long max_cells = std::max<long>(64, 8L * static_cast<long>(positions.size()));
  const long column = static_cast<long>(g.nx) * g.ny;
  g.nz = std::max(1, std::min<int>(cells_along(hi.z() - lo.z()),
                                   static_cast<int>(std::max<long>(1, max_cells / column))));
  g.cell_z = std::max((hi.z() - lo.z()) / g.nz, list_radius);
  return g;
}

// Neighbouring cell indices along one axis, without duplicates when the axis has < 3 cells.
int neighbor_cells(int c, int n, bool periodic, int out[3]) {
  int count = 0;
  for (int d = -1; d <= 1; ++d) {
    int k = c + d;
    if (periodic) {
      k = (k + n) % n;
    } else if (k < 0 || k >= n) {
      continue;
    }
    bool seen = false;
    for (int m = 0; m < count; ++m) seen = seen || out[m] == k;
    if (!seen) out[count++] = k;
  }
  return count;
}

}  // namespace

NeighborList::NeighborList(double cutoff_m, double skin_m) : cutoff_m_(cutoff_m), skin_m_(skin_m) {
  if (!(cutoff_m > 0.0) || !(skin_m > 0.0)) {
    throw std::invalid_argument("NeighborList: cutoff and skin must be positive");
  }
}

void NeighborList::build(std::span<const Vec3> positions, const Box& box) {
  const double list_radius = list_radius_m();
  if (box.periodic() && box.side_m < 2.0 * list_radius) {
    throw std::invalid_argument("NeighborList: periodic box side must exceed twice the list radius");
  }
  const Grid g = make_grid(positions, box, list_radius);
  const std::size_t n = positions.size();
  const std::size_t ncells = static_cast<std::size_t>(g.nx) * g.ny * g.nz;

  // Counting sort of particles into cells (a CSR layout).
  cell_start_.assign(ncells + 1, 0);
  particle_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    int cx, cy, cz;
    particle_cell_[k] = static_cast<std::uint32_t>(g.cell_of(positions[k], cx, cy, cz));
    ++cell_start_[particle_cell_[k] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) cell_particles_[fill[particle_cell_[k]]++] = static_cast<std::uint32_t>(k);
  }

  pairs_.clear();
  const double r2 = list_radius * list_radius;
  std::vector<std::uint32_t> partners;
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    g.cell_of(positions[i], cx, cy, cz);
    int xs[3], ys[3], zs[3];
    const int nxs = neighbor_cells(cx, g.nx, g.periodic, xs);
    const int nys = neighbor_cells(cy, g.ny, g.periodic, ys);
    const int nzs = neighbor_cells(cz, g.nz, false, zs);
    partners.clear();
    for (int a = 0; a < nzs; ++a)
      for (int b = 0; b < nys; ++b)
        for (int c = 0; c < nxs; ++c) {
          const std::size_t cell = (static_cast<std::size_t>(zs[a]) * g.ny + ys[b]) * g.nx + xs[c];
          for (std::uint32_t s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
            const std::uint32_t j = cell_particles_[s];
            if (j <= i) continue;
            if (box.separation(positions[i], positions[j]).squaredNorm() < r2) partners.push_back(j);
          }
        }
    std::sort(partners.begin(), partners.end());
    for (std::uint32_t j : partners) pairs_.push_back({static_cast<std::uint32_t>(i), j});
  }
  ++builds_;
}

}  // namespace adh
