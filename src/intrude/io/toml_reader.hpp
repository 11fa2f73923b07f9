// Typed, validated reads out of a toml++ table that remember which keys were read, so that
// every key left over can be reported as unknown. Errors name the key, the value and the rule.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "intrude/io/config.hpp"

namespace intrude {

std::string describe(const toml::node& n);
// toml::parse with a ConfigError "<kind> error: <source>: <what> (line L, column C)".
toml::table parse_toml(const std::string& text, const std::string& source, const char* kind);
// Throws ConfigError "config error: KEY = VALUE: ALLOWED", the key and the value shortened
// (shorten) so that a huge key or value does not make a huge message.
[[noreturn]] void fail(const std::string& key, const std::string& value,
                       const std::string& allowed);
// `text` as a message echoes it: up to 80 characters, longer ones cut there and followed by
// "…(N bytes)"; line breaks shown as \n.
std::string shorten(std::string_view text);
// The word of `candidates` nearest to `word` (at most two edits, or `word` plus or minus one
// trailing 's'), or "" if none is that near: for "did you mean" hints.
std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates);

class Reader {
 public:
  // prefix: how the table is named in messages ("" for the root, "particles[2]" for an element).
  explicit Reader(const toml::table& t, std::string prefix = "")
      : root_(t), prefix_(std::move(prefix)) {}

  const toml::node* get(const std::string& key);
  void number(const std::string& key, double& out, const std::function<bool(double)>& ok = nullptr,
              const char* allowed = "");
  void integer(const std::string& key, std::int64_t& out, std::int64_t lo, std::int64_t hi,
               const char* allowed);
  void boolean(const std::string& key, bool& out);
  void string(const std::string& key, std::string& out);
  bool has(const std::string& key) { return get(key) != nullptr; }
  std::string name(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  // Every key present in the table but never read is an error.
  void reject_unknown() const { walk(root_, ""); }

 private:
  void walk(const toml::table& t, const std::string& prefix) const;
  std::set<std::string> known_sections() const;
  const toml::table& root_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace intrude
