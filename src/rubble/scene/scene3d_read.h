#pragma once
// Reading the 3D DEM tables (internal to rubble::scene: Scene.cpp calls it
// for scene.dimension = 3).

#include "rubble/scene/reader.h"
#include "rubble/scene/scene3d.h"

namespace rubble::scene {

/// Reads [materials], [blocks], [planes], [contact] and [environment] of a
/// 3D DEM scene into s, and refuses the tables of 2D scenes by name.
void read_dem3d(Reader& top, Dem3DSpec& s);

} // namespace rubble::scene
