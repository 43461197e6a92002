#pragma once
// Continuum scenes: a TOML file with a top-level [continuum] table
// (docs/continuum.md lists every key), read into a validated struct and run
// with the plane-strain Mohr-Coulomb model (continuum/model.h) by
// displacement (and body-force) stepping with adaptive step cuts. The run
// directory has the layout of the discrete runs: scene.toml (the effective
// scene), mesh.msh (for a .geo), history.csv/.h5, summary.json, rubble.pvd
// and vtk/state_NNNNNN.vtu.

#include "rubble/continuum/mohr_coulomb.h"

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace rubble::continuum {

struct MaterialSpec {
  MohrCoulomb model;
  double density = 0;  ///< [kg/m^3]: bulk density (self_weight) or solid ice (buoyant_rubble)
  double porosity = 0; ///< [-], for buoyant_rubble
};

struct BoundarySpec {
  std::string name;
  /// "fixed", "roller_x" (u_x = 0), "roller_y" (u_y = 0), "displacement" or "traction"
  std::string type;
  double displacement[2] = {0, 0}; ///< final [ux, uy] [m]
  double traction[2] = {0, 0};     ///< [tx, ty] [Pa], applied with the loads
  bool smooth = false;             ///< displacement: only the component along the push
  /// displacement: Coulomb friction mu between the boundary and the body
  /// (only the component along the push prescribed, the other held by
  /// friction); < 0: none.
  double friction = -1;
  double friction_stiffness = 0; ///< k_t [Pa/m]; 0 = 1000 E_max / the group's length
  std::string where;             ///< "file:line:col" of the table, for messages
};

struct Scene {
  std::string name, description, source, resolved_toml;
  std::filesystem::path mesh_file;
  double element_size = 0; ///< [m], .geo only; 0 = the script's
  int order = 2;           ///< element order for .geo
  std::vector<std::pair<std::string, MaterialSpec>> materials;
  std::vector<BoundarySpec> boundaries;
  std::string analysis = "plane_strain"; ///< or "axisymmetric" (x = r, y = z)
  std::string body_force = "none";       ///< "none", "self_weight" or "buoyant_rubble"
  double gravity = 9.81;                 ///< [m/s^2], along -y
  double water_density = 1010;           ///< [kg/m^3]
  int load_steps = 5;                    ///< steps of the load stage (body force, tractions)
  int steps = 20;
  double tolerance = 1e-8;
  int max_iterations = 25;
  int max_cuts = 12;
  bool extrapolate = true; ///< predictor from the last displacement increment

  std::string indentor; ///< the displacement boundary recorded as u_I, F_I
  /// For `rubble analyze` (Eq. 2.1): the rubble thickness h [m] (0: no
  /// shear strength is derived) and the indentor width w_I [m].
  double rubble_thickness = 0, indentor_width = 0;
  std::filesystem::path output_dir;
  bool vtk = true;
  int vtk_every = 1;
};

/// True when the TOML text has a top-level [continuum] table. Throws
/// rubble::InputError "source:line:col: ..." on a syntax error.
bool is_continuum_scene(const std::string& text, const std::string& source);

/// Parses a continuum scene; relative paths are taken from base_dir;
/// overrides as for the discrete scenes ("key.path=value"). Throws
/// rubble::InputError naming file, line, column and key.
Scene parse_scene(const std::string& text, const std::string& source,
                  const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides = {});
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

struct RunResult {
  std::filesystem::path dir;
  int steps = 0; ///< accepted steps
  int cuts = 0;  ///< step cuts
  int newton_iterations = 0;
  double peak_force = 0;        ///< max F_I [N/m]
  double peak_displacement = 0; ///< u_I at the peak [m]
  double final_force = 0;       ///< F_I at the end [N/m]
};

/// Runs the scene and writes the run directory. Throws rubble::InputError on
/// bad input, rubble::RunError when a step does not converge after
/// max_cuts halvings (the outputs up to the last converged step stay, with
/// summary.json status "failed").
RunResult run(const Scene& scene, bool quiet, std::ostream& log, bool overwrite = false);

} // namespace rubble::continuum
