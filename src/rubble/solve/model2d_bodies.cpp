// The 2D model's bodies that move as a whole (model2d.h): rigid blocks
// (their nodes' forces reduced to a force and a torque, the leapfrog of
// the centre and the angle, the motion placed on the nodes: rigid/rigid2d.h)
// and the prescribed boundaries and bodies, which follow their velocity
// times the motion scale.
#include "rubble/solve/model2d.h"

namespace rubble::solve {

void Model2D::move_bodies(double dt, double kick, bool want_energy, double& kinetic, double& vsum) {
  // Rigid blocks: force and torque about the centre.
  for (std::size_t r = 0; r < _rigid.size(); ++r) {
    rigid::Body2D& rb = _rigid[r];
    if (_sleep.on && _sleep.asleep[rb.body]) continue;
    const auto nodes = _rigid.nodes(r);
    rigid::Wrench2D w = rigid::reduce(rb, nodes, _nodes.x.data(), _nodes.f.data());
    if (_alpha > 0) _dissipation_rate += rigid::damp(rb, _alpha, w);
    if (want_energy) rigid::add_kinetic(rb, w, kick, kinetic);
    vsum += rigid::advance(rb, w, dt);
    rigid::place_nodes(rb, nodes, _rigid.offsets(r), _nodes.x.data(), _nodes.v.data());
  }
  // Prescribed boundary nodes and bodies.
  const double ms = _motion_scale;
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i) {
    const std::int32_t n = _bc_nodes[i];
    const auto& vp = _setup.boundaries[_bc_index[i]].velocity;
    _nodes.v[2 * n] = ms * vp[0];
    _nodes.v[2 * n + 1] = ms * vp[1];
    points::drift<2>(_nodes.xp(n), vp.data(), dt * ms);
  }
  for (auto n : _kinematic_nodes) {
    const auto& vp = _setup.velocity[_body_material[_node_body[n]]];
    _nodes.v[2 * n] = ms * vp[0];
    _nodes.v[2 * n + 1] = ms * vp[1];
    points::drift<2>(_nodes.xp(n), vp.data(), dt * ms);
  }
}

} // namespace rubble::solve
