// The schema of `intrude run` configs: every key is declared once, in the table of
// config_schema.cpp, with its type, unit, allowed values, one line of help and where it lives in
// RunConfig (the defaults are the initialisers in scene/specs.hpp). That table drives the parser
// and its messages, the resolved config (config.toml, summary.json), the bed-cache key, `--set`
// and docs/config.md. Rules that tie keys together are declared beside it (config_relations).
#pragma once

#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "intrude/scene/specs.hpp"

namespace intrude {

enum class KeyType {
  kNumber,   // a double (TOML integers are accepted)
  kInteger,  // a whole number
  kBoolean,
  kString,
  kChoice,       // one of KeyDef::choices, stored as the enum whose values are their indices
  kNumberPair,   // [x, y] of numbers
  kIntegerPair,  // [x, y] of whole numbers
  kNumberList,   // [a, b, ...] of numbers
};

// The values a number (or each element of a pair or list) may take: an interval, open or closed
// at each end, and optionally 0 besides.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;
  bool or_zero = false;

  bool contains(double v) const {
    if (or_zero && v == 0.0) return true;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // "> 0", "in (0, 1]", "0 or in [0.3, 0.66]", integers as "in 0..1024" or ">= 1"; after the
  // noun if one is given ("a number > 0", "0 or a number in [0.3, 0.66]"). "" for any value.
  std::string text(bool integer, std::string_view noun) const;
};

inline constexpr Interval kAny{};
inline constexpr Interval kPositive{.lo = 0.0};
inline constexpr Interval kNonNegative{.lo = 0.0, .lo_open = false};

// What a key means beyond its value.
enum KeyFlag : unsigned {
  kBedKey = 1u << 0,       // the settled bed depends on it: part of the bed-cache key
  kEnvironment = 1u << 1,  // cannot change what a run computes or writes (threads, the cache)
  kRedundant = 1u << 2,    // follows from other keys that are written too (a reader's aid)
};

// The keys a config gives; the others take their defaults or are derived.
class GivenKeys {
 public:
  void add(std::string_view key) { keys_.emplace_back(key); }
  bool operator()(std::string_view key) const {
    for (const auto& k : keys_)
      if (k == key) return true;
    return false;
  }

 private:
  std::vector<std::string> keys_;
};

// Reads and writes one field of a RunConfig as its resolved JSON value.
struct FieldAccess {
  nlohmann::json (*get)(const RunConfig&);
  void (*set)(RunConfig&, const nlohmann::json&);
};

// A field reached from RunConfig by a chain of member pointers, e.g.
// field<&RunConfig::particles, &ParticleSpec::diameter>().
template <auto... Path>
constexpr FieldAccess field() {
  return {[](const RunConfig& c) -> nlohmann::json { return (c.*....*Path); },
          [](RunConfig& c, const nlohmann::json& v) {
            auto& f = (c.*....*Path);
            f = v.get<std::remove_cvref_t<decltype(f)>>();
          }};
}

// Two fields of one section as a pair [x, y].
template <auto Section, auto X, auto Y>
constexpr FieldAccess pair_field() {
  return {[](const RunConfig& c) -> nlohmann::json {
            return {(c.*Section).*X, (c.*Section).*Y};
          },
          [](RunConfig& c, const nlohmann::json& v) {
            using T = std::remove_cvref_t<decltype((c.*Section).*X)>;
            (c.*Section).*X = v.at(0).get<T>();
            (c.*Section).*Y = v.at(1).get<T>();
          }};
}

struct KeyDef {
  std::string_view key;  // "section.name"
  KeyType type;
  std::string_view unit;    // SI; "d": mean particle diameters; "" dimensionless
  Interval allowed = kAny;  // numbers and integers, each element of pairs and lists
  std::span<const std::string_view> choices = {};  // kChoice: the words, enum order
  std::string_view help;
  unsigned flags = 0;
  FieldAccess access;
  // Whether the resolved config lists the key (nullptr: always). Keys that were added later
  // are written only when they differ from the behaviour before them, so that bed-cache keys
  // and run fingerprints of older configs stay the same.
  bool (*written)(const RunConfig&) = nullptr;
  // When the key is not given: the value of this other key ...
  std::string_view same_as = {};
  // ... or a value computed from the others (given: which keys the config gives), described
  // by default_text.
  void (*derive)(RunConfig&, const GivenKeys& given) = nullptr;
  std::string_view default_text = {};
  // Keys that give the same thing another way: a config gives one of them, and `--set` of this
  // key drops them.
  std::array<std::string_view, 2> alternatives = {};

  std::string_view section() const { return key.substr(0, key.find('.')); }
  std::string_view name() const { return key.substr(key.find('.') + 1); }
  bool is_written(const RunConfig& c) const { return !written || written(c); }
  // The resolved value (choices as their words) and its inverse.
  nlohmann::json value(const RunConfig& c) const;
  void assign(RunConfig& c, const nlohmann::json& v) const;
  // What the value must be, as in messages and docs: "a number > 0", "\"pour\" or \"deposit\"".
  std::string rule() const;
};

// A rule that ties a key to others; check throws a ConfigError naming the key.
struct KeyRelation {
  std::string_view key;
  std::string_view rule;  // for docs/config.md
  void (*check)(const RunConfig& c, const GivenKeys& given);
};

// What a run will take, estimated from its config before anything runs; the rule of
// run.allow_large refuses runs past the limits below.
struct RunEstimate {
  double grains = 0.0;        // of the settled bed
  double memory_bytes = 0.0;  // kBytesPerGrain per grain
  double bed_steps = 0.0;     // at most: bed.max_settle_time / run.timestep per settling phase
  double run_steps = 0.0;     // of the intrusion or the bodies (0: not known beforehand)
};
RunEstimate estimate_run(const RunConfig& c);
// The World's state, lists, contact history and buffers: 1.25-1.33 kB per grain measured
// from 9 k to 1.2 M grains (docs/performance.md), and the list being rebuilt beside them.
inline constexpr double kBytesPerGrain = 1500.0;
inline constexpr double kMaxGrains = 2e7;
inline constexpr double kMaxMemoryBytes = 16.0 * (1ull << 30);
inline constexpr double kMaxSteps = 1e9;
inline constexpr double kMaxGrainIds = 4294967295.0;  // particle ids are 32-bit

std::span<const KeyDef> config_keys();
std::span<const KeyRelation> config_relations();
const KeyDef* find_config_key(std::string_view key);  // nullptr if none
std::vector<std::string_view> config_sections();      // in table order

// A resolved value as config.toml writes it (numbers in their shortest round-trip form).
std::string toml_value_text(const nlohmann::json& v);

// docs/config.md: every key with type, default, unit, allowed values and help, and the rules
// between keys. Regenerate the committed file with `cmake --build build --target config-doc`.
std::string config_reference_markdown();

}  // namespace intrude
