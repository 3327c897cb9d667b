#include "snapshot/checkpoint.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "snapshot/h5.hpp"

namespace adh::snapshot {
namespace {

constexpr const char* kFormatName = "adhpack-checkpoint";

struct Fnv1a {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) hash = (hash ^ p[i]) * 0x100000001b3ull;
  }
  void text(const std::string& s) {
    const std::uint64_t n = s.size();
    bytes(&n, sizeof n);
    bytes(s.data(), s.size());
  }
};

void check_name(const std::string& name) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos)
    throw std::invalid_argument("checkpoint array name '" + name + "' is not a valid HDF5 link name");
}

void write_file(const Checkpoint& c, const std::string& path) {
  const h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating file access properties");
  h5::check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), "choosing the file format");
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                  "cannot create HDF5 file '" + path + "'");
  {
    const h5::Handle head = h5::create_group(file.get(), "checkpoint");
    h5::write_string_attr(head.get(), "format", kFormatName);
    h5::write_scalar_int_attr(head.get(), "format_version", c.format_version);
    h5::write_string_attr(head.get(), "code_version", c.code_version);
    h5::write_string_attr(head.get(), "spec_hash", c.spec_hash);
    h5::write_string_attr(head.get(), "checksum", checkpoint_checksum(c));
    h5::write_string_dataset(head.get(), "job_spec", c.job_spec);
    const h5::Handle reals = h5::create_group(file.get(), "real");
    for (const auto& [name, v] : c.reals) h5::write_doubles(reals.get(), name.c_str(), {v.size()}, v.data());
    const h5::Handle integers = h5::create_group(file.get(), "integer");
    for (const auto& [name, v] : c.integers) {
      std::vector<std::int64_t> stored(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) stored[i] = std::bit_cast<std::int64_t>(v[i]);
      h5::write_int64s(integers.get(), name.c_str(), {v.size()}, stored.data());
    }
    const h5::Handle texts = h5::create_group(file.get(), "text");
    for (const auto& [name, s] : c.texts) h5::write_string_dataset(texts.get(), name.c_str(), s);
  }
  h5::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing '" + path + "'");
  file.close();
}

// The names of a group's links, at most kMaxCheckpointArrays of them.
std::vector<std::string> link_names(hid_t group, const char* what) {
  H5G_info_t info{};
  h5::check(H5Gget_info(group, &info), std::string("reading group ") + what);
  if (info.nlinks > kMaxCheckpointArrays)
    throw std::runtime_error(std::string("group ") + what + " holds " + std::to_string(info.nlinks) +
                             " entries, more than the " + std::to_string(kMaxCheckpointArrays) + " a checkpoint may");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len <= 0 || len > 256) throw std::runtime_error(std::string("an entry of group ") + what + " has a bad name");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  return names;
}

std::vector<hsize_t> one_dimensional(hid_t group, const std::string& name, const char* what) {
  const auto dims = h5::dataset_dims(h5::open_dataset(group, name.c_str()).get());
  if (dims.size() != 1) throw std::runtime_error(std::string(what) + "/" + name + " is not a one-dimensional array");
  return dims;
}

Checkpoint read_file(const std::string& path) {
  const h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open HDF5 file");
  Checkpoint c;
  const h5::Handle head = h5::open_group(file.get(), "checkpoint");
  if (h5::read_string_attr(head.get(), "format") != kFormatName) throw std::runtime_error("not an adhpack checkpoint");
  const auto version = h5::read_int_attr(head.get(), "format_version");
  if (version.size() != 1) throw std::runtime_error("format_version is not one integer");
  c.format_version = version.front();
  if (c.format_version != kCheckpointFormatVersion)
    throw std::runtime_error("checkpoint format version " + std::to_string(c.format_version) + ", this build reads " +
                             std::to_string(kCheckpointFormatVersion));
  c.code_version = h5::read_string_attr(head.get(), "code_version");
  c.spec_hash = h5::read_string_attr(head.get(), "spec_hash");
  const std::string checksum = h5::read_string_attr(head.get(), "checksum");
  c.job_spec = h5::read_string_dataset(head.get(), "job_spec");
  const h5::Handle reals = h5::open_group(file.get(), "real");
  for (const auto& name : link_names(reals.get(), "/real"))
    c.reals[name] = h5::read_doubles(reals.get(), name.c_str(), one_dimensional(reals.get(), name, "/real"));
  const h5::Handle integers = h5::open_group(file.get(), "integer");
  for (const auto& name : link_names(integers.get(), "/integer")) {
    const auto stored = h5::read_int64s(integers.get(), name.c_str(), one_dimensional(integers.get(), name, "/integer"));
    auto& v = c.integers[name];
    v.resize(stored.size());
    for (std::size_t i = 0; i < stored.size(); ++i) v[i] = std::bit_cast<std::uint64_t>(stored[i]);
  }
  const h5::Handle texts = h5::open_group(file.get(), "text");
  for (const auto& name : link_names(texts.get(), "/text")) c.texts[name] = h5::read_string_dataset(texts.get(), name.c_str());
  if (checksum != checkpoint_checksum(c))
    throw std::runtime_error("checksum mismatch: the file's contents are not what was written (corrupt)");
  return c;
}

}  // namespace

std::string checkpoint_checksum(const Checkpoint& c) {
  Fnv1a h;
  h.bytes(&c.format_version, sizeof c.format_version);
  h.text(c.code_version);
  h.text(c.spec_hash);
  h.text(c.job_spec);
  for (const auto& [name, v] : c.reals) h.text(name), h.bytes(v.data(), v.size() * sizeof(double));
  for (const auto& [name, v] : c.integers) h.text(name), h.bytes(v.data(), v.size() * sizeof(std::uint64_t));
  for (const auto& [name, s] : c.texts) h.text(name), h.text(s);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.hash));
  return hex;
}

void write_checkpoint(const Checkpoint& checkpoint, const std::string& path) {
  for (const auto& [name, v] : checkpoint.reals) check_name(name);
  for (const auto& [name, v] : checkpoint.integers) check_name(name);
  for (const auto& [name, v] : checkpoint.texts) check_name(name);
  h5::write_atomically(path, "checkpoint", [&](const std::string& tmp) { write_file(checkpoint, tmp); });
}

Checkpoint read_checkpoint(const std::string& path) {
  const h5::QuietErrors quiet;
  try {
    return read_file(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path + "' refused: " + e.what());
  }
}

}  // namespace adh::snapshot
