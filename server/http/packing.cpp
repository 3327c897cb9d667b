#include "server/http/packing.hpp"

#include "analysis/coordination.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace adh::http {
namespace {

static_assert(std::endian::native == std::endian::little, "the packing layout is little-endian, as is this host");

void put_u32(std::string& out, std::size_t at, std::uint32_t v) { std::memcpy(out.data() + at, &v, 4); }
void put_f32(std::string& out, std::size_t at, double v) {
  const float f = static_cast<float>(v);
  std::memcpy(out.data() + at, &f, 4);
}

}  // namespace

std::string encode_packing(const snapshot::Snapshot& s, const std::optional<MeasurementSlab>& slab) {
  const std::size_t n = s.position_m.size();
  if (s.radius_m.size() != n) throw std::runtime_error("snapshot has " + std::to_string(s.radius_m.size()) +
                                                       " radii for " + std::to_string(n) + " positions");
  const auto counts = analysis::count_contacts(n, s.contacts);
  if (counts.problem) throw std::runtime_error("snapshot contact list: " + *counts.problem);
  std::string out(kPackingHeaderBytes + 17 * n, '\0');
  std::memcpy(out.data(), kPackingMagic, sizeof kPackingMagic);
  put_u32(out, 8, static_cast<std::uint32_t>(n));
  put_u32(out, 12, kPackingHeaderBytes);
  put_f32(out, 16, s.box_side_m);
  put_f32(out, 20, s.box_height_m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  put_f32(out, 24, slab ? slab->z_min_m : nan);
  put_f32(out, 28, slab ? slab->z_max_m : nan);
  const std::size_t radii_at = kPackingHeaderBytes + 12 * n, z_at = kPackingHeaderBytes + 16 * n;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) put_f32(out, kPackingHeaderBytes + 12 * i + 4 * k, s.position_m[i][k]);
    put_f32(out, radii_at + 4 * i, s.radius_m[i]);
    out[z_at + i] = static_cast<char>(std::min<std::uint32_t>(counts.per_sphere[i], 255));
  }
  return out;
}

}  // namespace adh::http
