// Config reading and writing for `intrude run`, driven by the key table of config_schema.cpp.
#include "intrude/io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "intrude/core/version.hpp"
#include "intrude/io/body_spec.hpp"
#include "intrude/io/config_schema.hpp"
#include "intrude/io/toml_reader.hpp"

namespace intrude {

namespace {

using nlohmann::json;

bool is_section(std::string_view name) {
  const auto s = config_sections();
  return std::find(s.begin(), s.end(), name) != s.end();
}

// " (did you mean NAME?)" for the nearest of `names`, or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& names) {
  const std::string near = nearest_word(word, names);
  return near.empty() ? "" : " (did you mean " + near + "?)";
}

// An unknown key (or, `table`, a table of the root: an unknown section), with the keys or
// sections there are and the nearest of them.
[[noreturn]] void unknown_key(const std::string& key, const std::string& value,
                              bool table = false) {
  const auto dot = key.rfind('.');
  const std::string section = dot == std::string::npos ? "" : key.substr(0, dot);
  if (is_section(section)) {
    std::string names;
    std::vector<std::string> list;
    for (const KeyDef& k : config_keys())
      if (k.section() == section) {
        names += (names.empty() ? "" : ", ") + std::string(k.name());
        list.emplace_back(k.name());
      }
    fail(key, value,
         fmt::format("unknown key{}; the keys of [{}] are {} (docs/config.md)",
                     did_you_mean(key.substr(dot + 1), list), section, names));
  }
  std::string sections;
  std::vector<std::string> list;
  for (std::string_view s : config_sections()) {
    sections += fmt::format("{}[{}]", sections.empty() ? "" : ", ", s);
    list.emplace_back(s);
  }
  const std::string first = key.substr(0, key.find('.'));
  const std::string hint = did_you_mean(first, list);
  if (table)
    fail(key, value,
         fmt::format("unknown table [{}]{}; the sections are {}", shorten(key),
                     hint.empty() ? "" : " (did you mean [" + nearest_word(first, list) + "]?)",
                     sections));
  fail(key, value,
       fmt::format("unknown {}{}; the sections are {}",
                   dot == std::string::npos ? "section or key" : "section [" + shorten(first) + "]",
                   hint, sections));
}

// Every key in the TOML must be in the table, every section a table.
void check_keys_known(const toml::table& t, const std::string& prefix) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (find_config_key(key)) continue;
    if (prefix.empty() && is_section(key)) {
      if (!v.is_table()) fail(key, describe(v), "must be a table: the section [" + key + "]");
      check_keys_known(*v.as_table(), key);
      continue;
    }
    unknown_key(key, describe(v), prefix.empty() && v.is_table());
  }
}

[[noreturn]] void bad_value(const KeyDef& k, const toml::node& n) {
  fail(std::string(k.key), describe(n), fmt::format("must be {} ({})", k.rule(), k.help));
}

// The resolved value of a key from its TOML node, checked against the key's type and values.
json read_value(const KeyDef& k, const toml::node& n) {
  const auto number = [&](const toml::node& e) {
    if (!e.is_number()) bad_value(k, n);
    const double v = e.value<double>().value();
    if (!std::isfinite(v) || !k.allowed.contains(v)) bad_value(k, n);
    return v;
  };
  const auto integer = [&](const toml::node& e) {
    if (!e.is_integer()) bad_value(k, n);
    const std::int64_t v = e.value<std::int64_t>().value();
    if (!k.allowed.contains(static_cast<double>(v))) bad_value(k, n);
    return v;
  };
  const toml::array* a = n.as_array();
  switch (k.type) {
    case KeyType::kNumber:
      return number(n);
    case KeyType::kInteger:
      return integer(n);
    case KeyType::kBoolean:
      if (!n.is_boolean()) bad_value(k, n);
      return n.value<bool>().value();
    case KeyType::kString:
      if (!n.is_string()) bad_value(k, n);
      return n.value<std::string>().value();
    case KeyType::kChoice: {
      const std::string word = n.value<std::string>().value_or("");
      if (!n.is_string() || std::find(k.choices.begin(), k.choices.end(), word) == k.choices.end())
        bad_value(k, n);
      return word;
    }
    case KeyType::kNumberPair:
      if (!a || a->size() != 2) bad_value(k, n);
      return json::array({number((*a)[0]), number((*a)[1])});
    case KeyType::kIntegerPair:
      if (!a || a->size() != 2) bad_value(k, n);
      return json::array({integer((*a)[0]), integer((*a)[1])});
    case KeyType::kNumberList: {
      if (!a) bad_value(k, n);
      json list = json::array();
      for (const auto& e : *a) list.push_back(number(e));
      return list;
    }
  }
  bad_value(k, n);
}

