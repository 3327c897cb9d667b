#include "snapshot/h5.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <sstream>
#include <stdexcept>

namespace adh::snapshot::h5 {

// ---- identifiers and errors -------------------------------------------------------------------

Handle::Handle(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
  if (id_ < 0) fail(what);
}
Handle::Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = H5I_INVALID_HID; }
Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = H5I_INVALID_HID;
  }
  return *this;
}
Handle::~Handle() {
  if (id_ >= 0 && closer_) closer_(id_);  // status ignored: a destructor must not throw
}
void Handle::close() {
  if (id_ < 0) return;
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  check(closer_(id), "closing an HDF5 object");
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }

namespace {
herr_t innermost(unsigned n, const H5E_error2_t* err, void* out) {
  if (n == 0 && err->desc) *static_cast<std::string*>(out) = std::string(err->func_name) + ": " + err->desc;
  return 0;
}
}  // namespace

void fail(const std::string& what) {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);  // upward: most specific first
  H5Eclear2(H5E_DEFAULT);
  throw std::runtime_error(detail.empty() ? what : what + " (" + detail + ")");
}

void check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

Handle create_group(hid_t parent, const char* name) {
  return {H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
          std::string("creating group ") + name};
}
Handle open_group(hid_t parent, const char* name) {
  return {H5Gopen2(parent, name, H5P_DEFAULT), H5Gclose, std::string("missing group ") + name};
}
Handle open_dataset(hid_t parent, const char* name) {
  return {H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose, std::string("missing dataset ") + name};
}

// ---- writing ------------------------------------------------------------------------------------

namespace {

Handle simple_space(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return {H5Screate(H5S_SCALAR), H5Sclose, "creating a scalar dataspace"};
  return {H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "creating a dataspace"};
}

hsize_t element_count(const std::vector<hsize_t>& dims) {
  hsize_t n = 1;
  for (const hsize_t d : dims) n *= d;
  return n;
}

// Fixed-length, NUL-terminated UTF-8 strings, the form h5dump and h5py read without surprises.
Handle string_type(std::size_t longest) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "copying the string type");
  check(H5Tset_size(t.get(), longest + 1), "sizing a string type");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLTERM), "setting string padding");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "setting string character set");
  return t;
}

void write_dataset(hid_t parent, const char* name, const std::vector<hsize_t>& dims, hid_t file_type,
                   hid_t mem_type, const void* data) {
  const Handle space = simple_space(dims);
  const Handle ds(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
                  std::string("creating dataset ") + name);
  if (element_count(dims) == 0) return;  // nothing to write; HDF5 rejects a null buffer
  check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), std::string("writing dataset ") + name);
}

void write_attr(hid_t object, const char* name, const std::vector<hsize_t>& dims, hid_t file_type, hid_t mem_type,
                const void* data) {
  const Handle space = simple_space(dims);
  const Handle a(H5Acreate2(object, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                 std::string("creating attribute ") + name);
  check(H5Awrite(a.get(), mem_type, data), std::string("writing attribute ") + name);
}

std::vector<char> packed(const std::vector<std::string>& values, std::size_t width) {
  std::vector<char> buf(values.size() * width, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) std::copy(values[i].begin(), values[i].end(), buf.begin() + i * width);
  return buf;
}

std::size_t longest(const std::vector<std::string>& values) {
  std::size_t n = 0;
  for (const auto& v : values) n = std::max(n, v.size());
  return n;
}

}  // namespace

void write_doubles(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const double* data) {
  write_dataset(parent, name, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data);
}
void write_int64s(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::int64_t* data) {
  write_dataset(parent, name, dims, H5T_STD_I64LE, H5T_NATIVE_INT64, data);
}
void write_uint32s(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::uint32_t* data) {
  write_dataset(parent, name, dims, H5T_STD_U32LE, H5T_NATIVE_UINT32, data);
}
void write_scalar_double(hid_t parent, const char* name, double value) { write_doubles(parent, name, {}, &value); }

void write_string_dataset(hid_t parent, const char* name, const std::string& value) {
  const Handle t = string_type(value.size());
  const auto buf = packed({value}, value.size() + 1);
  write_dataset(parent, name, {}, t.get(), t.get(), buf.data());
}

void write_string_attr(hid_t object, const char* name, const std::string& value) {
  const Handle t = string_type(value.size());
  const auto buf = packed({value}, value.size() + 1);
  write_attr(object, name, {}, t.get(), t.get(), buf.data());
}

