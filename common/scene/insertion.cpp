// Random sequential addition on a hashed grid of cell 2r: O(N) at the dilute φ0 of a column.
#include "scene/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "core/box.hpp"

namespace adh::scene {

namespace {

// Uniform double in [0, 1) from 53 random bits: the same stream on every platform.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<Vec3> insert_column(std::size_t n, double r, const ColumnGeometry& col, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double cell = 2.0 * r;
  const int side_cells = std::max(1, static_cast<int>(col.box_side_m / cell));
  const double cell_xy = col.box_side_m / side_cells;
  std::unordered_map<long long, std::vector<std::uint32_t>> grid;
  auto key = [&](int cx, int cy, int cz) {
    cx = (cx % side_cells + side_cells) % side_cells;
    cy = (cy % side_cells + side_cells) % side_cells;
    return (static_cast<long long>(cz) * side_cells + cy) * side_cells + cx;
  };
  Box box{col.box_side_m};
  std::vector<Vec3> out;
  out.reserve(n);
  const std::uint64_t max_attempts = 1000 * n + 1000;
  for (std::uint64_t attempt = 0; out.size() < n && attempt < max_attempts; ++attempt) {
    const Vec3 x(uniform(rng) * col.box_side_m, uniform(rng) * col.box_side_m, col.base_m + uniform(rng) * col.height_m);
    const int cx = static_cast<int>(x.x() / cell_xy), cy = static_cast<int>(x.y() / cell_xy),
              cz = static_cast<int>(x.z() / cell);
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (std::uint32_t j : it->second) {
            if (box.separation(x, out[j]).squaredNorm() < 4.0 * r * r * 1.0001) {
              free = false;
              break;
            }
          }
        }
    if (!free) continue;
    grid[key(cx, cy, cz)].push_back(static_cast<std::uint32_t>(out.size()));
    out.push_back(x);
  }
  if (out.size() < n) throw std::runtime_error("could not insert all spheres without overlap; lower deposition.initial_volume_fraction");
  return out;
}

Inlet::Inlet(std::size_t count, double rate_per_s, double radius_m, double box_side_m, std::uint64_t seed)
    : count_(count), rate_per_s_(rate_per_s), radius_m_(radius_m), box_side_m_(box_side_m), rng_(seed) {
  if (!(rate_per_s > 0.0) || !std::isfinite(rate_per_s)) throw std::invalid_argument("inlet: arrival rate must be positive and finite");
}

std::vector<Vec3> Inlet::take_due(double time_s, double inlet_z_m, std::span<const Vec3> existing, const Box& box) {
  std::vector<Vec3> out;
  const double reach2 = 4.0 * radius_m_ * radius_m_ * 1.0001;
  // Only spheres within a diameter of the inlet plane can overlap a new one.
  std::vector<Vec3> near;
  for (const Vec3& x : existing) {
    if (std::abs(x.z() - inlet_z_m) < 2.0 * radius_m_) near.push_back(x);
  }
  while (remaining() > 0 && next_arrival_s() <= time_s) {
    bool placed = false;
    for (int t = 0; t < kInletTries && !placed; ++t) {
      const Vec3 x(uniform(rng_) * box_side_m_, uniform(rng_) * box_side_m_, inlet_z_m);
      placed = std::none_of(near.begin(), near.end(), [&](const Vec3& y) { return box.separation(x, y).squaredNorm() < reach2; });
      if (placed) {
        near.push_back(x);
        out.push_back(x);
        ++inserted_;
      }
    }
    if (!placed) {
      ++deferred_;
      break;
    }
  }
  return out;
}

Inlet::State Inlet::save_state() const {
  std::ostringstream rng;
  rng << rng_;
  return {inserted_, deferred_, rng.str()};
}

void Inlet::restore_state(const State& state) {
  if (state.inserted > count_)
    throw std::invalid_argument("restart state: the inlet took " + std::to_string(state.inserted) + " spheres of " +
                                std::to_string(count_));
  std::istringstream text(state.rng);
  std::mt19937_64 rng;
  text >> rng;
  if (text.fail()) throw std::invalid_argument("restart state: the inlet's random stream does not parse");
  text >> std::ws;
  if (!text.eof()) throw std::invalid_argument("restart state: the inlet's random stream has trailing text");
  rng_ = rng;
  inserted_ = static_cast<std::size_t>(state.inserted);
  deferred_ = state.deferred;
}

}  // namespace adh::scene
