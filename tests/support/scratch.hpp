#pragma once
// Scratch directories and files for tests: a fresh directory per test under the system's temp
// directory, removed when the test passed and kept (and named on stderr) when it failed, so
// what a failing daemon left can be read.
#include <filesystem>
#include <string>

namespace adh::test {

// A new, empty directory named after `tag`, the process and a random number.
std::filesystem::path temp_dir(const std::string& tag);

// Removes `dir`, or keeps it and says where when `keep` (the test failed).
void remove_unless_kept(const std::filesystem::path& dir, bool keep);

// A temp_dir for the scope of one test, always removed.
struct TempDir {
  explicit TempDir(const std::string& tag = "scratch") : path(temp_dir(tag)) {}
  ~TempDir() { remove_unless_kept(path, false); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path path;
};

// The whole file as bytes ("" if it cannot be read).
std::string slurp(const std::filesystem::path& p);

}  // namespace adh::test
