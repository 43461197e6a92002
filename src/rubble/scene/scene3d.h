#pragma once
// The tables of a 3D DEM scene (scene.dimension = 3; docs/scenes.md, "3D
// DEM scenes"): materials with their motion, blocks (cuboids, singly or in
// arrays), plane boundaries, the contact laws and the water. The [scene],
// [time] and [output] tables are the 2D scenes'.

#include <map>
#include <string>
#include <vector>

namespace rubble::scene {

struct Material3DSpec {
  double density = 0;             ///< [kg/m^3]
  std::string motion = "free";    ///< "free", "fixed" or "velocity"
  double velocity[3] = {0, 0, 0}; ///< prescribed [m/s] (motion = "velocity")
  double omega[3] = {0, 0, 0};    ///< prescribed angular velocity [rad/s]
};

/// A cuboid block, or an array of them (count > 1 along an axis).
struct Block3DSpec {
  std::string name;
  std::string material;
  double size[3] = {0, 0, 0};     ///< edge lengths along the block's axes [m]
  double centre[3] = {0, 0, 0};   ///< of the (first) block [m]
  int count[3] = {1, 1, 1};       ///< blocks along x, y, z
  double spacing[3] = {0, 0, 0};  ///< centre to centre [m]; default: size
  double rotation[3] = {0, 0, 0}; ///< about x, then y, then z [degrees]
  double jitter = 0;              ///< random extra rotation of each block, up to [degrees]
  double shift[3] = {0, 0, 0};    ///< random displacement of each centre, up to +- [m]
  int divisions[3] = {1, 1, 1};   ///< grid cells per edge, 6 tetrahedra each
  double velocity[3] = {0, 0, 0}; ///< initial [m/s]
  double omega[3] = {0, 0, 0};    ///< initial angular velocity [rad/s]
};

struct Plane3DSpec {
  std::string name;
  std::string material;
  double point[3] = {0, 0, 0};
  double normal[3] = {0, 0, 1};   ///< into the domain
  double velocity[3] = {0, 0, 0}; ///< prescribed [m/s]
  std::string shape = "infinite"; ///< "infinite", "rectangle" or "disc" (a plate)
  double axis[3] = {1, 0, 0};     ///< the outline's first axis
  double size[2] = {0, 0};        ///< rectangle: extents along axis and normal x axis [m]
  double diameter = 0;            ///< disc [m]
  std::string hole = "none";      ///< "none", "rectangle" or "disc"
  double hole_size[2] = {0, 0};   ///< [m]
  double hole_diameter = 0;       ///< [m]
  double hole_centre[2] = {0, 0}; ///< from point along axis and normal x axis [m]
};

struct ContactPair3DSpec {
  std::string name;
  std::string materials[2];
  double penalty = 0, damping = 0, friction = 0;
};

/// [indentor] of a 3D scene: the plane, plate or material pushed through
/// the rubble, and what the history records of it.
struct Indentor3DSpec {
  std::string name;               ///< a [planes.NAME] or [materials.NAME] that moves; "" = none
  bool is_plane = false;          ///< name is a plane (else a material)
  double velocity[3] = {0, 0, 0}; ///< its prescribed velocity [m/s]
  double stroke = 0;              ///< y_I at which the test ends [m]; 0 = time.duration
  double ramp = 0.3;              ///< time over which it accelerates from rest [s]
  std::vector<double> thresholds; ///< speeds along the travel [m/s] of the V_down columns
  std::string wall;               ///< the instrumented wall (a plane) whose F_x is recorded; ""
  double rubble_thickness = 0;    ///< h of Eq. 2.1 [m]; 0 = not given
  double failure_perimeter = 0;   ///< the failure surface's length in plan [m]; 0 = not given
  double speed() const;           ///< |velocity| [m/s]
};

struct Dem3DSpec {
  std::map<std::string, Material3DSpec> materials;
  std::vector<Block3DSpec> blocks;
  std::vector<Plane3DSpec> planes;
  // [contact]
  double penalty = 1e8;                      ///< s [Pa]
  double damping = 0;                        ///< Eq. 3.3 c [N s/m^4]
  double friction = 0.3;                     ///< mu [-]
  std::string friction_model = "stick_slip"; ///< or "dynamic" (Eq. 3.5)
  double kt_ratio = 1;                       ///< [-]
  double margin = 0;                         ///< [m]; 0 = 0.2 of the smallest block radius
  double boundary_length = 0;                ///< L_b [m]; 0 = the mean surface height
  std::vector<ContactPair3DSpec> pairs;
  // [environment]
  double gravity = 9.81; ///< along -z [m/s^2]
  bool water = false;
  double water_density = 1025; ///< [kg/m^3]
  double water_level = 0;      ///< [m]
  double drag_coefficient = 0; ///< C_d [-]
  // [settle]: the preparation phase (moving blocks and planes held, optional
  // mass damping), ended when the blocks are at rest.
  bool settle = false;
  double settle_max_duration = 10;  ///< [s]
  double settle_min_duration = 0.1; ///< [s]
  double settle_kinetic = 1e-3;     ///< E_kin [J] below which the blocks are at rest
  double settle_rest_time = 0.5;    ///< E_kin stays below settle_kinetic this long [s]
  double settle_damping = 0;        ///< mass-proportional damping rate [1/s]
  Indentor3DSpec indentor;
  // [porosity]: a control box whose porosity the history records.
  bool porosity = false;
  double porosity_min[3] = {0, 0, 0}, porosity_max[3] = {0, 0, 0}; ///< [m]
};

} // namespace rubble::scene
