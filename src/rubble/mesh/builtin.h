#pragma once
// rubble's geometry scripts (meshing/*.geo), embedded in the library at build
// time so that the default scene and `rubble mesh builtin:NAME.geo` work from
// any directory.

#include <string>
#include <vector>

namespace rubble::mesh {

/// The text of an embedded script ("stack2d.geo"), or nullptr.
const std::string* builtin_geo(const std::string& name);
/// Comma-separated names of the embedded scripts.
std::string builtin_geo_names();

} // namespace rubble::mesh
