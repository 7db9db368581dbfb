#pragma once
// Loading a YAML file, and where in it a node was.
//
// Every YAML file omniloc reads (run.yaml, estimator and simulator configs,
// tracker_calibration.yaml, camera patterns) is loaded here, so every one holds only text that
// YAML allows and that writes back as it was read (docs/configuration.md, "Text").

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

namespace omniloc::io {

/// The longest key loadYamlFile takes [bytes]. Written back quoted, a key may be twice as long
/// (each " or ' doubled or escaped), and YAML reads an implicit key of at most 1024 characters.
inline constexpr std::size_t kMaxYamlKeyBytes = 256;

/// The largest YAML file loadYamlFile reads [bytes] (a special file could stream for ever).
inline constexpr std::size_t kMaxYamlFileBytes = 64 * 1024 * 1024;

/// Loads the first document of a YAML file (an empty file: an empty map). Throws InputError
/// naming the file, line and column, for a missing, unreadable or malformed file, and naming the
/// key for:
/// - a key or value that is not text YAML allows: bytes that are not UTF-8, control characters
///   other than tab and line feed, a byte-order mark (allowed at the file's start only);
/// - a key that is not a name (a list, a mapping, null) or is longer than kMaxYamlKeyBytes.
/// yaml-cpp takes all of these; its writer then escapes or replaces them, so such a file would
/// not write back as it was read.
YAML::Node loadYamlFile(const std::string& path);

/// The 1-based line of `node`, a key or value of `map` (or `map` itself), in the file it was
/// loaded from; 0 when that is unknown: a tree built in code, or copied (YAML::Clone gives every
/// node the mark of a file's first byte, so a map none of whose nodes lies past that byte counts
/// as a copy).
int yamlLine(const YAML::Node& map, const YAML::Node& node);

/// The line of the key `key` of `map` (of `map` itself when it has no such key); 0 when unknown.
int yamlKeyLine(const YAML::Node& map, const std::string& key);

}  // namespace omniloc::io
