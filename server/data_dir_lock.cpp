#include "server/data_dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace adh::server {

DataDirLock::DataDirLock(const std::filesystem::path& dir) {
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot open " + dir.string() + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("another adhpackd is serving " + dir.string() + " (the directory is locked: " +
                             std::strerror(err) + ")");
  }
  std::ofstream(dir / "adhpackd.lock", std::ios::trunc) << ::getpid() << "\n";  // informational only
}

DataDirLock::~DataDirLock() { ::close(fd_); }

}  // namespace adh::server
