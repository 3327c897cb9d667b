#pragma once
// Private to common/snapshot: RAII for hid_t and the few typed reads and writes the H5MD layout
// needs. Every failure becomes a std::runtime_error carrying HDF5's own innermost message.

#include <hdf5.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace adh::snapshot::h5 {

// Owns one HDF5 identifier; closes it once, never throws from the destructor.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer, const std::string& what);  // throws if id < 0
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  ~Handle();
  hid_t get() const { return id_; }
  void close();  // explicit close that reports failure (the file's last flush happens here)

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Turns HDF5's automatic stderr printing off for the scope (per thread in a thread-safe build)
// so errors reach the caller as exceptions only.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// Writes a file whole or not at all: `write` fills path + ".tmp", which is synced, renamed into place and
// its directory synced (HDF5 closes without fsync; a rename is atomic across a crash only once data and
// name are on disk), with HDF5's printing off. The temporary file is removed on any failure; `what`
// names the file in the error ("snapshot", "checkpoint").
void write_atomically(const std::string& path, const char* what, const std::function<void(const std::string&)>& write);

[[noreturn]] void fail(const std::string& what);  // appends HDF5's error stack text
void check(herr_t status, const std::string& what);

// The most numbers one dataset of a snapshot may hold: the velocities of the job schema's largest
// bed (200 000 spheres x 3), with room for a contact list of 12 per sphere.
inline constexpr hsize_t kMaxElements = 200000ull * 24;

Handle create_group(hid_t parent, const char* name);
Handle open_group(hid_t parent, const char* name);
Handle open_dataset(hid_t parent, const char* name);

// Datasets of doubles / integers with the given shape; a zero-sized shape is allowed.
void write_doubles(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const double* data);
void write_int64s(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::int64_t* data);
void write_uint32s(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::uint32_t* data);
void write_scalar_double(hid_t parent, const char* name, double value);
void write_string_dataset(hid_t parent, const char* name, const std::string& value);

void write_string_attr(hid_t object, const char* name, const std::string& value);
void write_string_array_attr(hid_t object, const char* name, const std::vector<std::string>& values);
void write_int_attr(hid_t object, const char* name, const std::vector<int>& values);  // shape [n]
void write_scalar_int_attr(hid_t object, const char* name, int value);
void write_object_ref_attr(hid_t object, const char* name, hid_t file, const char* target_path);

std::vector<hsize_t> dataset_dims(hid_t dataset);
std::vector<double> read_doubles(hid_t parent, const char* name, const std::vector<hsize_t>& expected_dims);
std::vector<std::int64_t> read_int64s(hid_t parent, const char* name, const std::vector<hsize_t>& expected_dims);
std::vector<std::uint32_t> read_uint32s(hid_t parent, const char* name, std::vector<hsize_t>& dims_out);
double read_scalar_double(hid_t parent, const char* name);
std::string read_string_dataset(hid_t parent, const char* name);

std::string read_string_attr(hid_t object, const char* name);
std::vector<std::string> read_string_array_attr(hid_t object, const char* name);
std::vector<int> read_int_attr(hid_t object, const char* name);
std::string read_object_ref_attr_path(hid_t object, const char* name);

}  // namespace adh::snapshot::h5
