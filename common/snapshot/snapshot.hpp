#pragma once
// One settled bed as an H5MD 1.1 file (docs/analysis.md, Snapshots): positions, velocities, radii, box,
// bonded contacts, observables and the job spec for provenance. HDF5 stays behind this header.
//
// Layout written:
//   /h5md                      attr version = [1, 1]
//     author                   attr name
//     creator                  attrs name, version
//   /particles/all/box         attrs dimension = 3, boundary = ["periodic", "periodic", "none"]; edges [L, L, H]
//   /particles/all/position    step [1] int64, time [1] double, value [1][N][3] (m)
//   /particles/all/velocity    step [1] int64, time [1] double, value [1][N][3] (m/s)
//   /particles/all/radius      [N] (m), time-independent
//   /connectivity/contacts     [M][2] uint32 particle indices; attr particles_group (object reference
//                              to /particles/all, as H5MD 1.1 specifies)
//   /observables/<name>        scalar double
//   /parameters/job_spec       scalar string (canonical JSON)

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace adh::snapshot {

struct Snapshot {
  std::string author = "adhpack";
  std::string creator = "adhpack";
  std::string creator_version;
  double box_side_m = 0.0;    // L: x and y periodic
  double box_height_m = 0.0;  // H: z not periodic ("none")
  std::vector<Eigen::Vector3d> position_m;
  std::vector<Eigen::Vector3d> velocity_m_s;
  std::vector<double> radius_m;
  std::vector<std::array<std::uint32_t, 2>> contacts;  // index pairs into the particle arrays
  double time_s = 0.0;
  std::int64_t step = 0;
  std::map<std::string, double> observables;  // e.g. phi, z_mean; names must be non-empty, without '/'
  std::string parameters_json;                // canonical job spec
};

// Writes path + ".tmp", flushes it to disk and renames it over path, so a reader never sees a
// half-written snapshot. Throws std::invalid_argument for an inconsistent snapshot (array sizes,
// contact indices, observable names) and std::runtime_error when HDF5 or the filesystem fails;
// the temporary file is removed on failure.
void write_h5md(const Snapshot& snapshot, const std::string& path);

// Reads a file written by write_h5md (or any H5MD file of the same layout). Throws
// std::runtime_error naming the path and the missing or malformed item.
Snapshot read_h5md(const std::string& path);

}  // namespace adh::snapshot
