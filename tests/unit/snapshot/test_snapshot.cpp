// H5MD 1.1 snapshot: the file holds exactly what was given (checked with the raw HDF5 C API, not
// with our reader), the write is atomic (no .tmp left), failures are clear, h5dump parses it.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "snapshot/snapshot.hpp"
#include "tests/support/scratch.hpp"

namespace adh::snapshot {
namespace {

namespace fs = std::filesystem;

Snapshot few_spheres() {
  Snapshot s;
  s.creator_version = "0.1.0+test";
  s.box_side_m = 2.0e-4;
  s.box_height_m = 3.5e-4;
  s.position_m = {{1e-5, 2e-5, 1e-5}, {3.1e-5, 2e-5, 1.0000001e-5}, {1.99e-4, 5e-5, 2.7e-5}, {0.0, 1e-4, 4.4e-5}};
  s.velocity_m_s = {{0.0, 0.0, -0.5}, {1e-3, -2e-3, 0.0}, {0.0, 0.0, 0.0}, {-1.25, 0.5, 3.0}};
  s.radius_m = {1e-5, 1e-5, 1e-5, 1e-5};
  s.contacts = {{0, 1}, {2, 3}, {0, 3}};
  s.time_s = 1.234e-3;
  s.step = 98765432101LL;  // beyond 32 bits
  s.observables = {{"phi", 0.1234567890123}, {"z_mean", 2.5}};
  s.parameters_json = R"({"n":4,"name":"µm beds"})";  // UTF-8 survives
  return s;
}

using adh::test::TempDir;

// ---- raw HDF5 readers, deliberately independent of the library's own reader ----------------

std::vector<double> raw_doubles(hid_t file, const char* path, std::vector<hsize_t>& dims) {
  const hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
  EXPECT_GE(ds, 0) << path;
  const hid_t sp = H5Dget_space(ds);
  dims.assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(sp)), 0);
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(ds);
  return v;
}

std::string raw_string_attr(hid_t file, const char* object, const char* name) {
  const hid_t a = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << " @" << name;
  const hid_t t = H5Aget_type(a);
  EXPECT_EQ(H5Tget_class(t), H5T_STRING);
  std::string buf(H5Tget_size(t), '\0');
  H5Aread(a, t, buf.data());
  H5Tclose(t);
  H5Aclose(a);
  return buf.substr(0, buf.find('\0'));
}

