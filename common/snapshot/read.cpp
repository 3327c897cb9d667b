#include <filesystem>
#include <stdexcept>

#include "snapshot/h5.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::snapshot {
namespace {

void read_h5md_group(hid_t file, Snapshot& s) {
  const h5::Handle h5md = h5::open_group(file, "h5md");
  const auto version = h5::read_int_attr(h5md.get(), "version");
  if (version.size() != 2 || version[0] != 1)
    throw std::runtime_error("unsupported H5MD version (this reader knows 1.x)");
  s.author = h5::read_string_attr(h5::open_group(h5md.get(), "author").get(), "name");
  const h5::Handle creator = h5::open_group(h5md.get(), "creator");
  s.creator = h5::read_string_attr(creator.get(), "name");
  s.creator_version = h5::read_string_attr(creator.get(), "version");
}

void read_box(hid_t all, Snapshot& s) {
  const h5::Handle box = h5::open_group(all, "box");
  const auto dimension = h5::read_int_attr(box.get(), "dimension");
  const auto boundary = h5::read_string_array_attr(box.get(), "boundary");
  if (dimension != std::vector<int>{3} || boundary != std::vector<std::string>{"periodic", "periodic", "none"})
    throw std::runtime_error("box is not 3-d with boundary [periodic, periodic, none]");
  const auto edges = h5::read_doubles(box.get(), "edges", {3});
  if (edges[0] != edges[1]) throw std::runtime_error("box is not square in x and y");
  s.box_side_m = edges[0];
  s.box_height_m = edges[2];
}

// One frame of an H5MD time-dependent element; step and time are taken from it.
std::vector<Eigen::Vector3d> read_time_frame(hid_t all, const char* name, std::size_t& n, Snapshot& s) {
  const h5::Handle g = h5::open_group(all, name);
  s.step = h5::read_int64s(g.get(), "step", {1}).front();
  s.time_s = h5::read_doubles(g.get(), "time", {1}).front();
  const auto dims = h5::dataset_dims(h5::open_dataset(g.get(), "value").get());
  if (dims.size() != 3 || dims[0] != 1 || dims[2] != 3)
    throw std::runtime_error(std::string(name) + "/value is not [1][N][3]");
  if (n == static_cast<std::size_t>(-1)) n = dims[1];
  const auto flat = h5::read_doubles(g.get(), "value", {1, n, 3});
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Eigen::Vector3d(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return out;
}

void read_particles(hid_t file, Snapshot& s) {
  const h5::Handle all = h5::open_group(h5::open_group(file, "particles").get(), "all");
  read_box(all.get(), s);
  std::size_t n = static_cast<std::size_t>(-1);  // set by the first frame, enforced on the rest
  s.position_m = read_time_frame(all.get(), "position", n, s);
  s.velocity_m_s = read_time_frame(all.get(), "velocity", n, s);
  s.radius_m = h5::read_doubles(all.get(), "radius", {n});
}

void read_contacts(hid_t file, Snapshot& s) {
  const h5::Handle connectivity = h5::open_group(file, "connectivity");
  std::vector<hsize_t> dims;
  const auto flat = h5::read_uint32s(connectivity.get(), "contacts", dims);
  if (dims.size() != 2 || dims[1] != 2) throw std::runtime_error("connectivity/contacts is not [M][2]");
  const h5::Handle ds = h5::open_dataset(connectivity.get(), "contacts");
  if (h5::read_object_ref_attr_path(ds.get(), "particles_group") != "/particles/all")
    throw std::runtime_error("connectivity/contacts does not refer to /particles/all");
  s.contacts.resize(dims[0]);
  for (std::size_t k = 0; k < dims[0]; ++k) s.contacts[k] = {flat[2 * k], flat[2 * k + 1]};
}

herr_t collect_observable(hid_t group, const char* name, const H5L_info_t*, void* out) {
  try {
    static_cast<Snapshot*>(out)->observables[name] = h5::read_scalar_double(group, name);
    return 0;
  } catch (...) {
    return -1;  // HDF5 iteration cannot carry an exception; the caller reports the failure
  }
}

void read_observables(hid_t file, Snapshot& s) {
  const h5::Handle g = h5::open_group(file, "observables");
  hsize_t index = 0;
  if (H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_observable, &s) < 0)
    throw std::runtime_error("an entry of /observables is not a scalar number");
}

}  // namespace

Snapshot read_h5md(const std::string& path) {
  const h5::QuietErrors quiet;
  try {
    if (!std::filesystem::exists(path)) throw std::runtime_error("no such file");
    if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error("not an HDF5 file");
    const h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open");
    Snapshot s;
    read_h5md_group(file.get(), s);
    read_particles(file.get(), s);
    read_contacts(file.get(), s);
    read_observables(file.get(), s);
    s.parameters_json = h5::read_string_dataset(h5::open_group(file.get(), "parameters").get(), "job_spec");
    return s;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("cannot read H5MD snapshot '" + path + "': " + e.what());
  }
}

}  // namespace adh::snapshot
