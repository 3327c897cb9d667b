#pragma once
// A real full disk for the tests that need one: a tmpfs of a chosen size mounted at a folder for the
// test's life, and a file that fills it. Shared by the daemon and import tests.
#include <sys/mount.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace adh::test {

// Mounts a tmpfs of `bytes` at `dir` for the test's life (lazy unmount: the daemon may still
// hold files when the test ends). Needs CAP_SYS_ADMIN; ok() is false without it.
class SmallTmpfs {
 public:
  SmallTmpfs(std::filesystem::path dir, std::size_t bytes) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
    const std::string opts = "size=" + std::to_string(bytes);
    ok_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~SmallTmpfs() {
    if (ok_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool ok() const { return ok_; }
  // Writes a file until the filesystem refuses (ENOSPC); returns its path.
  std::filesystem::path fill() const {
    const auto path = dir_ / "filler";
    FILE* f = std::fopen(path.c_str(), "wb");
    static const std::string block(4096, 'x');
    if (f) {
      while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
      }
      std::fclose(f);
    }
    return path;
  }

 private:
  std::filesystem::path dir_;
  bool ok_ = false;
};

}  // namespace adh::test
