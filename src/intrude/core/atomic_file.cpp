// Atomic writes, the checksum seal of binary files, and setting bad files aside.
#include "intrude/core/atomic_file.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <streambuf>

#include "intrude/core/binary_io.hpp"

namespace intrude {

namespace fs = std::filesystem;

namespace {

std::uint32_t crc_update(std::uint32_t crc, const char* data, std::size_t n) {
  // zlib's crc32 takes lengths as uInt: large blocks in pieces.
  while (n > 0) {
    const std::size_t piece = std::min<std::size_t>(n, 1u << 30);
    crc = static_cast<std::uint32_t>(
        crc32(crc, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(piece)));
    data += piece;
    n -= piece;
  }
  return crc;
}

// Passes everything written on to `dest`, counting the bytes and their CRC-32.
class CrcBuf : public std::streambuf {
 public:
  explicit CrcBuf(std::streambuf* dest) : dest_(dest) {
    setp(buf_.data(), buf_.data() + buf_.size());
  }
  std::uint32_t crc() const { return crc_; }
  std::uint64_t count() const { return count_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n < static_cast<std::streamsize>(buf_.size()) / 4) return std::streambuf::xsputn(s, n);
    if (!drain() || !pass(s, static_cast<std::size_t>(n))) return 0;
    return n;
  }
  int sync() override { return drain() && dest_->pubsync() == 0 ? 0 : -1; }

 private:
  bool pass(const char* s, std::size_t n) {
    crc_ = crc_update(crc_, s, n);
    count_ += n;
    return dest_->sputn(s, static_cast<std::streamsize>(n)) == static_cast<std::streamsize>(n);
  }
  bool drain() {
    const auto n = static_cast<std::size_t>(pptr() - pbase());
    setp(buf_.data(), buf_.data() + buf_.size());
    return n == 0 || pass(buf_.data(), n);
  }
  std::streambuf* dest_;
  std::array<char, 1 << 16> buf_{};
  std::uint32_t crc_ = 0;
  std::uint64_t count_ = 0;
};

std::string errno_text() { return errno ? std::string(": ") + std::strerror(errno) : ""; }

}  // namespace

BadFile::BadFile(const fs::path& file, const std::string& why)
    : std::runtime_error(file.string() + ": " + why), path(file), reason(why) {}

void write_atomically(const fs::path& path, const std::function<void(std::ostream&)>& fill,
                      bool binary) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp." + std::to_string(static_cast<long>(getpid()));
  std::error_code ec;
  try {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'" + errno_text());
    errno = 0;
    fill(out);
    out.close();
    if (!out) throw std::runtime_error("error while writing '" + tmp.string() + "'" + errno_text());
    fs::rename(tmp, path, ec);
    if (ec)
      throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                               "': " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  write_atomically(path, [&](std::ostream& o) { o << text; });
}

void write_sealed(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  write_atomically(
      path,
      [&](std::ostream& file) {
        CrcBuf buf(file.rdbuf());
        {
          std::ostream o(&buf);
          fill(o);
          o.flush();
          if (!o) file.setstate(std::ios::badbit);
        }
        binary::put(file, kSealMagic);
        binary::put(file, buf.count());
        binary::put(file, buf.crc());
        binary::put(file, std::uint32_t{0});
      },
      true);
}

void read_sealed(const fs::path& path, const std::function<bool(std::istream&)>& parse) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadFile(path, "cannot be opened" + errno_text());
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const char* unsealed = " (truncated, damaged, or written by an older intrude without a checksum)";
  if (size < static_cast<std::streamoff>(kSealTrailerBytes))
    throw BadFile(path, "too short for its checksum trailer" + std::string(unsealed));
  const auto content = static_cast<std::uint64_t>(size) - kSealTrailerBytes;
  in.seekg(static_cast<std::streamoff>(content));
  std::uint64_t magic = 0, length = 0;
  std::uint32_t crc = 0, zero = 0;
  binary::get(in, magic);
  binary::get(in, length);
  binary::get(in, crc);
  binary::get(in, zero);
  if (magic != kSealMagic) throw BadFile(path, "no checksum trailer" + std::string(unsealed));
  if (length != content || zero != 0)
    throw BadFile(path, "the checksum trailer does not match the file's length (damaged)");
  in.seekg(0);
  std::uint32_t sum = 0;
  std::array<char, 1 << 16> block{};
  for (std::uint64_t left = content; left > 0;) {
    const std::size_t n = std::min<std::uint64_t>(left, block.size());
    if (!in.read(block.data(), static_cast<std::streamsize>(n)))
      throw BadFile(path, "cannot be read to its end");
    sum = crc_update(sum, block.data(), n);
    left -= n;
  }
  if (sum != crc) throw BadFile(path, "checksum mismatch: the content is damaged");
  in.seekg(0);
  bool whole = false;
  try {
    whole = parse(in);
  } catch (const BadFile&) {
    throw;
  } catch (const std::exception& e) {
    throw BadFile(path, e.what());
  }
  if (whole && (!in || static_cast<std::uint64_t>(in.tellg()) != content))
    throw BadFile(path, "the content does not end where its records do");
}

fs::path set_aside(const fs::path& path) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  fs::path target = path.string() + ".bad-" + stamp;
  for (int k = 2; fs::exists(target); ++k)
    target = path.string() + ".bad-" + stamp + "-" + std::to_string(k);
  std::error_code ec;
  fs::rename(path, target, ec);
  return ec ? fs::path{} : target;
}

}  // namespace intrude
