#pragma once
// A scene: what to simulate, read from TOML into validated, typed structs.
// Every key, its unit and default are documented in docs/scenes.md.

#include "rubble/scene/ridge_spec.h"
#include "rubble/scene/scene3d.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rubble::scene {

struct MeshSpec {
  std::filesystem::path file;   ///< a .msh file, or a .geo script meshed at load
  bool builtin = false;         ///< file names one of rubble's embedded scripts
  double element_size = 0;      ///< cap on element size for .geo [m]; 0 = the script's
  int order = 1;                ///< element order for .geo (1 or 2)
  double bond_tolerance = 1e-6; ///< largest distance of paired bond nodes [m]
  /// Numbering of nodes and cells: "hilbert" (along a space-filling curve,
  /// mesh/reorder.h) or "input" (the file's or the generator's order).
  std::string numbering = "auto";
};

struct MaterialSpec {
  double density = 0;   ///< [kg/m^3]
  double young = 0;     ///< Young's modulus [Pa]
  double poisson = 0;   ///< Poisson's ratio [-]
  double viscosity = 0; ///< viscous damping coefficient eta [Pa s]
  bool rigid = false;   ///< rigid block (2D DEM): no element pass
  /// "free" (moves under the forces), "fixed" or "velocity" (prescribed:
  /// walls, floors, indentors; the contact force on them is recorded).
  std::string motion = "free";
  double velocity[2] = {0, 0}; ///< prescribed velocity [m/s] for motion = "velocity"
  bool prescribed() const { return motion != "free"; }
};

/// A boundary group of the mesh (boundary:NAME) whose nodes are prescribed.
struct BoundarySpec {
  std::string motion = "fixed"; ///< "fixed" or "velocity"
  double velocity[2] = {0, 0};  ///< [m/s]
};

/// Freeze bonds on a bond interface of the mesh (bond:NAME, or "default"
/// for shared faces in no group).
struct InterfaceSpec {
  bool bonded = true;
  double sigma_cr = 0;         ///< tensile strength [Pa]
  double tau_cr = 0;           ///< shear strength [Pa]
  double fracture_energy = 0;  ///< G [J/m^2]
  std::string spread = "none"; ///< "none", "lognormal" or "uniform"
  double spread_width = 0;     ///< [-]
};

struct BondSpec {
  std::string law = "as_printed"; ///< "as_printed" (Eq. 3.11) or "work_conjugate" (Ortiz-Pandolfi)
  double shift_fraction = 1e-3;   ///< smallest release shift over delta_f [-]
};

/// The contact law of one pair of materials (contact.pairs.NAME): what is
/// not given is the [contact] table's.
struct ContactPairSpec {
  std::string name;
  std::string materials[2]; ///< the same twice for contact within one material
  double penalty = 0;       ///< s [Pa]; 0 = the scene's default penalty
  double friction = 0.3;    ///< Coulomb mu [-], Eq. 3.5 and 3.7
  double damping = 0;       ///< Eq. 3.3 c [N s/m^4], for pairs with a rigid block
};

struct ContactSpec {
  double penalty = 0;                        ///< s [Pa]; 0 = 10 x the largest Young's modulus
  double friction = 0.3;                     ///< Coulomb mu [-]
  std::string friction_model = "stick_slip"; ///< "stick_slip" or "regularized"
  double v_reg = 1e-4; ///< regularized: friction regularisation velocity [m/s]
  double damping = 0;  ///< Eq. 3.3 c [N s/m^4], for pairs with a rigid block
  double margin = 0;   ///< broad-phase margin [m]; 0 = a quarter of the mean surface edge
  /// Laws of material pairs that differ from the above (at most one per pair).
  std::vector<ContactPairSpec> pairs;
};

struct SettleSpec {
  bool enabled = false;
  double ramp = 1.0;               ///< time over which gravity and buoyancy ramp in [s]
  double max_duration = 10.0;      ///< the settling phase ends at the latest here [s]
  double damping = 0.0;            ///< mass-proportional damping rate [1/s]; 0 = 2 / ramp
  double kinetic_threshold = 1e-3; ///< ends when E_kin [J/m] falls below this (after the ramp)
  /// ... and stays below it at every record for this long [s]; 0: the first
  /// record below it.
  double rest_time = 0.0;
  /// After settling, the bonds become breakable for this long [s] while the
  /// prescribed motions still wait and the damping still acts, so that bonds
  /// the keel's own load overstresses fail before the indentor moves; 0:
  /// they become breakable when the test starts.
  double release_time = 0.0;
  /// At rest by the kinetic energy of the bodies joined to the fixed
  /// structure by intact bond points only (blocks the release frees and that
  /// drift away do not count); false: of every body.
  bool rest_bonded = false;
  /// When the freeze bonds form: false ("start"), with the mesh, so that
  /// they carry the keel's own load as generated; true ("rest"), when
  /// settling ends: the force each bond point holds then is locked in (as
  /// carried by the contact the blocks rested on when they froze together)
  /// and the failure check acts on its change (docs/theory/bonds.md).
  bool freeze_at_rest = false;
};

