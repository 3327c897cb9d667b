#pragma once
// The order of a sweep's points (GET /v1/sweeps/{id}, "points"): numeric in (Ad, radius, w), a
// missing value first. The daemon sends them in this order; the client sorts what it gets again,
// so a daemon from before that order still prints as a table in axis order. Header-only (JSON
// alone), for both.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>

namespace adh::api {

inline void sort_sweep_points(nlohmann::json& points) {
  if (!points.is_array()) return;
  auto num = [](const nlohmann::json& p, const char* k) {
    return p.contains(k) && p[k].is_number() ? p[k].get<double>() : -std::numeric_limits<double>::infinity();
  };
  std::stable_sort(points.begin(), points.end(), [&](const nlohmann::json& a, const nlohmann::json& b) {
    for (const char* k : {"ad", "radius_um", "work_of_adhesion_mJ_m2"})
      if (num(a, k) != num(b, k)) return num(a, k) < num(b, k);
    return false;
  });
}

}  // namespace adh::api
