#include "tests/support/scratch.hpp"

#include <unistd.h>

#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

namespace adh::test {

std::filesystem::path temp_dir(const std::string& tag) {
  std::random_device rd;
  auto p = std::filesystem::temp_directory_path() /
           ("adhpack-test-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(p);
  return p;
}

void remove_unless_kept(const std::filesystem::path& dir, bool keep) {
  if (keep) {
    std::cerr << "directory kept: " << dir << "\n";
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace adh::test
