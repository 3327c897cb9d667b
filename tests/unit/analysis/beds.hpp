#pragma once
// Test beds for the analysis: lattices whose answers are known in closed form, and a large
// random (RSA) bed. Shared by the unit tests and tests/bench/analysis.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "analysis/packing.hpp"

namespace adh::analysis::testing {

struct Bed {
  std::vector<Eigen::Vector3d> position_m;
  std::vector<std::array<std::uint32_t, 2>> contacts;
  double radius_m = 0.0;
  double box_side_m = 0.0;
  PackingView view() const { return {position_m, radius_m, box_side_m, contacts}; }
};

inline double wrap(double x, double side) {
  x = std::fmod(x, side);
  if (x < 0.0) x += side;
  return x >= side ? x - side : x;
}

// Minimum-image separation in x and y (periodic), plain in z.
inline Eigen::Vector3d separation(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double side) {
  Eigen::Vector3d d = b - a;
  for (int k = 0; k < 2; ++k) d[k] -= side * std::round(d[k] / side);
  return d;
}

// Cell-list search for pairs closer than `cutoff_m` (i < j, each once). O(N).
inline std::vector<std::array<std::uint32_t, 2>> pairs_within(const std::vector<Eigen::Vector3d>& p, double side,
                                                              double cutoff_m) {
  const int nc = std::max(1, static_cast<int>(side / cutoff_m));
  const double cell = side / nc;
  double z_max = 0.0;
  for (const auto& x : p) z_max = std::max(z_max, x.z());
  const int nz = static_cast<int>(z_max / cell) + 1;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nc) * nc * nz);
  auto index = [&](int ix, int iy, int iz) { return (static_cast<std::size_t>(iz) * nc + iy) * nc + ix; };
  auto cell_of = [&](const Eigen::Vector3d& x) {
    return std::array<int, 3>{std::min(nc - 1, static_cast<int>(x.x() / cell)),
                              std::min(nc - 1, static_cast<int>(x.y() / cell)), static_cast<int>(x.z() / cell)};
  };
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    const auto c = cell_of(p[i]);
    grid[index(c[0], c[1], c[2])].push_back(i);
  }
  // nc < 3 would visit a cell twice; the test beds are wide enough, say so loudly otherwise.
  if (nc < 3) throw std::invalid_argument("pairs_within needs a box at least 3 cutoffs wide");
  std::vector<std::array<std::uint32_t, 2>> out;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    const auto c = cell_of(p[i]);
    for (int dz = -1; dz <= 1; ++dz) {
      const int iz = c[2] + dz;
      if (iz < 0 || iz >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          for (const std::uint32_t j : grid[index((c[0] + dx + nc) % nc, (c[1] + dy + nc) % nc, iz)])
            if (j > i && separation(p[i], p[j], side).norm() < cutoff_m) out.push_back({i, j});
    }
  }
  return out;
}

// Simple cubic, spacing 2r, resting on the floor (layer k at z = (2k + 1) r), shifted in x and y.
inline Bed simple_cubic(int n_xy, int n_z, double r, double shift_x_m = 0.0, double shift_y_m = 0.0) {
  Bed b{{}, {}, r, 2.0 * r * n_xy};
  for (int k = 0; k < n_z; ++k)
    for (int j = 0; j < n_xy; ++j)
      for (int i = 0; i < n_xy; ++i)
        b.position_m.emplace_back(wrap((2 * i + 1) * r + shift_x_m, b.box_side_m),
                                  wrap((2 * j + 1) * r + shift_y_m, b.box_side_m), (2 * k + 1) * r);
  b.contacts = pairs_within(b.position_m, b.box_side_m, 2.0 * r * (1.0 + 1e-6));
  return b;
}

// FCC with cubic cell a = 2 sqrt(2) r; (001) layers a/2 apart, the lowest touching the floor.
inline Bed fcc(int cells_xy, int n_layers, double r) {
  const double a = 2.0 * std::sqrt(2.0) * r;
  Bed b{{}, {}, r, a * cells_xy};
  for (int k = 0; k < n_layers; ++k) {
    const double ox = (k % 2 == 0) ? 0.0 : 0.5;  // even layers at (0,0),(1/2,1/2); odd at (1/2,0),(0,1/2)
    for (int j = 0; j < cells_xy; ++j)
      for (int i = 0; i < cells_xy; ++i)
        for (const auto& [u, v] : {std::array<double, 2>{ox, 0.0}, std::array<double, 2>{ox + 0.5, 0.5}})
          b.position_m.emplace_back(wrap((i + u + 0.25) * a, b.box_side_m), wrap((j + v + 0.25) * a, b.box_side_m),
                                    r + k * a / 2.0);
  }
  b.contacts = pairs_within(b.position_m, b.box_side_m, 2.0 * r * (1.0 + 1e-6));
  return b;
}

// Random sequential addition of n non-overlapping spheres in a column of side `side_radii` r at
// volume fraction ~phi; "contacts" are the pairs with a gap below 0.1 r (a stand-in for bonds).
inline Bed random_bed(std::size_t n, double side_radii, double phi, double r, std::uint64_t seed) {
  const double pi = 3.14159265358979323846;
  const double side = side_radii * r;
  const double height = static_cast<double>(n) * (4.0 / 3.0 * pi * r * r * r) / (phi * side * side) + 2.0 * r;
  Bed b{{}, {}, r, side};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, side), uz(r, height - r);
  const int nc = static_cast<int>(side / (2.0 * r));
  const double cell = side / nc;
  const int nz = static_cast<int>(height / cell) + 1;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nc) * nc * nz);
  auto index = [&](int ix, int iy, int iz) { return (static_cast<std::size_t>(iz) * nc + iy) * nc + ix; };
  std::size_t attempts = 0;
  while (b.position_m.size() < n) {
    if (++attempts > 200 * n) throw std::runtime_error("random_bed: phi too high for random sequential addition");
    const Eigen::Vector3d x(ux(rng), ux(rng), uz(rng));
    const int cx = std::min(nc - 1, static_cast<int>(x.x() / cell)), cy = std::min(nc - 1, static_cast<int>(x.y() / cell));
    const int cz = static_cast<int>(x.z() / cell);
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz) {
      if (cz + dz < 0 || cz + dz >= nz) continue;
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx)
          for (const std::uint32_t j : grid[index((cx + dx + nc) % nc, (cy + dy + nc) % nc, cz + dz)])
            if (separation(x, b.position_m[j], side).squaredNorm() < 4.0 * r * r) { free = false; break; }
    }
    if (!free) continue;
    grid[index(cx, cy, cz)].push_back(static_cast<std::uint32_t>(b.position_m.size()));
    b.position_m.push_back(x);
  }
  b.contacts = pairs_within(b.position_m, side, 2.1 * r);
  return b;
}

}  // namespace adh::analysis::testing