void write_string_array_attr(hid_t object, const char* name, const std::vector<std::string>& values) {
  const std::size_t width = longest(values) + 1;
  const Handle t = string_type(width - 1);
  const auto buf = packed(values, width);
  write_attr(object, name, {values.size()}, t.get(), t.get(), buf.data());
}

void write_int_attr(hid_t object, const char* name, const std::vector<int>& values) {
  write_attr(object, name, {values.size()}, H5T_STD_I32LE, H5T_NATIVE_INT, values.data());
}
void write_scalar_int_attr(hid_t object, const char* name, int value) {
  write_attr(object, name, {}, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
}

void write_object_ref_attr(hid_t object, const char* name, hid_t file, const char* target_path) {
  hobj_ref_t ref{};
  check(H5Rcreate(&ref, file, target_path, H5R_OBJECT, -1), std::string("referencing ") + target_path);
  write_attr(object, name, {}, H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, &ref);
}

// ---- reading ------------------------------------------------------------------------------------

namespace {

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::ostringstream s;
  s << '[';
  for (std::size_t i = 0; i < dims.size(); ++i) s << (i ? "][" : "") << dims[i];
  s << ']';
  return dims.empty() ? "[] (scalar)" : s.str();
}

std::vector<hsize_t> space_dims(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail("reading a dataspace rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0) fail("reading dataspace dimensions");
  return dims;
}

Handle open_attr(hid_t object, const char* name) {
  return {H5Aopen(object, name, H5P_DEFAULT), H5Aclose, std::string("missing attribute ") + name};
}

void expect_dims(const char* name, const std::vector<hsize_t>& got, const std::vector<hsize_t>& want) {
  if (got != want)
    throw std::runtime_error(std::string(name) + " has shape " + dims_text(got) + ", expected " + dims_text(want));
}

// Reads fixed- or variable-length strings from an attribute or dataset into std::strings.
template <class ReadFn>
std::vector<std::string> read_strings(hid_t stored_type, std::size_t count, const char* name, ReadFn read) {
  if (H5Tget_class(stored_type) != H5T_STRING) throw std::runtime_error(std::string(name) + " is not a string");
  std::vector<std::string> out(count);
  if (H5Tis_variable_str(stored_type) > 0) {
    std::vector<char*> ptrs(count, nullptr);
    const Handle mem(H5Tcopy(stored_type), H5Tclose, "copying a string type");
    check(read(mem.get(), ptrs.data()), std::string("reading ") + name);
    for (std::size_t i = 0; i < count; ++i) {
      out[i] = ptrs[i] ? ptrs[i] : "";
      H5free_memory(ptrs[i]);
    }
    return out;
  }
  const std::size_t width = H5Tget_size(stored_type);
  std::vector<char> buf(count * width + 1, '\0');
  check(read(stored_type, buf.data()), std::string("reading ") + name);
  for (std::size_t i = 0; i < count; ++i) {
    const char* s = buf.data() + i * width;
    out[i].assign(s, std::find(s, s + width, '\0'));
  }
  return out;
}

std::vector<std::string> attr_strings(hid_t object, const char* name) {
  const Handle a = open_attr(object, name);
  const Handle space(H5Aget_space(a.get()), H5Sclose, "reading an attribute dataspace");
  const Handle type(H5Aget_type(a.get()), H5Tclose, "reading an attribute type");
  const hsize_t n = element_count(space_dims(space.get()));
  return read_strings(type.get(), n, name, [&](hid_t mem, void* buf) { return H5Aread(a.get(), mem, buf); });
}

// A file from outside may declare a dataset of any size: the bytes it stores for it must hold what
// it declares (the writer stores every dataset whole, uncompressed) and no dataset holds more than
// kMaxElements, before anything is allocated. A 9 KB file declaring 30 M spheres was read as 510 MB.
void check_declared_size(hid_t ds, const char* name, hsize_t elements) {
  if (elements > kMaxElements)
    throw std::runtime_error(std::string(name) + " declares " + std::to_string(elements) + " elements, more than the " +
                             std::to_string(kMaxElements) + " a snapshot may hold");
  const Handle type(H5Dget_type(ds), H5Tclose, "reading a dataset type");
  const hsize_t wanted = elements * H5Tget_size(type.get());
  const hsize_t stored = H5Dget_storage_size(ds);
  if (stored < wanted)
    throw std::runtime_error(std::string(name) + " declares " + std::to_string(elements) + " elements (" +
                             std::to_string(wanted) + " bytes) but the file stores " + std::to_string(stored) + " bytes of it");
}

template <class T>
std::vector<T> read_numbers(hid_t parent, const char* name, hid_t mem_type, std::vector<hsize_t>& dims) {
  const Handle ds = open_dataset(parent, name);
  const Handle space(H5Dget_space(ds.get()), H5Sclose, "reading a dataspace");
  dims = space_dims(space.get());
  check_declared_size(ds.get(), name, element_count(dims));
  std::vector<T> out(element_count(dims));
  if (!out.empty())
    check(H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), std::string("reading ") + name);
  return out;
}

}  // namespace

