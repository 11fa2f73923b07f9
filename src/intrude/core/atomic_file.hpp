// Files written whole or not at all, binary files sealed by a checksum, and files that failed
// verification set aside. Every file intrude reads back (bed cache, checkpoints, snapshots) is
// sealed: its content, then a trailer that says how long the content is and its CRC-32.
//
// Sealed layout: content | u64 "INTRSEAL" | u64 content length | u32 CRC-32 (zlib) | u32 0
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

namespace intrude {

inline constexpr std::uint64_t kSealMagic = 0x4c41455352544e49ull;  // "INTRSEAL"
inline constexpr std::size_t kSealTrailerBytes = 24;

// A file that failed verification: which one, and what is wrong with it.
class BadFile : public std::runtime_error {
 public:
  BadFile(const std::filesystem::path& file, const std::string& why);
  std::filesystem::path path;
  std::string reason;
};

// Writes through `fill` into <path>.tmp.<pid> and renames it over path, so that readers never
// see a half-written file, an interrupted write leaves the old file intact and two processes
// never share a temporary. On any failure the temporary is removed: an exception of `fill`
// passes through, a failed write (full disk, no permission) or rename throws a
// std::runtime_error naming the path and the reason.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(std::ostream&)>& fill, bool binary = false);
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

// write_atomically of a binary file with the seal trailer after what `fill` writes.
void write_sealed(const std::filesystem::path& path,
                  const std::function<void(std::ostream&)>& fill);
// Checks the seal (length and CRC-32 of the content), then reads the content with `parse`,
// which returns true when it read all of it (false: it stopped early on purpose, e.g. at a
// checkpoint of another config). Throws BadFile naming the path and the reason when the seal
// is missing or wrong, when `parse` throws (a std::exception: its message is the reason) or
// when it returns true short of the seal's end.
void read_sealed(const std::filesystem::path& path,
                 const std::function<bool(std::istream&)>& parse);

// Renames a file that failed verification to <path>.bad-<UTC date and time> (with -2, -3, ...
// if that exists), never deleting it. Returns the new name, or an empty path if the rename
// failed (the file is then left where it is).
std::filesystem::path set_aside(const std::filesystem::path& path);

}  // namespace intrude
