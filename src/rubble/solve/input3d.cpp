// The 3D DEM model's input from a scene's tables (run3d.h): cuboid blocks
// placed, rotated and jittered as the scene says (seeded by scene.seed),
// blocks of a mesh file, planes and plates, the contact laws and the water.
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/random.h"
#include "rubble/mesh/blocks3d.h"
#include "rubble/rigid/rotation3d.h"
#include "rubble/scene/build.h"
#include "rubble/solve/run3d.h"

#include <array>
#include <cmath>
#include <map>

namespace rubble::solve {

namespace {

using Mat3 = std::array<double, 9>;

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}

// R = Rz Ry Rx for rotations [degrees] about x, then y, then z.
Mat3 rotation_xyz(const double* deg) {
  const double ax = deg[0] * M_PI / 180, ay = deg[1] * M_PI / 180, az = deg[2] * M_PI / 180;
  const Mat3 rx = {1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax)};
  const Mat3 ry = {std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay)};
  const Mat3 rz = {std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1};
  return mul(rz, mul(ry, rx));
}

} // namespace

Model3DInput model3d_input(const scene::Scene& s) {
  if (!s.dem3d) throw InputError(cat(s.source, ": not a 3D DEM scene (scene.dimension = 3)"));
  const scene::Dem3DSpec& d = *s.dem3d;
  Model3DInput in;
  std::map<std::string, std::int32_t> index;
  for (const auto& [name, m] : d.materials) {
    index[name] = static_cast<std::int32_t>(in.setup.material_names.size());
    in.setup.material_names.push_back(name);
    in.setup.density.push_back(m.density);
  }
  in.setup.contact = {d.penalty, d.damping, d.friction};
  for (const auto& p : d.pairs)
    in.setup.pair_laws.push_back(
        {{index.at(p.materials[0]), index.at(p.materials[1])}, {p.penalty, p.damping, p.friction}});
  in.setup.friction_model = d.friction_model == "dynamic"
                                ? contact::law3d::FrictionModel::dynamic
                                : contact::law3d::FrictionModel::stick_slip;
  in.setup.kt_ratio = d.kt_ratio;
  in.setup.margin = d.margin;
  in.setup.boundary_length = d.boundary_length;
  in.setup.gravity = {0, 0, -d.gravity};
  in.setup.water = d.water;
  in.setup.water_density = d.water_density;
  in.setup.water_level = d.water_level;
  in.setup.drag_coefficient = d.drag_coefficient;
  auto kind_of = [&](const std::string& material) {
    const std::string& motion = d.materials.at(material).motion;
    return motion == "free"    ? dem3d::BodyKind::free
           : motion == "fixed" ? dem3d::BodyKind::fixed
                               : dem3d::BodyKind::prescribed;
  };
  // Blocks of the mesh: one body per volume of a block:NAME group.
  if (!s.mesh.file.empty()) {
    const mesh::Mesh m = scene::build_mesh(s);
    std::vector<mesh::Block> blocks = mesh::blocks_of_mesh(m);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const std::string& name = m.material_names()[static_cast<std::size_t>(m.body_material()[b])];
      const scene::Material3DSpec& mat = d.materials.at(name);
      dem3d::BodySpec body;
      body.block = std::move(blocks[b]);
      body.material = index.at(name);
      body.kind = kind_of(name);
      if (body.kind == dem3d::BodyKind::prescribed) {
        body.velocity = {mat.velocity[0], mat.velocity[1], mat.velocity[2]};
        body.omega = {mat.omega[0], mat.omega[1], mat.omega[2]};
      }
      in.bodies.push_back(std::move(body));
      in.block_table.push_back("mesh:" + name);
    }
  }
  Random rng(s.seed);
  for (const scene::Block3DSpec& b : d.blocks) {
    const scene::Material3DSpec& mat = d.materials.at(b.material);
    const Mat3 r0 = rotation_xyz(b.rotation);
    for (int k = 0; k < b.count[2]; ++k)
      for (int j = 0; j < b.count[1]; ++j)
        for (int i = 0; i < b.count[0]; ++i) {
          dem3d::BodySpec body;
          body.material = index.at(b.material);
          body.kind = kind_of(b.material);
          body.block = mesh::cuboid_block(b.size[0], b.size[1], b.size[2], 6, b.divisions[0],
                                          b.divisions[1], b.divisions[2]);
          Mat3 r = r0;
          if (b.jitter > 0) { // a random axis, an angle up to the jitter (seeded)
            const double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * M_PI);
            const double rho = std::sqrt(std::max(0.0, 1 - z * z));
            const double angle = rng.uniform(0, b.jitter) * M_PI / 180;
            const rigid::Quat q =
                rigid::quat_from_axis_angle({rho * std::cos(phi), rho * std::sin(phi), z}, angle);
            r = mul(rigid::rotation_matrix(q), r0);
          }
          mesh::move_block(body.block, {1, 0, 0, 0, 1, 0, 0, 0, 1},
                           {-b.size[0] / 2, -b.size[1] / 2, -b.size[2] / 2});
          std::array<double, 3> c = {b.centre[0] + i * b.spacing[0], b.centre[1] + j * b.spacing[1],
                                     b.centre[2] + k * b.spacing[2]};
          for (int e = 0; e < 3; ++e) // drawn only when asked: other scenes keep their bits
            if (b.shift[e] > 0) c[e] += rng.uniform(-b.shift[e], b.shift[e]);
          mesh::move_block(body.block, r, c);
          if (body.kind == dem3d::BodyKind::prescribed) {
            body.velocity = {mat.velocity[0], mat.velocity[1], mat.velocity[2]};
            body.omega = {mat.omega[0], mat.omega[1], mat.omega[2]};
          } else if (body.kind == dem3d::BodyKind::free) {
            body.velocity = {b.velocity[0], b.velocity[1], b.velocity[2]};
            body.omega = {b.omega[0], b.omega[1], b.omega[2]};
          }
          in.bodies.push_back(std::move(body));
          in.block_table.push_back(b.name);
        }
  }
  for (const scene::Plane3DSpec& p : d.planes) {
    dem3d::PlaneSpec plane;
    plane.name = p.name;
    plane.material = index.at(p.material);
    plane.point = {p.point[0], p.point[1], p.point[2]};
    plane.normal = {p.normal[0], p.normal[1], p.normal[2]};
    plane.velocity = {p.velocity[0], p.velocity[1], p.velocity[2]};
    auto shape = [](const std::string& v) {
      return v == "rectangle" ? dem3d::PlateShape::rectangle
             : v == "disc"    ? dem3d::PlateShape::disc
                              : dem3d::PlateShape::none;
    };
    plane.shape = shape(p.shape);
    plane.axis = {p.axis[0], p.axis[1], p.axis[2]};
    plane.size[0] = p.shape == "disc" ? p.diameter : p.size[0];
    plane.size[1] = p.size[1];
    plane.hole = shape(p.hole);
    plane.hole_size[0] = p.hole == "disc" ? p.hole_diameter : p.hole_size[0];
    plane.hole_size[1] = p.hole_size[1];
    plane.hole_centre[0] = p.hole_centre[0];
    plane.hole_centre[1] = p.hole_centre[1];
    in.planes.push_back(plane);
  }
  return in;
}

} // namespace rubble::solve
