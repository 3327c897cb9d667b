#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "snapshot/h5.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::snapshot {
namespace {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "positions are read and written as [N][3] doubles");
static_assert(sizeof(std::array<std::uint32_t, 2>) == 2 * sizeof(std::uint32_t), "contacts are [M][2] uint32");

void validate(const Snapshot& s) {
  const std::size_t n = s.position_m.size();
  if (s.velocity_m_s.size() != n || s.radius_m.size() != n)
    throw std::invalid_argument("snapshot arrays differ in length: " + std::to_string(n) + " positions, " +
                                std::to_string(s.velocity_m_s.size()) + " velocities, " +
                                std::to_string(s.radius_m.size()) + " radii");
  for (const auto& c : s.contacts)
    if (c[0] >= n || c[1] >= n)
      throw std::invalid_argument("contact (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) +
                                  ") names a particle beyond N = " + std::to_string(n));
  for (const auto& [name, value] : s.observables)
    if (name.empty() || name == "." || name.find('/') != std::string::npos)
      throw std::invalid_argument("observable name '" + name + "' is not a valid HDF5 link name");
}

void write_h5md_group(hid_t file, const Snapshot& s) {
  const h5::Handle h5md = h5::create_group(file, "h5md");
  h5::write_int_attr(h5md.get(), "version", {1, 1});
  const h5::Handle author = h5::create_group(h5md.get(), "author");
  h5::write_string_attr(author.get(), "name", s.author);
  const h5::Handle creator = h5::create_group(h5md.get(), "creator");
  h5::write_string_attr(creator.get(), "name", s.creator);
  h5::write_string_attr(creator.get(), "version", s.creator_version);
}

// H5MD time-dependent element: step [1], time [1], value [1][N][3].
void write_time_frame(hid_t parent, const char* name, const std::vector<Eigen::Vector3d>& v, const Snapshot& s) {
  const h5::Handle g = h5::create_group(parent, name);
  h5::write_int64s(g.get(), "step", {1}, &s.step);
  h5::write_doubles(g.get(), "time", {1}, &s.time_s);
  h5::write_doubles(g.get(), "value", {1, v.size(), 3}, v.empty() ? nullptr : v.front().data());
}

void write_particles(hid_t file, const Snapshot& s) {
  const h5::Handle particles = h5::create_group(file, "particles");
  const h5::Handle all = h5::create_group(particles.get(), "all");
  const h5::Handle box = h5::create_group(all.get(), "box");
  h5::write_scalar_int_attr(box.get(), "dimension", 3);
  h5::write_string_array_attr(box.get(), "boundary", {"periodic", "periodic", "none"});
  const double edges[3] = {s.box_side_m, s.box_side_m, s.box_height_m};
  h5::write_doubles(box.get(), "edges", {3}, edges);
  write_time_frame(all.get(), "position", s.position_m, s);
  write_time_frame(all.get(), "velocity", s.velocity_m_s, s);
  h5::write_doubles(all.get(), "radius", {s.radius_m.size()}, s.radius_m.data());
}

void write_rest(hid_t file, const Snapshot& s) {
  const h5::Handle connectivity = h5::create_group(file, "connectivity");
  h5::write_uint32s(connectivity.get(), "contacts", {s.contacts.size(), 2},
                    s.contacts.empty() ? nullptr : s.contacts.front().data());
  const h5::Handle contacts = h5::open_dataset(connectivity.get(), "contacts");
  h5::write_object_ref_attr(contacts.get(), "particles_group", file, "/particles/all");

  const h5::Handle observables = h5::create_group(file, "observables");
  for (const auto& [name, value] : s.observables) h5::write_scalar_double(observables.get(), name.c_str(), value);
  const h5::Handle parameters = h5::create_group(file, "parameters");
  h5::write_string_dataset(parameters.get(), "job_spec", s.parameters_json);
}

void write_file(const Snapshot& s, const std::string& path) {
  // File format v2 (libver 1.8), as H5MD recommends, and still readable by HDF5 1.8 tools.
  const h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating file access properties");
  h5::check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), "choosing the file format");
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                  "cannot create HDF5 file '" + path + "'");
  write_h5md_group(file.get(), s);
  write_particles(file.get(), s);
  write_rest(file.get(), s);
  h5::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing '" + path + "'");
  file.close();
}

}  // namespace

void write_h5md(const Snapshot& snapshot, const std::string& path) {
  validate(snapshot);
  h5::write_atomically(path, "snapshot", [&](const std::string& tmp) { write_file(snapshot, tmp); });
}

}  // namespace adh::snapshot
