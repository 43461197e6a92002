#pragma once
// A strict check of a gmsh .msh file before gmsh reads it.
//
// gmsh's reader trusts the numbers of a mesh file: a negative node tag, a
// tag above 2^31 - 1, a count that does not match its section or a header
// that lies about its blocks make it read out of bounds (and crash the
// process) or silently map a node to another one. read_gmsh therefore hands
// gmsh only files that pass this check:
//   - ASCII MSH 4.1 or 2.x (2, 2.0, 2.1, 2.2); binary files and other
//     versions are refused;
//   - only the sections $MeshFormat, $PhysicalNames, $Entities (4.1),
//     $Nodes and $Elements, each at most once, $Nodes before $Elements;
//   - one entry per line with exactly the numbers the format asks for;
//     counts that match the entries; tags (node, element, entity,
//     physical) integers from 1 to 2147483647; node tags defined once;
//     finite coordinates; known element types of their block's dimension;
//     every node an element names defined in $Nodes; every entity a block
//     names declared in $Entities (4.1).

#include <filesystem>
#include <string>
#include <string_view>

namespace rubble::mesh {

/// Throws rubble::InputError "NAME:LINE: ..." on the first problem of the
/// .msh text; `name` names the file in the messages.
void check_msh_text(std::string_view text, const std::string& name);

/// Reads `file` and checks it as check_msh_text does.
void check_msh_file(const std::filesystem::path& file);

} // namespace rubble::mesh