// A validated RunConfig from a table of config keys: the given keys, then the defaults taken
// from other keys or derived, then the rules between keys; `[[intruders]]` tables (an array
// where the paper's rods have the table [intruders]) are read by io/body_spec.cpp, relative
// mesh paths from `base_dir`.
RunConfig resolve(const toml::table& given_root, const std::string& base_dir = "") {
  const toml::node* bodies = given_root.get("intruders");
  if (bodies && !bodies->is_array()) bodies = nullptr;
  toml::table without_bodies;
  if (bodies) {
    without_bodies = given_root;
    without_bodies.erase("intruders");
  }
  const toml::table& root = bodies ? without_bodies : given_root;
  check_keys_known(root, "");
  RunConfig c;
  GivenKeys given;
  for (const KeyDef& k : config_keys())
    if (const toml::node* n = root.at_path(k.key).node()) {
      k.assign(c, read_value(k, *n));
      given.add(k.key);
    }
  for (const KeyDef& k : config_keys()) {
    if (given(k.key)) continue;
    if (!k.same_as.empty())
      k.assign(c, find_config_key(k.same_as)->value(c));
    else if (k.derive)
      k.derive(c, given);
  }
  if (bodies) {
    c.bodies = read_body_specs(*bodies->as_array(), base_dir, c.container);
    const double floor_gap = c.container.fill_height - 2.0 * c.particles.largest_diameter();
    for (std::size_t i = 0; i < c.bodies.size(); ++i)
      if (c.bodies[i].depth >= floor_gap)
        fail(fmt::format("intruders[{}].depth", i), fmt::format("{}", c.bodies[i].depth),
             fmt::format("must leave at least two particle diameters above the floor: < {} m "
                         "(container.fill_height - 2 d)",
                         floor_gap));
    if (c.run.duration == 0.0 && std::none_of(c.bodies.begin(), c.bodies.end(),
                                              [](const BodySpec& b) { return b.depth > 0; }))
      fail("run.duration", "0",
           "must be > 0 (s) when no [[intruders]] body has a depth at which the run ends");
  }
  // After the bodies: the estimate of the run (rule of run.allow_large) needs them.
  for (const KeyRelation& r : config_relations())
    if (!bodies || !r.key.starts_with("intruders.")) r.check(c, given);
  return c;
}

// Whether `key` is a dotted name: words of letters, digits, - and _ (a body's key may start
// with intruders[i].).
bool key_syntax(const std::string& key) {
  std::string rest = key;
  if (rest.starts_with("intruders[")) {
    const auto close = rest.find("].");
    if (close == std::string::npos) return false;
    rest = rest.substr(close + 2);
  }
  bool word = false;
  for (char c : rest) {
    if (c == '.') {
      if (!word) return false;
      word = false;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') {
      word = true;
    } else {
      return false;
    }
  }
  return word;
}