std::vector<hsize_t> dataset_dims(hid_t dataset) {
  const Handle space(H5Dget_space(dataset), H5Sclose, "reading a dataspace");
  return space_dims(space.get());
}

std::vector<double> read_doubles(hid_t parent, const char* name, const std::vector<hsize_t>& expected_dims) {
  std::vector<hsize_t> dims;
  auto out = read_numbers<double>(parent, name, H5T_NATIVE_DOUBLE, dims);
  expect_dims(name, dims, expected_dims);
  return out;
}

std::vector<std::int64_t> read_int64s(hid_t parent, const char* name, const std::vector<hsize_t>& expected_dims) {
  std::vector<hsize_t> dims;
  auto out = read_numbers<std::int64_t>(parent, name, H5T_NATIVE_INT64, dims);
  expect_dims(name, dims, expected_dims);
  return out;
}

std::vector<std::uint32_t> read_uint32s(hid_t parent, const char* name, std::vector<hsize_t>& dims_out) {
  return read_numbers<std::uint32_t>(parent, name, H5T_NATIVE_UINT32, dims_out);
}

double read_scalar_double(hid_t parent, const char* name) { return read_doubles(parent, name, {}).front(); }

std::string read_string_dataset(hid_t parent, const char* name) {
  const Handle ds = open_dataset(parent, name);
  const Handle type(H5Dget_type(ds.get()), H5Tclose, "reading a dataset type");
  expect_dims(name, dataset_dims(ds.get()), {});
  return read_strings(type.get(), 1, name, [&](hid_t mem, void* buf) {
           return H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
         }).front();
}

std::string read_string_attr(hid_t object, const char* name) {
  auto v = attr_strings(object, name);
  if (v.size() != 1) throw std::runtime_error(std::string("attribute ") + name + " is not a single string");
  return v.front();
}

std::vector<std::string> read_string_array_attr(hid_t object, const char* name) { return attr_strings(object, name); }

std::vector<int> read_int_attr(hid_t object, const char* name) {
  const Handle a = open_attr(object, name);
  const Handle space(H5Aget_space(a.get()), H5Sclose, "reading an attribute dataspace");
  std::vector<int> out(element_count(space_dims(space.get())));
  check(H5Aread(a.get(), H5T_NATIVE_INT, out.data()), std::string("reading attribute ") + name);
  return out;
}

std::string read_object_ref_attr_path(hid_t object, const char* name) {
  const Handle a = open_attr(object, name);
  hobj_ref_t ref{};
  check(H5Aread(a.get(), H5T_STD_REF_OBJ, &ref), std::string("reading reference attribute ") + name);
  const Handle target(H5Rdereference2(object, H5P_DEFAULT, H5R_OBJECT, &ref), H5Oclose,
                      std::string("dereferencing attribute ") + name);
  const ssize_t len = H5Iget_name(target.get(), nullptr, 0);
  if (len < 0) fail("naming a referenced object");
  std::string path(static_cast<std::size_t>(len) + 1, '\0');
  H5Iget_name(target.get(), path.data(), path.size());
  path.resize(static_cast<std::size_t>(len));
  return path;
}

namespace {
// HDF5 closes without fsync; a rename is only atomic across a crash once data and name are on disk.
void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw std::runtime_error("cannot open '" + path + "' to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("fsync of '" + path + "' failed: " + std::strerror(err));
}
}  // namespace

void write_atomically(const std::string& path, const char* what, const std::function<void(const std::string&)>& write) {
  const std::string tmp = path + ".tmp";
  const QuietErrors quiet;
  try {
    write(tmp);
    fsync_path(tmp, O_RDONLY);
    std::filesystem::rename(tmp, path);
  } catch (const std::filesystem::filesystem_error& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(std::string("cannot move ") + what + " into place at '" + path + "': " + e.code().message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  const auto dir = std::filesystem::path(path).parent_path();
  fsync_path(dir.empty() ? std::string(".") : dir.string(), O_RDONLY | O_DIRECTORY);
}

}  // namespace adh::snapshot::h5
