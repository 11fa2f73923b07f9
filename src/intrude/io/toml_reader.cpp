// Validated TOML reads (see toml_reader.hpp).
#include "intrude/io/toml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace intrude {

namespace {

// A value as a config would write it: numbers in their shortest round-trip form (0.8, not
// 0.80000000000000004), floats with a point or exponent (0.0), arrays as [a, b].
std::string value_text(const toml::node& n) {
  if (n.is_string()) return '"' + n.value<std::string>().value_or("") + '"';
  if (n.is_table()) return "a table";
  if (const toml::array* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + value_text((*a)[i]);
    return s + "]";
  }
  if (n.is_floating_point()) {
    const double v = n.value<double>().value();
    std::string s = fmt::format("{}", v);
    if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  std::ostringstream s;
  n.visit([&](const auto& v) { s << v; });
  return s.str();
}

}  // namespace

std::string describe(const toml::node& n) {
  return n.is_array() ? "an array " + value_text(n) : value_text(n);
}

toml::table parse_toml(const std::string& text, const std::string& source, const char* kind) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << kind << " error: " << source << ": " << e.description() << " (line "
      << e.source().begin.line << ", column " << e.source().begin.column << ")";
    throw ConfigError(s.str());
  }
}

void fail(const std::string& key, const std::string& value, const std::string& allowed) {
  throw ConfigError(
      fmt::format("config error: {} = {}: {}", shorten(key), shorten(value), allowed));
}

std::string shorten(std::string_view text) {
  constexpr std::size_t kShown = 80;
  std::string s;
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    if (text[i] == '\n')
      s += "\\n";
    else if (text[i] == '\r')
      s += "\\r";
    else
      s += text[i];
  }
  if (text.size() > kShown) {
    // Cut at a character boundary of UTF-8 text.
    while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
    if (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0xC0) s.pop_back();
    s += fmt::format("\u2026({} bytes)", text.size());
  }
  return s;
}

std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates) {
  const auto distance = [](std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    return row[b.size()];
  };
  if (word.size() > 64) return "";
  std::string best;
  std::size_t best_d = 3;
  for (const std::string& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_d && d < std::max<std::size_t>(c.size(), 2)) best = c, best_d = d;
  }
  return best;
}

const toml::node* Reader::get(const std::string& key) {
  known_.insert(key);
  return root_.at_path(key).node();
}

void Reader::number(const std::string& key, double& out, const std::function<bool(double)>& ok,
                    const char* allowed) {
  const toml::node* n = get(key);
  if (!n) return;
  if (!n->is_number()) fail(name(key), describe(*n), "must be a number");
  const double v = n->value<double>().value();
  if (!std::isfinite(v) || (ok && !ok(v))) fail(name(key), describe(*n), allowed);
  out = v;
}

void Reader::integer(const std::string& key, std::int64_t& out, std::int64_t lo, std::int64_t hi,
                     const char* allowed) {
  const toml::node* n = get(key);
  if (!n) return;
  if (!n->is_integer()) fail(name(key), describe(*n), "must be an integer");
  const std::int64_t v = n->value<std::int64_t>().value();
  if (v < lo || v > hi) fail(name(key), describe(*n), allowed);
  out = v;
}

void Reader::boolean(const std::string& key, bool& out) {
  const toml::node* n = get(key);
  if (!n) return;
  if (!n->is_boolean()) fail(name(key), describe(*n), "must be true or false");
  out = n->value<bool>().value();
}

void Reader::string(const std::string& key, std::string& out) {
  const toml::node* n = get(key);
  if (!n) return;
  if (!n->is_string()) fail(name(key), describe(*n), "must be a string");
  out = n->value<std::string>().value();
}

void Reader::walk(const toml::table& t, const std::string& prefix) const {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (known_.count(key)) continue;
    if (v.is_table() && known_sections().count(key)) {
      walk(*v.as_table(), key);
      continue;
    }
    std::string allowed;
    for (const auto& kk : known_) {
      const auto dot = kk.rfind('.');
      const std::string section = dot == std::string::npos ? "" : kk.substr(0, dot);
      if (section == prefix) allowed += (allowed.empty() ? "" : ", ") + kk;
    }
    if (allowed.empty()) {
      for (const auto& s : known_sections()) allowed += (allowed.empty() ? "[" : ", [") + s + "]";
      fail(name(key), describe(v), "unknown section or key; the sections are " + allowed);
    }
    fail(name(key), describe(v), "unknown key; the keys here are " + allowed);
  }
}

std::set<std::string> Reader::known_sections() const {
  std::set<std::string> s;
  for (const auto& k : known_) {
    const auto dot = k.rfind('.');
    if (dot != std::string::npos) s.insert(k.substr(0, dot));
  }
  return s;
}

}  // namespace intrude
