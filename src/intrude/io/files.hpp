// Files: atomic writes (temporary file in the same directory, then rename), the bed cache
// directory, and small CSV helpers.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace intrude {

// Writes through `fill` into path.tmp.<pid> and renames it over path, so readers never see a
// half-written file and an interrupted write leaves the old file intact.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(std::ostream&)>& fill, bool binary = false);
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

// bed.cache_dir if set, else $XDG_CACHE_HOME/intrude/beds, else $HOME/.cache/intrude/beds.
std::filesystem::path bed_cache_directory(const std::string& configured);

}  // namespace intrude
