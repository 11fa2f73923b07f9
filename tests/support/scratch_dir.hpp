// An empty directory of a test's own under the system's temporary directory (named after the
// test and the process, so that tests run side by side do not share it).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace intrude::testing {

inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("intrude_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace intrude::testing
