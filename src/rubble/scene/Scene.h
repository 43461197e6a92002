#pragma once
// A scene: what to simulate, read from TOML into validated, typed structs.
// Every key, its unit and default are documented in docs/scenes.md.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rubble::scene {

struct MeshSpec {
  std::filesystem::path file; ///< a .msh file, or a .geo script meshed at load
  bool builtin = false;       ///< file names one of rubble's embedded scripts
  double element_size = 0;    ///< cap on element size for .geo [m]; 0 = the script's
  int order = 1;              ///< element order for .geo (1 or 2)
  double bond_tolerance = 1e-6; ///< largest distance of paired bond nodes [m]
};

struct MaterialSpec {
  double density = 0;   ///< [kg/m^3]
  double young = 0;     ///< Young's modulus [Pa]
  double poisson = 0;   ///< Poisson's ratio [-]
  double viscosity = 0; ///< viscous damping coefficient eta [Pa s]
  bool rigid = false;   ///< rigid block (2D DEM): no element pass
};

struct TimeSpec {
  double duration = 0;     ///< simulated time [s]
  double dt = 0;           ///< time step [s]; 0 = safety x the stable limit
  double safety = 0.5;     ///< fraction of the stable limit [-]
  bool allow_unstable = false;
};

struct EnvironmentSpec {
  double gravity = 9.81;        ///< [m/s^2], acting along -y (2D) or -z (3D)
  bool water = false;           ///< buoyancy on or off
  double water_density = 1010;  ///< [kg/m^3]
  double water_level = 0;       ///< [m]
};

struct OutputSpec {
  std::filesystem::path dir; ///< run directory
  double interval = 0;       ///< snapshot interval in simulated time [s]; 0 = start and end only
  double history_interval = 0; ///< history record interval [s]; 0 = every snapshot
  bool vtk = true, csv = true, hdf5 = true;
};

struct Scene {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  int dimension = 2;
  MeshSpec mesh;
  std::map<std::string, MaterialSpec> materials;
  TimeSpec time;
  EnvironmentSpec environment;
  OutputSpec output;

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
