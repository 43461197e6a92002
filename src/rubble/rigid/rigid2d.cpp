#include "rubble/rigid/rigid2d.h"

namespace rubble::rigid {

RigidBodies2D::RigidBodies2D(std::span<const std::uint8_t> is_rigid,
                             std::span<const std::int32_t> cells,
                             std::span<const std::int32_t> cell_body,
                             std::span<const double> density, std::span<const double> area,
                             std::span<const std::int32_t> node_body, std::span<const double> X) {
  _index.assign(is_rigid.size(), -1);
  for (std::size_t b = 0; b < is_rigid.size(); ++b)
    if (is_rigid[b]) {
      _index[b] = static_cast<std::int32_t>(_bodies.size());
      Body2D body;
      body.body = static_cast<std::int32_t>(b);
      _bodies.push_back(body);
    }
  if (_bodies.empty()) return;
  const std::size_t nc = cell_body.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int32_t r = _index[static_cast<std::size_t>(cell_body[c])];
    if (r < 0) continue;
    const double mc = density[c] * area[c];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 2; ++k) _bodies[r].c[k] += mc / 3 * X[2 * cells[3 * c + i] + k];
    _bodies[r].mass += mc;
  }
  for (auto& b : _bodies)
    for (double& ck : b.c) ck /= b.mass;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int32_t r = _index[static_cast<std::size_t>(cell_body[c])];
    if (r < 0) continue;
    double p[3][2];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 2; ++k) p[i][k] = X[2 * cells[3 * c + i] + k] - _bodies[r].c[k];
    _bodies[r].inertia += density[c] * area[c] / 6.0 * triangle_polar_sum(p);
  }
  const std::size_t nn = node_body.size();
  std::vector<std::int32_t> count(_bodies.size() + 1, 0);
  for (std::size_t n = 0; n < nn; ++n)
    if (const std::int32_t r = _index[static_cast<std::size_t>(node_body[n])]; r >= 0)
      ++count[static_cast<std::size_t>(r) + 1];
  for (std::size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
  std::vector<std::int32_t> data(static_cast<std::size_t>(count.back()));
  std::vector<std::int32_t> pos(count.begin(), count.end() - 1);
  for (std::size_t n = 0; n < nn; ++n)
    if (const std::int32_t r = _index[static_cast<std::size_t>(node_body[n])]; r >= 0)
      data[static_cast<std::size_t>(pos[r]++)] = static_cast<std::int32_t>(n);
  _nodes = graph::AdjacencyList<std::int32_t>(std::move(data), std::move(count));
  _offset.resize(2 * _nodes.array().size());
  for (std::size_t r = 0; r < _bodies.size(); ++r) {
    const auto nodes = this->nodes(r);
    double* o = &_offset[2 * static_cast<std::size_t>(_nodes.offsets()[r])];
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (int k = 0; k < 2; ++k) o[2 * i + k] = X[2 * nodes[i] + k] - _bodies[r].c[k];
  }
}

double RigidBodies2D::max_radius2(std::size_t r) const {
  const double* o = offsets(r);
  double rmax2 = 0;
  for (std::size_t i = 0; i < nodes(r).size(); ++i)
    rmax2 = std::max(rmax2, o[2 * i] * o[2 * i] + o[2 * i + 1] * o[2 * i + 1]);
  return rmax2;
}

std::size_t RigidBodies2D::memory() const {
  return _bodies.capacity() * sizeof(Body2D) + _index.capacity() * sizeof(std::int32_t) +
         _nodes.array().capacity() * sizeof(std::int32_t) +
         _nodes.offsets().capacity() * sizeof(std::int32_t) + _offset.capacity() * sizeof(double);
}

} // namespace rubble::rigid