struct TimeSpec {
  double duration = 0; ///< simulated time [s]
  double dt = 0;       ///< time step [s]; 0 = safety x the stable limit
  double safety = 0.5; ///< fraction of the stable limit [-]
  bool allow_unstable = false;
  /// 3D: the step follows the live contacts' bound, at most dt
  /// (solve/step_control.h); false: a run whose bound falls below dt stops.
  bool adaptive = true;
  /// Mass scaling for quasi-static runs: the inertia (lumped masses, rigid
  /// mass and moment) is this many times the physical one; weight and
  /// buoyancy keep the physical mass [-]. 1 = off.
  double mass_scale = 1;
};

/// The region the nodes must stay in: a node outside stops the run.
struct DomainSpec {
  bool check = true;
  /// Explicit bounds [m]; unset: the initial bounding box of the nodes grown
  /// by `growth` times its largest extent on every side.
  std::optional<std::array<double, 2>> min, max;
  double growth = 1.0; ///< [-]
};

/// Sleeping blocks (solve::SleepParameters; docs/performance.md "Sleeping").
struct SleepSpec {
  bool enabled = false;
  double speed = 1e-3;        ///< [m/s] nodes slower than this are at rest
  double time = 0.5;          ///< [s] at rest this long before sleeping
  double distance = 0;        ///< [m] from any moving body; 0 = the largest block extent
  std::int64_t interval = 16; ///< [steps] between checks
};

struct EnvironmentSpec {
  double gravity = 9.81;       ///< [m/s^2], acting along -y (2D) or -z (3D)
  bool water = false;          ///< buoyancy on or off
  double water_density = 1010; ///< [kg/m^3]
  double water_level = 0;      ///< [m]
  double drag_linear = 0;      ///< water drag c_lin [1/s]; 0 = off
  double drag_quadratic = 0;   ///< water drag c_quad [1/m]; 0 = off
};

struct OutputSpec {
  std::filesystem::path dir;   ///< run directory
  double interval = 0;         ///< snapshot interval in simulated time [s]; 0 = start and end only
  double history_interval = 0; ///< history record interval [s]; 0 = 1/100 of the duration
  double displacement_interval = 0;      ///< snapshot every this much travel of displacement_of [m]
  std::string displacement_of;           ///< a material with motion = "velocity" (the indentor)
  double checkpoint_interval = 0;        ///< [s]; 0 = only at the end and on a stop request
  double checkpoint_wall_interval = 600; ///< wall-clock time between checkpoints [s]; 0 = none
  bool vtk = true;
  double progress_interval = 2.0; ///< wall-clock seconds between progress lines
};

/// The punch-through indentor (thesis Fig. 4.9): the body or boundary whose
/// displacement y_I and force F_I the history records.
struct IndentorSpec {
  std::string name;               ///< a boundary or material with motion "velocity"; "" = none
  double velocity[2] = {0, 0};    ///< its prescribed velocity [m/s] (from that table)
  double stroke = 0;              ///< y_I at which the test ends [m]; 0 = time.duration
  double ramp = 0.3;              ///< time over which it accelerates from rest to velocity [s]
  std::vector<double> snapshots;  ///< y_I [m] at which VTK frames are written
  std::vector<double> thresholds; ///< downward speeds [m/s] of the displaced-area columns
  double rubble_thickness = 0;    ///< h [m] for Eq. 2.1 (default: keel.depth)
  double width = 0;               ///< indentor width [m] (default: keel.indentor_width)
  double speed() const;           ///< |velocity| [m/s]
};

struct Scene {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  int dimension = 2;
  MeshSpec mesh;
  /// Set when the scene generates its keel from [ridge], [keel] and [blocks]
  /// tables (ridge generator) instead of reading mesh.file.
  std::optional<RidgeSpec> ridge;
  IndentorSpec indentor;
  std::map<std::string, MaterialSpec> materials;
  std::map<std::string, BoundarySpec> boundaries;
  std::map<std::string, InterfaceSpec> interfaces;
  BondSpec bonds;
  TimeSpec time;
  DomainSpec domain;
  SleepSpec sleep;
  ContactSpec contact;
  SettleSpec settle;
  EnvironmentSpec environment;
  OutputSpec output;
  /// The 3D DEM's tables (scene.dimension = 3); then the 2D tables above
  /// keep their defaults and only time and output apply.
  std::optional<Dem3DSpec> dem3d;

  std::string source;        ///< the scene file, or "<default scene>"
  std::string resolved_toml; ///< the effective scene (defaults filled in) as TOML
};

/// Parses scene text. `source` names it in messages; relative paths in it
/// are taken from `base_dir`. `overrides` are "key.path=value" strings
/// (the value in TOML syntax; a bare word is a string). Throws
/// rubble::InputError naming the file, line, column and key.
Scene parse_scene(const std::string& text, const std::string& source,
                  const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides = {});

/// Reads a scene file.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The embedded default scene.
Scene default_scene(const std::vector<std::string>& overrides = {});
/// Its TOML text.
const std::string& default_scene_text();

} // namespace rubble::scene
