#pragma once
// Checks of a parsed YAML document that every reader of YAML input shares (the config, the
// design spec): yaml-cpp keeps a map's duplicate keys and a lookup returns the first, so a key
// given twice would be read without a word.
#include <string>
#include <unordered_map>

#include <yaml-cpp/yaml.h>

#include "config.hpp"

namespace tricept::cli {

/// Throws ConfigError "SOURCE:LINE: PATH: duplicate key (first on line L)" for the first key
/// that a map at any depth holds twice.
inline void reject_duplicate_keys(const YAML::Node& node, const std::string& source, const std::string& path = "") {
  if (node.IsMap()) {
    std::unordered_map<std::string, int> first_line;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;
      const std::string key = kv.first.Scalar();
      const int line = kv.first.Mark().line + 1;
      const auto [it, inserted] = first_line.emplace(key, line);
      if (!inserted)
        throw ConfigError(source + ":" + std::to_string(line) + ": " + path + key + ": duplicate key (first on line " +
                          std::to_string(it->second) + ")");
      reject_duplicate_keys(kv.second, source, path + key + ".");
    }
  } else if (node.IsSequence()) {
    int i = 0;
    for (const auto& item : node) reject_duplicate_keys(item, source, path.substr(0, path.empty() ? 0 : path.size() - 1) + "[" + std::to_string(i++) + "].");
  }
}

}  // namespace tricept::cli
