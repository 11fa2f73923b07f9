// Reading `intrude run` configs: TOML (toml++) plus `--set key=value` overrides, validated into a
// RunConfig, and writing the resolved config back (TOML, JSON) and the bed-cache key. The keys
// are declared in io/config_schema.cpp. Every error names the key, the value and what is
// allowed; unknown keys are errors.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "intrude/scene/specs.hpp"

namespace intrude {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses TOML text (source names the file in messages) with overrides "a.b=value" applied
// before validation. Values of overrides are read as TOML values, or as strings if they are not
// (strings and choices: as plain text unless quoted); an override of a key drops its
// alternatives (intruders.gap for intruders.gap_over_d and the other way round).
RunConfig parse_run_config(const std::string& toml_text, const std::string& source,
                           const std::vector<std::string>& overrides = {});
RunConfig load_run_config(const std::string& path, const std::vector<std::string>& overrides = {});

// The resolved config, every key with its value (gap both in metres and in diameters).
nlohmann::json config_to_json(const RunConfig& cfg);
std::string config_to_toml(const RunConfig& cfg);
// The inverse of config_to_json, validated as a config file is; keys missing (resolved configs
// written before they existed) take their defaults or are derived.
RunConfig config_from_json(const nlohmann::json& resolved);

// A resolved config (config_to_json) without the keys that cannot change what a run computes or
// writes (run.threads, run.checkpoint_interval, bed.cache, bed.cache_dir) and those that follow
// from others (intruders.gap_over_d), so that configs resolved before such a key existed
// compare equal.
nlohmann::json without_run_environment(nlohmann::json resolved);

// The part of the config a settled bed depends on (cache key material).
nlohmann::json bed_key_json(const RunConfig& cfg);
std::string bed_cache_key(const RunConfig& cfg);  // 16 hex digits

}  // namespace intrude