void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("config error: --set " + shorten(assignment) +
                      ": expected key=value, e.g. --set intruders.gap_over_d=3");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (assignment.find_first_of("\n\r") != std::string::npos)
    throw ConfigError("config error: --set " + shorten(assignment) +
                      ": holds a line break; a --set value is one line (key=value)");
  if (!key_syntax(key))
    throw ConfigError("config error: --set " + shorten(assignment) + ": '" + shorten(key) +
                      "' is not a key: give section.key, e.g. --set particles.diameter=0.002 "
                      "(docs/config.md)");
  if (key.starts_with("intruders[")) {  // a key of one [[intruders]] table: intruders[i].key
    const auto close = key.find("].");
    std::size_t index = 0;
    const std::string digits = key.substr(10, close == std::string::npos ? 0 : close - 10);
    const bool number = !digits.empty() && digits.find_first_not_of("0123456789") == digits.npos;
    if (number) index = std::stoul(digits);
    toml::array* bodies = root["intruders"].as_array();
    if (!number || !bodies || index >= bodies->size() || !bodies->at(index).is_table())
      fail(key, text,
           fmt::format("--set of a body's key needs intruders[i].KEY with i below the number "
                       "of [[intruders]] tables ({})",
                       bodies ? bodies->size() : 0));
    toml::table& t = *bodies->at(index).as_table();
    const std::string name = key.substr(close + 2);
    try {
      toml::table parsed = toml::parse("v = " + text);
      t.insert_or_assign(name, *parsed["v"].node());
    } catch (const toml::parse_error&) {
      t.insert_or_assign(name, text);  // a word: a shape, a motion, a name
    }
    return;
  }
  const KeyDef* k = find_config_key(key);
  if (!k) {
    if (is_section(key))
      throw ConfigError("config error: --set " + shorten(assignment) + ": [" + key +
                        "] is a section; set one of its keys, e.g. --set " + key + ".KEY=VALUE");
    unknown_key(key, text);
  }
  const std::string section(k->section());
  if (!root.contains(section)) root.insert(section, toml::table{});
  toml::table* t = root[section].as_table();
  if (!t)
    fail(section, describe(*root[section].node()),
         "must be a table: the section [" + section + "]");
  const bool text_type = k->type == KeyType::kString || k->type == KeyType::kChoice;
  if (text_type && !text.starts_with('"') && !text.starts_with('\'')) {
    t->insert_or_assign(std::string(k->name()), text);
  } else {
    try {
      toml::table parsed = toml::parse("v = " + text);
      t->insert_or_assign(std::string(k->name()), *parsed["v"].node());
    } catch (const toml::parse_error&) {
      t->insert_or_assign(std::string(k->name()), text);  // reported as a value of the wrong type
    }
  }
  for (std::string_view alt : k->alternatives) {
    if (alt.empty()) continue;
    if (toml::table* s = root[std::string(alt.substr(0, alt.find('.')))].as_table())
      s->erase(std::string(alt.substr(alt.find('.') + 1)));
  }
}

void put(toml::array& a, const json& v);

void put(toml::table& t, const std::string& key, const json& v) {
  if (v.is_object()) {
    toml::table sub;
    for (const auto& [k, e] : v.items()) put(sub, k, e);
    t.insert_or_assign(key, std::move(sub));
  } else if (v.is_array()) {
    toml::array a;
    for (const auto& e : v) put(a, e);
    t.insert_or_assign(key, std::move(a));
  } else if (v.is_string()) {
    t.insert_or_assign(key, v.get<std::string>());
  } else if (v.is_boolean()) {
    t.insert_or_assign(key, v.get<bool>());
  } else if (v.is_number_float()) {
    t.insert_or_assign(key, v.get<double>());
  } else if (v.is_number_integer() &&
             (v.is_number_unsigned() ? v.get<std::uint64_t>() <= INT64_MAX : true)) {
    t.insert_or_assign(key, v.get<std::int64_t>());
  } else {
    fail(key, v.dump(), "cannot be read as a config value");
  }
}