TEST(Snapshot, FileHoldsEveryFieldExactlyInTheH5mdLayout) {
  TempDir dir;
  const auto path = (dir.path / "bed.h5").string();
  const Snapshot s = few_spheres();
  write_h5md(s, path);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp")) << "the temporary file must be renamed away";

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  int version[2] = {0, 0};
  const hid_t va = H5Aopen_by_name(f, "/h5md", "version", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(va, H5T_NATIVE_INT, version);
  H5Aclose(va);
  EXPECT_EQ(version[0], 1);
  EXPECT_EQ(version[1], 1);
  EXPECT_EQ(raw_string_attr(f, "/h5md/author", "name"), "adhpack");
  EXPECT_EQ(raw_string_attr(f, "/h5md/creator", "name"), "adhpack");
  EXPECT_EQ(raw_string_attr(f, "/h5md/creator", "version"), s.creator_version);

  // Box: dimension 3, boundary as three fixed-length strings, edges [L, L, H].
  int dimension = 0;
  const hid_t da = H5Aopen_by_name(f, "/particles/all/box", "dimension", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(da, H5T_NATIVE_INT, &dimension);
  H5Aclose(da);
  EXPECT_EQ(dimension, 3);
  const hid_t ba = H5Aopen_by_name(f, "/particles/all/box", "boundary", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t bt = H5Aget_type(ba);
  EXPECT_EQ(H5Tis_variable_str(bt), 0) << "boundary must be fixed-length strings";
  const std::size_t width = H5Tget_size(bt);
  std::string bbuf(3 * width, '\0');
  H5Aread(ba, bt, bbuf.data());
  H5Tclose(bt);
  H5Aclose(ba);
  EXPECT_STREQ(bbuf.c_str(), "periodic");
  EXPECT_STREQ(bbuf.c_str() + width, "periodic");
  EXPECT_STREQ(bbuf.c_str() + 2 * width, "none");
  std::vector<hsize_t> dims;
  EXPECT_EQ(raw_doubles(f, "/particles/all/box/edges", dims), (std::vector<double>{2.0e-4, 2.0e-4, 3.5e-4}));

  // Time-dependent position and velocity: value [1][N][3], step and time [1].
  for (const char* name : {"position", "velocity"}) {
    const auto& want = std::string(name) == "position" ? s.position_m : s.velocity_m_s;
    const auto value = raw_doubles(f, (std::string("/particles/all/") + name + "/value").c_str(), dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{1, 4, 3})) << name;
    for (std::size_t i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(value[3 * i + k], want[i][k]) << name << i << k;
    EXPECT_EQ(raw_doubles(f, (std::string("/particles/all/") + name + "/time").c_str(), dims),
              std::vector<double>{s.time_s});
    std::int64_t step = 0;
    const hid_t sd = H5Dopen2(f, (std::string("/particles/all/") + name + "/step").c_str(), H5P_DEFAULT);
    H5Dread(sd, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &step);
    H5Dclose(sd);
    EXPECT_EQ(step, s.step);
  }
  EXPECT_EQ(raw_doubles(f, "/particles/all/radius", dims), s.radius_m);
  EXPECT_EQ(dims, std::vector<hsize_t>{4});

  // Contacts [M][2] and the reference back to the particles group.
  const hid_t cd = H5Dopen2(f, "/connectivity/contacts", H5P_DEFAULT);
  std::vector<std::uint32_t> flat(6);
  H5Dread(cd, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data());
  EXPECT_EQ(flat, (std::vector<std::uint32_t>{0, 1, 2, 3, 0, 3}));
  hobj_ref_t ref{};
  const hid_t ra = H5Aopen(cd, "particles_group", H5P_DEFAULT);
  H5Aread(ra, H5T_STD_REF_OBJ, &ref);
  H5Aclose(ra);
  const hid_t target = H5Rdereference2(cd, H5P_DEFAULT, H5R_OBJECT, &ref);
  char name[64] = {};
  H5Iget_name(target, name, sizeof name);
  EXPECT_STREQ(name, "/particles/all");
  H5Oclose(target);
  H5Dclose(cd);

  EXPECT_EQ(raw_doubles(f, "/observables/phi", dims), std::vector<double>{0.1234567890123});
  EXPECT_TRUE(dims.empty()) << "observables are scalar datasets";
  EXPECT_EQ(raw_doubles(f, "/observables/z_mean", dims), std::vector<double>{2.5});
  const hid_t jd = H5Dopen2(f, "/parameters/job_spec", H5P_DEFAULT);
  const hid_t jt = H5Dget_type(jd);
  std::string json(H5Tget_size(jt), '\0');
  H5Dread(jd, jt, H5S_ALL, H5S_ALL, H5P_DEFAULT, json.data());
  H5Tclose(jt);
  H5Dclose(jd);
  EXPECT_EQ(json.substr(0, json.find('\0')), s.parameters_json);
  H5Fclose(f);
}

TEST(Snapshot, ReaderRoundTripsEveryField) {
  TempDir dir;
  const auto path = (dir.path / "bed.h5").string();
  const Snapshot s = few_spheres();
  write_h5md(s, path);
  write_h5md(s, path);  // overwriting an existing snapshot is a plain replace
  const Snapshot r = read_h5md(path);
  EXPECT_EQ(r.author, s.author);
  EXPECT_EQ(r.creator, s.creator);
  EXPECT_EQ(r.creator_version, s.creator_version);
  EXPECT_EQ(r.box_side_m, s.box_side_m);
  EXPECT_EQ(r.box_height_m, s.box_height_m);
  EXPECT_EQ(r.position_m, s.position_m);
  EXPECT_EQ(r.velocity_m_s, s.velocity_m_s);
  EXPECT_EQ(r.radius_m, s.radius_m);
  EXPECT_EQ(r.contacts, s.contacts);
  EXPECT_EQ(r.time_s, s.time_s);
  EXPECT_EQ(r.step, s.step);
  EXPECT_EQ(r.observables, s.observables);
  EXPECT_EQ(r.parameters_json, s.parameters_json);
}

TEST(Snapshot, EmptyBedAndEmptyStringsRoundTrip) {
  TempDir dir;
  const auto path = (dir.path / "empty.h5").string();
  Snapshot s;
  s.box_side_m = 1.0;
  s.box_height_m = 2.0;
  write_h5md(s, path);
  const Snapshot r = read_h5md(path);
  EXPECT_TRUE(r.position_m.empty());
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(r.observables.empty());
  EXPECT_EQ(r.parameters_json, "");
  EXPECT_EQ(r.creator_version, "");
}

TEST(Snapshot, UnwritableDirectoryThrowsAClearErrorAndLeavesNothing) {
  TempDir dir;
  // Runs as root in CI, so permissions cannot make a directory unwritable: use a missing one.
  const auto path = (dir.path / "no" / "such" / "dir" / "bed.h5").string();
  try {
    write_h5md(few_spheres(), path);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ".tmp"), std::string::npos) << what;
    EXPECT_NE(what.find("cannot create"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(Snapshot, InconsistentSnapshotIsRefusedBeforeAnyFileExists) {
  TempDir dir;
  const auto path = (dir.path / "bad.h5").string();
  Snapshot s = few_spheres();
  s.radius_m.pop_back();
  EXPECT_THROW(write_h5md(s, path), std::invalid_argument);
  s = few_spheres();
  s.contacts.push_back({1, 4});
  EXPECT_THROW(write_h5md(s, path), std::invalid_argument);
  s = few_spheres();
  s.observables["a/b"] = 1.0;
  EXPECT_THROW(write_h5md(s, path), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(Snapshot, ReaderNamesThePathAndTheProblem) {
  TempDir dir;
  const auto missing = (dir.path / "missing.h5").string();
  try {
    read_h5md(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const auto text = (dir.path / "text.h5").string();
  std::ofstream(text) << "not hdf5";
  EXPECT_THROW(read_h5md(text), std::runtime_error);
  // A valid HDF5 file without the H5MD groups: the message says what is missing.
  const auto bare = (dir.path / "bare.h5").string();
  H5Fclose(H5Fcreate(bare.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  try {
    read_h5md(bare);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("h5md"), std::string::npos) << e.what();
  }
}

TEST(Snapshot, H5dumpParsesTheFile) {
  const std::string h5dump = ADH_H5DUMP;
  if (h5dump.empty() || h5dump.find("NOTFOUND") != std::string::npos) GTEST_SKIP() << "h5dump not installed";
  TempDir dir;
  const auto path = (dir.path / "bed.h5").string();
  write_h5md(few_spheres(), path);
  FILE* pipe = ::popen((h5dump + " -H '" + path + "' 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  EXPECT_EQ(::pclose(pipe), 0) << out;
  for (const char* item : {"GROUP \"h5md\"", "ATTRIBUTE \"boundary\"", "DATASET \"value\"", "DATASET \"contacts\"",
                           "ATTRIBUTE \"particles_group\"", "DATASET \"job_spec\"", "( 1, 4, 3 )"})
    EXPECT_NE(out.find(item), std::string::npos) << item << "\n" << out;
}

}  // namespace
}  // namespace adh::snapshot
