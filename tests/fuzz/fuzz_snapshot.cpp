// The H5MD snapshot reader (every imported snapshot is read by it before it is stored, and
// /packing reads stored ones) on any file: it reads it or throws std::runtime_error naming what is
// wrong, and never allocates more than a snapshot may hold (-rss_limit_mb catches a bomb: a 9 KB
// file declaring 30 M spheres was read as 510 MB). The input is written to a file first, as an
// import does; HDF5 reads files.
#include "tests/fuzz/fuzz_support.hpp"

#include "snapshot/snapshot.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/dev/shm/adh-fuzz-snapshot-" + std::to_string(::getpid()) + ".h5";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const adh::snapshot::Snapshot s = adh::snapshot::read_h5md(path);
    if (s.radius_m.size() != s.position_m.size() || s.velocity_m_s.size() != s.position_m.size())
      adh::fuzz::violated("a snapshot read with arrays of different lengths");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
