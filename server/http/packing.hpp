#pragma once
// The packing as a browser can read it (it cannot read HDF5): GET /v1/results/{id}/packing.
// A little-endian binary layout that a page maps straight onto typed arrays:
//
//   offset      size   content
//   0           8      magic "ADHPACK1"
//   8           4      uint32 n (spheres)
//   12          4      uint32 header size in bytes (32; the arrays start there)
//   16          4      float32 box side L (m), x and y periodic
//   20          4      float32 box height H (m)
//   24          4      float32 bottom of the measurement slab (m), NaN when the result has none
//   28          4      float32 top of the measurement slab (m), NaN when the result has none
//   32          12 n   float32 positions x, y, z of each sphere (m)
//   32 + 12 n   4 n    float32 radius of each sphere (m)
//   32 + 16 n   n      uint8 contact number Z of each sphere (bonded sphere-sphere contacts, 255 at most)
//
// Total 32 + 17 n bytes (1.7 MB for 1e5 spheres, against about 6 MB as JSON numbers).
#include "snapshot/snapshot.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace adh::http {

inline constexpr char kPackingMagic[8] = {'A', 'D', 'H', 'P', 'A', 'C', 'K', '1'};
inline constexpr std::uint32_t kPackingHeaderBytes = 32;
inline constexpr const char* kPackingMediaType = "application/vnd.adhpack.packing";

struct MeasurementSlab {
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

// Throws std::runtime_error when the snapshot's contact list is malformed (an index out of range,
// a pair listed twice).
std::string encode_packing(const snapshot::Snapshot& s, const std::optional<MeasurementSlab>& slab);

}  // namespace adh::http
