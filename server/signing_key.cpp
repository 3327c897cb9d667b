#include "server/signing_key.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

namespace adh::server {
namespace fs = std::filesystem;

namespace {
std::string mode_text(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

// `bytes` into a new file `path` of mode `mode` (exactly, whatever the umask), fsynced.
void write_new_file(const fs::path& path, const std::string& bytes, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw SigningKeyError("cannot create " + path.string() + ": " + std::strerror(errno));
  int err = ::fchmod(fd, mode) == 0 ? 0 : errno;
  for (std::size_t done = 0; err == 0 && done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) err = n < 0 ? errno : EIO;
    else done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(path.c_str());
    throw SigningKeyError("cannot write " + path.string() + ": " + std::strerror(err));
  }
}

std::string temp_name(const char* base) {
  std::random_device rd;
  return std::string(".") + base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(rd());
}
}  // namespace

std::optional<bundle::SigningKey> load_signing_key(const fs::path& data) {
  const fs::path path = data / kSigningKeyFile;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return std::nullopt;
    throw SigningKeyError("cannot read " + path.string() + ": " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) throw SigningKeyError(path.string() + " is not a regular file");
  if ((st.st_mode & 077) != 0)
    throw SigningKeyError("the private key " + path.string() + " is open to group or others (mode " + mode_text(st.st_mode) +
                          "): anyone who reads it can sign bundles as this lab; `chmod 600 " + path.string() +
                          "` if no one else has read it, else make a new key and have the labs that trust this one untrust it");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw SigningKeyError("cannot read " + path.string());
  try {
    return bundle::SigningKey::from_pem(text.str());
  } catch (const bundle::BundleError& e) {
    throw SigningKeyError(path.string() + " is not this daemon's signing key: " + e.what());
  }
}

bundle::SigningKey generate_signing_key(const fs::path& data) {
  if (!fs::is_directory(data))
    throw SigningKeyError(data.string() + " is not a directory (give the daemon's --data directory, or make it first)");
  const fs::path key_path = data / kSigningKeyFile;
  const std::string exists = data.string() + " already has a signing key (" + key_path.string() +
                             "): the labs that trust it would not trust what a new one signs. "
                             "`adhpackd key show` prints it; to replace it anyway, remove the file first";
  if (fs::exists(fs::symlink_status(key_path))) throw SigningKeyError(exists);
  const bundle::SigningKey key = bundle::SigningKey::generate();
  const fs::path tmp = data / temp_name(kSigningKeyFile);
  write_new_file(tmp, key.private_pem(), 0600);
  if (::link(tmp.c_str(), key_path.c_str()) != 0) {  // never over an existing key, even one made meanwhile
    const int err = errno;
    ::unlink(tmp.c_str());
    if (err == EEXIST) throw SigningKeyError(exists);
    throw SigningKeyError("cannot make " + key_path.string() + ": " + std::strerror(err));
  }
  ::unlink(tmp.c_str());
  const fs::path pub_tmp = data / temp_name(kPublicKeyFile);
  write_new_file(pub_tmp, key.public_key_base64() + "\n", 0644);
  std::error_code ec;
  fs::rename(pub_tmp, data / kPublicKeyFile, ec);
  if (ec) {
    fs::remove(pub_tmp, ec);
    throw SigningKeyError("made " + key_path.string() + " but cannot write " + (data / kPublicKeyFile).string() + ": " +
                          ec.message() + " (`adhpackd key show` prints the public key)");
  }
  return key;
}

}  // namespace adh::server
