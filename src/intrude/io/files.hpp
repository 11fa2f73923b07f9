// Files: atomic writes (core/atomic_file.hpp), the bed cache directory, locks that keep a second
// process out of an output directory or a bed being prepared, and the check that the places a
// run writes to are writable before it starts.
#pragma once

#include <filesystem>
#include <string>

#include "intrude/core/atomic_file.hpp"

namespace intrude {

// bed.cache_dir if set, else $XDG_CACHE_HOME/intrude/beds, else $HOME/.cache/intrude/beds.
std::filesystem::path bed_cache_directory(const std::string& configured);

// An exclusive lock (flock) on a file, held until the FileLock is destroyed or the process
// ends: a killed process leaves no stale lock. The holder writes its process id into the file.
class FileLock {
 public:
  FileLock() = default;
  FileLock(FileLock&& o) noexcept;
  FileLock& operator=(FileLock&& o) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  // Opens (creating) `path` and takes the lock without waiting: false when another process (or
  // another FileLock of this one) holds it. Throws std::runtime_error if the file cannot be
  // opened.
  bool try_lock(const std::filesystem::path& path);
  // The same, waiting for the holder to let go.
  void lock(const std::filesystem::path& path);
  void unlock();
  bool held() const { return fd_ >= 0; }

 private:
  int open_file(const std::filesystem::path& path);
  void take(int fd);
  int fd_ = -1;
};

// The process id the holder wrote into a lock file ("?" if it cannot be read).
std::string lock_holder(const std::filesystem::path& path);

// Empty if files can be written in `dir`, or `dir` can be made in the nearest of its parents
// that exists; else why not. Nothing is made: a probe file is created there and removed (so
// that the answer holds for any user, root included, and any file system).
std::string writable_directory_problem(const std::filesystem::path& dir);

}  // namespace intrude
