// Cache locations, file locks and the writability check.
#include "intrude/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace intrude {

namespace fs = std::filesystem;

fs::path bed_cache_directory(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "intrude" / "beds";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "intrude" / "beds";
  return fs::path(".intrude-cache") / "beds";
}

FileLock::FileLock(FileLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }

FileLock& FileLock::operator=(FileLock&& o) noexcept {
  if (this != &o) {
    unlock();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

FileLock::~FileLock() { unlock(); }

void FileLock::unlock() {
  if (fd_ < 0) return;
  flock(fd_, LOCK_UN);
  close(fd_);
  fd_ = -1;
}

int FileLock::open_file(const fs::path& path) {
  unlock();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot open the lock file '" + path.string() +
                             "': " + std::strerror(errno));
  return fd;
}

void FileLock::take(int fd) {
  fd_ = fd;
  const std::string pid = std::to_string(static_cast<long>(getpid())) + "\n";
  if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the id; only the message of a second process is poorer.
  }
}

bool FileLock::try_lock(const fs::path& path) {
  const int fd = open_file(path);
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  take(fd);
  return true;
}

void FileLock::lock(const fs::path& path) {
  const int fd = open_file(path);
  while (flock(fd, LOCK_EX) != 0)
    if (errno != EINTR) {
      const int err = errno;
      close(fd);
      throw std::runtime_error("cannot lock '" + path.string() + "': " + std::strerror(err));
    }
  take(fd);
}

std::string lock_holder(const fs::path& path) {
  std::ifstream in(path);
  long pid = 0;
  return in >> pid && pid > 0 ? std::to_string(pid) : "?";
}

std::string writable_directory_problem(const fs::path& dir) {
  // The directory, or the nearest of its parents that exists: where the first file or
  // directory would be made.
  std::error_code ec;
  fs::path at = dir.empty() ? fs::path(".") : dir;
  while (!fs::exists(at, ec) && at.has_relative_path() && at.has_parent_path() &&
         at.parent_path() != at)
    at = at.parent_path();
  if (!fs::exists(at, ec)) at = ".";
  if (!fs::is_directory(at, ec))
    return at == dir ? "is not a directory"
                     : "cannot be made: '" + at.string() + "' is not a directory";
  const fs::path probe =
      at / (".intrude-write-test." + std::to_string(static_cast<long>(getpid())));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    return (at == dir ? std::string("is not writable: ")
                      : "cannot be made in '" + at.string() + "': ") +
           std::strerror(errno);
  close(fd);
  fs::remove(probe, ec);
  return "";
}

}  // namespace intrude
