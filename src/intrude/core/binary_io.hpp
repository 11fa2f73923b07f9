// Raw binary reads and writes of plain data, vectors of it and strings, for checkpoints and
// snapshots (native byte order; files are read back on the machines that wrote them or alike).
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace intrude::binary {

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& i, T& v) {
  i.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!i) throw std::runtime_error("file is truncated");
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& a) {
  put(o, static_cast<std::uint64_t>(a.size()));
  o.write(reinterpret_cast<const char*>(a.data()),
          static_cast<std::streamsize>(a.size() * sizeof(T)));
}
// Bytes left to read in a seekable stream (the largest value when it cannot tell).
inline std::uint64_t bytes_left(std::istream& i) {
  const std::streampos at = i.tellg();
  if (at < 0) return ~std::uint64_t{0};
  i.seekg(0, std::ios::end);
  const std::streampos end = i.tellg();
  i.seekg(at);
  return end < at ? 0 : static_cast<std::uint64_t>(end - at);
}

template <class T>
void get_vec(std::istream& i, std::vector<T>& a) {
  std::uint64_t n = 0;
  get(i, n);
  // A damaged count must not allocate what the file cannot hold.
  if (n > (1ull << 34) || n * sizeof(T) > bytes_left(i))
    throw std::runtime_error("file is corrupt (array size)");
  a.resize(n);
  i.read(reinterpret_cast<char*>(a.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!i) throw std::runtime_error("file is truncated");
}
inline void put_string(std::ostream& o, const std::string& s) {
  put(o, static_cast<std::uint64_t>(s.size()));
  o.write(s.data(), static_cast<std::streamsize>(s.size()));
}
inline std::string get_string(std::istream& i, std::uint64_t max_size = 1ull << 32) {
  std::uint64_t n = 0;
  get(i, n);
  if (n > max_size || n > bytes_left(i)) throw std::runtime_error("file is corrupt (string size)");
  std::string s(n, '\0');
  i.read(s.data(), static_cast<std::streamsize>(n));
  if (!i) throw std::runtime_error("file is truncated");
  return s;
}

}  // namespace intrude::binary