void put(toml::array& a, const json& v) {
  if (v.is_object()) {
    toml::table sub;
    for (const auto& [k, e] : v.items()) put(sub, k, e);
    a.push_back(std::move(sub));
  } else if (v.is_number_float())
    a.push_back(v.get<double>());
  else if (v.is_number_integer())
    a.push_back(v.get<std::int64_t>());
  else if (v.is_string())
    a.push_back(v.get<std::string>());
  else if (v.is_boolean())
    a.push_back(v.get<bool>());
  else
    fail("array element", v.dump(), "cannot be read as a config value");
}

}  // namespace

RunConfig parse_run_config(const std::string& toml_text, const std::string& source,
                           const std::vector<std::string>& overrides) {
  toml::table root = parse_toml(toml_text, source, "config");
  for (const auto& o : overrides) apply_override(root, o);
  return resolve(root, std::filesystem::path(source).parent_path().string());
}

RunConfig load_run_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (std::filesystem::is_directory(path))
    throw ConfigError("config error: '" + shorten(path) +
                      "' is a directory; give a config file, e.g. examples/quick.toml");
  std::ifstream in(path);
  if (!in) throw ConfigError("config error: cannot read config file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_run_config(s.str(), path, overrides);
}

nlohmann::json config_to_json(const RunConfig& c) {
  json j = json::object();
  const bool bodies = !c.bodies.empty();
  for (const KeyDef& k : config_keys()) {
    if (bodies && k.section() == "intruders") continue;  // [[intruders]] replace the rods
    if (k.is_written(c)) j[std::string(k.section())][std::string(k.name())] = k.value(c);
  }
  if (bodies) {
    json list = json::array();
    for (const BodySpec& b : c.bodies) list.push_back(body_spec_to_json(b));
    j["intruders"] = list;
  }
  return j;
}

RunConfig config_from_json(const nlohmann::json& resolved) {
  if (!resolved.is_object()) fail("config", resolved.dump(), "must be an object of sections");
  toml::table root;
  for (const auto& [k, v] : resolved.items()) put(root, k, v);
  return resolve(root);
}

std::string config_to_toml(const RunConfig& c) {
  const json j = config_to_json(c);
  std::ostringstream out;
  out << "# intrude " << kVersion << ": resolved config (every key, defaults included)\n";
  out << "# intruders.gap is in metres (= " << c.intruders.gap / c.particles.mean_diameter()
      << " mean particle diameters)\n";
  for (const auto& [section, table] : j.items()) {
    if (table.is_array()) continue;  // [[intruders]], after the sections
    out << "\n[" << section << "]\n";
    for (const auto& [k, v] : table.items()) out << k << " = " << toml_value_text(v) << "\n";
  }
  const auto body_table = [&](const std::string& name, const json& t) {
    out << "\n[[" << name << "]]\n";
    for (const auto& [k, v] : t.items())
      if (!(v.is_array() && !v.empty() && v.front().is_object()))
        out << k << " = " << toml_value_text(v) << "\n";
  };
  if (j.contains("intruders") && j["intruders"].is_array())
    for (const json& b : j["intruders"]) {
      body_table("intruders", b);
      if (b.contains("segments"))
        for (const json& seg : b["segments"]) body_table("intruders.segments", seg);
    }
  return out.str();
}

nlohmann::json without_run_environment(nlohmann::json j) {
  for (const KeyDef& k : config_keys()) {
    if (!(k.flags & (kEnvironment | kRedundant))) continue;
    const auto s = j.find(std::string(k.section()));
    if (s != j.end() && s->is_object()) s->erase(std::string(k.name()));
  }
  return j;
}

nlohmann::json bed_key_json(const RunConfig& c) {
  json key;
  for (const KeyDef& k : config_keys())
    if ((k.flags & kBedKey) && k.is_written(c))
      key[std::string(k.section())][std::string(k.name())] = k.value(c);
  key["format"] = 3;  // bump when the bed checkpoint format or preparation changes
  return key;
}

std::string bed_cache_key(const RunConfig& c) {
  const std::string s = bed_key_json(c).dump();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

}  // namespace intrude
