// Prints an H5MD snapshot as JSON for the reproduction's figures (report.py draws fig. 1 from it):
// box, radius, positions in units of r_p and each sphere's bonded-contact number.
//   adh_snapshot_json FILE.h5 > packing.json
#include <cstdio>
#include <exception>
#include <vector>

#include <nlohmann/json.hpp>

#include "snapshot/snapshot.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SNAPSHOT.h5\n", argv[0]);
    return 2;
  }
  try {
    const adh::snapshot::Snapshot s = adh::snapshot::read_h5md(argv[1]);
    const double r = s.radius_m.empty() ? 1.0 : s.radius_m.front();
    std::vector<int> contacts(s.position_m.size(), 0);
    for (const auto& c : s.contacts) ++contacts[c[0]], ++contacts[c[1]];
    nlohmann::json xyz = nlohmann::json::array();
    for (const auto& x : s.position_m) xyz.push_back({x.x() / r, x.y() / r, x.z() / r});
    nlohmann::json out = {{"radius_m", r},
                          {"box_side_radii", s.box_side_m / r},
                          {"position_radii", xyz},
                          {"contacts", contacts},
                          {"observables", s.observables},
                          {"job_spec", nlohmann::json::parse(s.parameters_json)}};
    std::puts(out.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
