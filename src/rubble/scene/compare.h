#pragma once
// Comparing effective scenes: which keys two resolved scenes (the TOML text
// of Scene::resolved_toml, as a run directory's scene.toml holds it) give
// different values, and a hash of a scene that does not depend on comments,
// key order or formatting. Resumes and sweeps use them to tell whether a
// checkpoint or a finished run belongs to the scene about to run.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rubble::scene {

/// Every leaf of a TOML text as "dotted.key = value" lines, sorted by key
/// (values in toml++'s canonical form: 1e3 and 1000.0 are equal). Throws
/// rubble::InputError naming `source` when the text is not TOML.
std::vector<std::pair<std::string, std::string>> flatten_toml(std::string_view text,
                                                              const std::string& source);

/// The dotted keys whose values differ between two TOML texts, a key present
/// in only one of them included, in key order.
std::vector<std::string> differing_keys(std::string_view a, const std::string& source_a,
                                        std::string_view b, const std::string& source_b);

/// FNV-1a (64 bit) of the flattened text, as 16 hex digits: equal for equal
/// scenes whatever their comments and formatting.
std::string scene_hash(std::string_view text, const std::string& source);

/// Whether `key` is one that may change between the parts of a resumed run:
/// time.duration, indentor.stroke and output.* (a longer test, other
/// outputs); every other key must be the same.
bool may_change_on_resume(std::string_view key);

} // namespace rubble::scene
