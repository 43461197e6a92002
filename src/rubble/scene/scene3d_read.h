#pragma once
// Reading the 3D DEM tables (internal to rubble::scene: Scene.cpp calls it
// for scene.dimension = 3).

#include "rubble/scene/reader.h"
#include "rubble/scene/scene3d.h"

#include "rubble/common/format.h"

#include <string>
#include <vector>

namespace rubble::scene {

/// contact.pairs.NAME.materials: two material names the scene has
/// (`known`), not a pair another law of `others` (each with name and
/// materials[2]) already sets, in either order; refusals name the key.
template <class Known, class Pair>
std::vector<std::string> read_pair_materials(Reader& p, const Known& known,
                                             const std::vector<Pair>& others) {
  const auto mats = p.strings("materials", 2);
  for (int k = 0; k < 2; ++k)
    if (!known(mats[k]))
      throw InputError(cat(p.where("materials"), ": the scene has no material '", mats[k],
                           "' ([materials.", mats[k], "])"));
  for (const auto& other : others)
    if ((other.materials[0] == mats[0] && other.materials[1] == mats[1]) ||
        (other.materials[0] == mats[1] && other.materials[1] == mats[0]))
      throw InputError(cat(p.where("materials"), ": contact.pairs.", other.name,
                           " already sets the law of '", mats[0], "' and '", mats[1], "'"));
  return mats;
}

/// Reads [materials], [blocks], [planes], [contact] and [environment] of a
/// 3D DEM scene into s, and refuses the tables of 2D scenes by name;
/// has_mesh: the scene's [mesh] gives blocks (then [blocks] may be absent).
void read_dem3d(Reader& top, Dem3DSpec& s, bool has_mesh);

/// indentor.ramp [s] and indentor.stroke [m] of r (2D and 3D): a stroke > 0
/// sets duration to stroke / speed + ramp / 2 (refused beside a duration
/// already given, or shorter than the ramp's travel), and too_short to the
/// key that set the test's length.
void read_stroke(Reader& r, double speed, double& ramp, double& stroke, double& duration,
                 std::string& too_short);

/// Reads [indentor] of a 3D scene (after [time]): the stroke sets
/// duration (stroke / speed + ramp / 2); too_short names the key that set
/// the test's length.
void read_indentor3d(Reader& top, Dem3DSpec& s, double& duration, std::string& too_short);

} // namespace rubble::scene
