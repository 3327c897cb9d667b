#pragma once
// The insertion column of a deposition, MODEL.md (4): non-overlapping centres drawn uniformly in a
// periodic box side × side above a base, by random sequential addition (deposition.cpp, benchmarks).
#include <cstdint>
#include <vector>

#include "core/vec.hpp"

namespace adh::scene {

struct ColumnGeometry {
  double box_side_m;
  double base_m;    // lowest insertion height of a centre
  double height_m;  // column height
};

// n centres of spheres of radius r, none closer than 2r (periodic in x and y); throws
// std::runtime_error when the column is too dense to hold them.
std::vector<Vec3> insert_column(std::size_t n, double r, const ColumnGeometry& col, std::uint64_t seed);

}  // namespace adh::scene
