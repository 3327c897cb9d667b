#include "scene/measurability.hpp"

#include <cmath>
#include <cstdio>

namespace adh::scene {
namespace {
constexpr double kSlabMarginRadii = 5.0;  // the slab is the bed less 5 r_p at the floor and at the top

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

double z_spread(const analysis::PackingResult& bed) {
  double n = 0, sum = 0, sum2 = 0;
  for (std::size_t z = 0; z < bed.z_distribution.size(); ++z) {
    const double k = static_cast<double>(bed.z_distribution[z]);
    n += k;
    sum += k * static_cast<double>(z);
    sum2 += k * static_cast<double>(z * z);
  }
  if (n < 2) return 0.0;
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1)));
}

// Spheres in the slab needed for Z's count error to stay within its bound.
double needed_slab_spheres(const ErrorBound& bound) { return std::ceil(std::pow(kAssumedZSpread / bound.z_mean, 2)); }
}  // namespace

Measurability judge_measured_bed(const analysis::PackingResult& bed, const ErrorBound& bound) {
  Measurability m;
  if (!bed.valid) {
    m.valid = false;
    m.reason = bed.reason;
    return m;
  }
  const double n = static_cast<double>(bed.n_in_slab);
  m.phi_count_error = (bed.phi < kDensePhi ? kPhiScatterLoose : kPhiScatterDense) * bed.phi / std::sqrt(n);
  m.z_count_error = z_spread(bed) / std::sqrt(n);
  std::string why;
  if (bed.phi < kMinBedPhi)
    why = "phi " + fmt(bed.phi) + " in the slab is below " + fmt(kMinBedPhi) +
          ": the spheres formed chains, not a bed (the loosest packing is 1/8)";
  if (m.z_count_error > bound.z_mean) {
    if (!why.empty()) why += "; ";
    why += "the slab holds " + std::to_string(bed.n_in_slab) + " spheres, whose count alone moves Z by " +
           fmt(m.z_count_error) + ", more than the stated bound " + fmt(bound.z_mean) +
           "; raise particles.count or lower deposition.box_side_radii";
  }
  if (!why.empty()) {
    m.valid = false;
    m.reason = why;
  }
  return m;
}

nlohmann::json predicted_measurability_json(std::size_t count, double box_side_radii, const ErrorBound& bound) {
  // A bed of N spheres at φ over a box L² stands h = N (4/3) π r³ / (φ L²) tall; in radii, with r = 1.
  const double n = static_cast<double>(count);
  const double height = n * 4.0 / 3.0 * M_PI / (kLoosestPackingPhi * box_side_radii * box_side_radii);
  const double slab = height - 2.0 * kSlabMarginRadii;
  const double max_slab = slab > 0.0 ? n * slab / height : 0.0;
  const double needed = needed_slab_spheres(bound);
  nlohmann::json out = {{"valid", max_slab >= needed},
                        {"loosest_bed_height_radii", height},
                        {"max_slab_spheres", std::floor(max_slab)},
                        {"slab_spheres_needed", needed}};
  if (max_slab < needed)
    out["reason"] = "even the loosest bed of " + std::to_string(count) + " spheres (phi 1/8) in a box of " + fmt(box_side_radii) +
                    " r_p stands " + fmt(height) + " r_p tall, which leaves at most " + fmt(std::floor(max_slab)) +
                    " spheres in the slab (the bed less 5 r_p at each end), fewer than the " + fmt(needed) +
                    " that Z within the stated bound needs: raise particles.count or lower deposition.box_side_radii";
  else
    out["reason"] = nullptr;
  return out;
}

}  // namespace adh::scene
