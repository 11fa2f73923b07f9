// The `[[intruders]]` tables of a run config: one body each (shape or mesh, placement, material,
// motion), read and validated into BodySpec (every error names intruders[i].key, the value and
// the rule), and written back as the resolved JSON that config.toml and summary.json carry.
#pragma once

#include <toml++/toml.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "intrude/scene/specs.hpp"

namespace intrude {

// Reads every table of `intruders` (relative mesh paths are taken from `base_dir`); x and y of
// positions not given are the container's centre.
std::vector<BodySpec> read_body_specs(const toml::array& intruders, const std::string& base_dir,
                                      const ContainerSpec& container);

// Only the keys that apply to the body's shape and motion, every one of them.
nlohmann::json body_spec_to_json(const BodySpec& b);

// The keys of an [[intruders]] table for docs/config.md (key, applies to, unit, meaning).
std::string body_keys_markdown();

}  // namespace intrude
