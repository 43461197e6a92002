#include "rubble/continuum/model.h"
#include "rubble/continuum/model_snes.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/la/petsc.h"

#include <petscsnes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <numeric>
#include <span>
#include <stdexcept>
#include <utility>

namespace rubble::continuum {
namespace {

// The stiffness of corner points, relative to the elastic (see evaluate).
constexpr double corner_stiffness = 1e-3;

// Shape functions and their derivatives in the reference triangle (xi, eta):
// tri3: linear; tri6: quadratic, gmsh's order (corners, then the mid nodes of
// edges 0-1, 1-2, 2-0).
void shape(int nn, double xi, double eta, double* n, double* dxi, double* deta) {
  const double l1 = 1 - xi - eta, l2 = xi, l3 = eta;
  if (nn == 3) {
    n[0] = l1, n[1] = l2, n[2] = l3;
    dxi[0] = -1, dxi[1] = 1, dxi[2] = 0;
    deta[0] = -1, deta[1] = 0, deta[2] = 1;
    return;
  }
  n[0] = l1 * (2 * l1 - 1), n[1] = l2 * (2 * l2 - 1), n[2] = l3 * (2 * l3 - 1);
  n[3] = 4 * l1 * l2, n[4] = 4 * l2 * l3, n[5] = 4 * l3 * l1;
  dxi[0] = -(4 * l1 - 1), dxi[1] = 4 * l2 - 1, dxi[2] = 0;
  dxi[3] = 4 * (l1 - l2), dxi[4] = 4 * l3, dxi[5] = -4 * l3;
  deta[0] = -(4 * l1 - 1), deta[1] = 0, deta[2] = 4 * l3 - 1;
  deta[3] = -4 * l2, deta[4] = 4 * l2, deta[5] = 4 * (l1 - l3);
}

// Gauss rules on the reference triangle (area 1/2): 1 point for tri3, the
// 3-point rule (degree 2) for tri6.
struct Rule {
  int n;
  double xi[3], eta[3], w[3];
};
Rule rule(int nn) {
  if (nn == 3) return {1, {1.0 / 3}, {1.0 / 3}, {0.5}};
  return {3, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}, {1.0 / 6, 1.0 / 6, 1.0 / 6}};
}

// Integrals of the shape functions along a boundary facet (2 nodes for tri3
// edges, 3 for tri6: corners, then the midside node), with the 3-point
// Gauss rule on [-1, 1], exact for the edge's shape functions times a
// constant on straight edges: add(i, integral of N_i [m], times r in
// axisymmetry) for each node, once per Gauss point. cn: the facet's
// continuum nodes; returns the facet's length [m].
template <typename Add>
double integrate_facet(std::span<const std::int32_t> cn, const std::vector<double>& xy, bool axi,
                       Add add) {
  const double gx[3] = {-std::sqrt(0.6), 0, std::sqrt(0.6)}, gw[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  const int nf = static_cast<int>(cn.size());
  double length = 0;
  for (int g = 0; g < 3; ++g) {
    const double xi = gx[g];
    double nsh[3], dsh[3];
    if (nf == 2) {
      nsh[0] = 0.5 * (1 - xi), nsh[1] = 0.5 * (1 + xi);
      dsh[0] = -0.5, dsh[1] = 0.5;
    } else {
      nsh[0] = 0.5 * xi * (xi - 1), nsh[1] = 0.5 * xi * (xi + 1), nsh[2] = 1 - xi * xi;
      dsh[0] = xi - 0.5, dsh[1] = xi + 0.5, dsh[2] = -2 * xi;
    }
    double dx = 0, dy = 0, r = 0;
    for (int i = 0; i < nf; ++i) {
      dx += dsh[i] * xy[2 * cn[i]], dy += dsh[i] * xy[2 * cn[i] + 1];
      r += nsh[i] * xy[2 * cn[i]];
    }
    length += std::hypot(dx, dy) * gw[g];
    const double jac = std::hypot(dx, dy) * gw[g] * (axi ? r : 1.0);
    for (int i = 0; i < nf; ++i) add(i, nsh[i] * jac);
  }
  return length;
}

std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

} // namespace

Model::~Model() = default;

Model::Model(const mesh::Mesh& mesh, std::vector<MohrCoulomb> materials,
             std::vector<std::array<double, 2>> body_force, std::vector<BoundaryCondition> bcs,
             bool axisymmetric)
    : _axisymmetric(axisymmetric), _materials(std::move(materials)), _body(std::move(body_force)),
      _bcs(std::move(bcs)) {
  if (mesh.gdim() != 2 ||
      (mesh.cell_type() != mesh::CellType::tri3 && mesh.cell_type() != mesh::CellType::tri6))
    throw InputError(cat("continuum: the mesh has ", mesh::to_string(mesh.cell_type()),
                         " cells; the plane-strain model takes tri6 (or tri3) cells"));
  if (_materials.size() != mesh.material_names().size() || _body.size() != _materials.size())
    throw std::invalid_argument("continuum::Model: one material and body force per mesh material");
  for (std::size_t m = 0; m < _materials.size(); ++m) try {
      check(_materials[m]);
    } catch (const std::invalid_argument& e) {
      throw InputError(cat("continuum: material '", mesh.material_names()[m], "': ", e.what()));
    }

  // Join the paired nodes of the bond facets into one continuum node.
  const std::int32_t nmesh = mesh.num_nodes();
  std::vector<std::int32_t> parent(static_cast<std::size_t>(nmesh));
  std::iota(parent.begin(), parent.end(), 0);
  const auto& bf = mesh.bonds();
  for (std::size_t k = 0; k < bf.nodes_a.size(); ++k) {
    const auto a = find_root(parent, bf.nodes_a[k]), b = find_root(parent, bf.nodes_b[k]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  _node_map.assign(static_cast<std::size_t>(nmesh), -1);
  std::int32_t nc = 0;
  for (std::int32_t i = 0; i < nmesh; ++i) {
    const auto r = find_root(parent, i);
    if (_node_map[r] < 0) _node_map[r] = nc++;
    _node_map[i] = _node_map[r];
  }
  _xy.assign(2 * static_cast<std::size_t>(nc), 0.0);
  for (std::int32_t i = 0; i < nmesh; ++i) {
    _xy[2 * _node_map[i]] = mesh.x()[3 * i];
    _xy[2 * _node_map[i] + 1] = mesh.x()[3 * i + 1];
  }

  _nn = mesh::num_nodes(mesh.cell_type());
  _ncells = mesh.num_cells();
  _conn.resize(static_cast<std::size_t>(_ncells) * _nn);
  _cell_material.resize(static_cast<std::size_t>(_ncells));
  for (std::int32_t c = 0; c < _ncells; ++c) {
    const auto l = mesh.cells().links(c);
    for (int i = 0; i < _nn; ++i) _conn[static_cast<std::size_t>(c) * _nn + i] = _node_map[l[i]];
    _cell_material[c] = mesh.body_material()[mesh.cell_body()[c]];
  }

  // Gauss-point geometry and the body-force vector.
  const Rule q = rule(_nn);
  _ngp = q.n;
  const std::size_t ngp_total = static_cast<std::size_t>(_ncells) * _ngp;
  _dn.resize(ngp_total * 2 * _nn);
  _wdet.resize(ngp_total);
  _rgp.assign(_axisymmetric ? ngp_total : 0, 0.0);
  _shape.resize(static_cast<std::size_t>(_ngp) * _nn);
  if (_axisymmetric) {
    double xmax = 0;
    for (std::int32_t i = 0; i < nc; ++i) xmax = std::max(xmax, std::abs(_xy[2 * i]));
    for (std::int32_t i = 0; i < nc; ++i)
      if (_xy[2 * i] < -1e-12 * xmax)
        throw InputError(cat("continuum: axisymmetric analysis takes x as the radius, x >= 0; "
                             "a node is at (",
                             _xy[2 * i], ", ", _xy[2 * i + 1], ")"));
  }
  _f_body.assign(_xy.size(), 0.0);
  double n[6], dxi[6], deta[6];
  for (std::int32_t c = 0; c < _ncells; ++c) {
    const std::int32_t* cn = &_conn[static_cast<std::size_t>(c) * _nn];
    const auto& b = _body[_cell_material[c]];
    for (int g = 0; g < _ngp; ++g) {
      shape(_nn, q.xi[g], q.eta[g], n, dxi, deta);
      double j00 = 0, j01 = 0, j10 = 0, j11 = 0; // d(x, y) / d(xi, eta)
      for (int i = 0; i < _nn; ++i) {
        const double x = _xy[2 * cn[i]], y = _xy[2 * cn[i] + 1];
        j00 += dxi[i] * x, j01 += deta[i] * x;
        j10 += dxi[i] * y, j11 += deta[i] * y;
      }
      const double det = j00 * j11 - j01 * j10;
      if (!(det > 0))
        throw InputError(cat("continuum: cell ", c, " is inverted or degenerate (det J = ", det,
                             " at Gauss point ", g, ")"));
      const std::size_t gp = static_cast<std::size_t>(c) * _ngp + g;
      double* d = &_dn[gp * 2 * _nn];
      for (int i = 0; i < _nn; ++i) {
        d[i] = (j11 * dxi[i] - j10 * deta[i]) / det;        // dN/dx
        d[_nn + i] = (-j01 * dxi[i] + j00 * deta[i]) / det; // dN/dy
      }
      double r = 1; // axisymmetric: the weight per radian carries the radius
      if (_axisymmetric) {
        r = 0;
        for (int i = 0; i < _nn; ++i) r += n[i] * _xy[2 * cn[i]];
        _rgp[gp] = r;
      }
      if (c == 0)
        for (int i = 0; i < _nn; ++i) _shape[g * _nn + i] = n[i];
      _wdet[gp] = q.w[g] * det * r;
      for (int i = 0; i < _nn; ++i) {
        _f_body[2 * cn[i]] += n[i] * b[0] * _wdet[gp];
        _f_body[2 * cn[i] + 1] += n[i] * b[1] * _wdet[gp];
      }
    }
  }

  // Constraints: fixed and roller boundaries first, then moving ones, which
  // win on shared nodes; two moving boundaries must agree.
  std::vector<std::int32_t> owner(_xy.size(), -1);
  std::vector<double> value(_xy.size(), 0.0);
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t k = 0; k < _bcs.size(); ++k) {
      const auto& bc = _bcs[k];
      if (bc.moving() != (pass == 1)) continue;
      const auto* group = mesh.find_boundary(bc.group);
      if (!group)
        throw InputError(cat("continuum: the mesh has no boundary group '", bc.group, "'"));
      for (const auto& f : group->facets)
        for (const auto node : mesh.facet_node_ids(f)) {
          const auto cnode = _node_map[node];
          for (int d = 0; d < 2; ++d) {
            if (!(d == 0 ? bc.fix_x : bc.fix_y)) continue;
            const std::size_t dof = 2 * static_cast<std::size_t>(cnode) + d;
            const double v = d == 0 ? bc.ux : bc.uy;
            if (pass == 1 && owner[dof] >= 0 && _bcs[owner[dof]].moving() && value[dof] != v)
              throw InputError(cat("continuum: boundaries '", _bcs[owner[dof]].group, "' and '",
                                   bc.group, "' prescribe different u_", d == 0 ? "x" : "y",
                                   " at the node at (", _xy[2 * cnode], ", ", _xy[2 * cnode + 1],
                                   ")"));
            owner[dof] = static_cast<std::int32_t>(k);
            value[dof] = v;
          }
        }
    }
  _f_gravity = _f_body;
  // Tractions (constant on each facet).
  std::vector<std::int32_t> facet_nodes;
  auto continuum_nodes = [&](const auto& f) -> std::span<const std::int32_t> {
    facet_nodes.clear();
    for (const auto node : mesh.facet_node_ids(f)) facet_nodes.push_back(_node_map[node]);
    return facet_nodes;
  };
  for (const auto& bc : _bcs) {
    if (bc.tx == 0 && bc.ty == 0) continue;
    const auto* group = mesh.find_boundary(bc.group);
    if (!group) throw InputError(cat("continuum: the mesh has no boundary group '", bc.group, "'"));
    for (const auto& f : group->facets) {
      const auto cn = continuum_nodes(f);
      integrate_facet(cn, _xy, _axisymmetric, [&](int i, double w) {
        _f_body[2 * cn[i]] += bc.tx * w;
        _f_body[2 * cn[i] + 1] += bc.ty * w;
      });
    }
  }

  _constrained.assign(_xy.size(), 0);
  for (std::size_t dof = 0; dof < _xy.size(); ++dof)
    if (owner[dof] >= 0) {
      _cdof.push_back(static_cast<std::int32_t>(dof));
      _cowner.push_back(owner[dof]);
      _cvalue.push_back(value[dof]);
      _constrained[dof] = 1;
    }

  // Frictional contact: the nodes of each frictional group, their dofs and
  // tributary lengths (the integral of the edge shape functions, times r in
  // axisymmetry: the same 3-point rule as the tractions).
  double young_max = 0;
  for (const auto& m : _materials) young_max = std::max(young_max, m.young);
  for (std::size_t k = 0; k < _bcs.size(); ++k) {
    const auto& bc = _bcs[k];
    if (bc.friction < 0) continue;
    if (bc.fix_x == bc.fix_y)
      throw InputError(cat("continuum: boundary '", bc.group,
                           "': friction needs one prescribed (normal) component, not ",
                           bc.fix_x ? "both" : "none"));
    const int nd = bc.fix_x ? 0 : 1; // normal component
    const double push = nd == 0 ? bc.ux : bc.uy;
    if (push == 0)
      throw InputError(cat("continuum: boundary '", bc.group,
                           "': friction needs a displacement along the normal (it tells which "
                           "side is in compression)"));
    const auto* group = mesh.find_boundary(bc.group);
    std::map<std::int32_t, double> weight;
    double length = 0;
    for (const auto& f : group->facets) {
      const auto cn = continuum_nodes(f);
      length +=
          integrate_facet(cn, _xy, _axisymmetric, [&](int i, double w) { weight[cn[i]] += w; });
    }
    const double kt = bc.friction_stiffness > 0 ? bc.friction_stiffness
                                                : 1000 * young_max / std::max(length, 1e-300);
    for (const auto& [node, w] : weight) {
      const std::int32_t t_dof = 2 * node + (1 - nd), n_dof = 2 * node + nd;
      // A node whose tangential component another boundary holds (a corner
      // shared with a roller or a fixed boundary) keeps that constraint; a
      // node whose normal component another boundary owns has no contact
      // here.
      if (_constrained[t_dof] || !_constrained[n_dof] || owner[n_dof] != static_cast<int>(k) ||
          w <= 0)
        continue;
      _fric.push_back({static_cast<std::int32_t>(k), node, t_dof, n_dof, push > 0 ? 1.0 : -1.0,
                       bc.friction, kt * w});
    }
  }
  _fslip.assign(_fric.size(), 0.0);
  _fslip_trial = _ft = _fn = _ft_trial = _fn_trial = _fslip;
  _fslipping.assign(_fric.size(), 0);
  _fslipping_trial = _fslipping;

  // State.
  _u.assign(_xy.size(), 0.0);
  _u_trial = _u;
  _resid.assign(_xy.size(), 0.0);
  _reaction_force.assign(_xy.size(), 0.0);
  _stress.assign(4 * ngp_total, 0.0);
  _stress_trial = _stress;
  _hist.assign(ngp_total, PointHistory{});
  _hist_trial = _hist;
  _state.assign(ngp_total, 0);
  _state_trial = _state;
  _ke.resize(static_cast<std::size_t>(4) * _nn * _nn);

  // PETSc: the matrix with its exact nonzero pattern (node adjacency), the
  // vectors and a direct solver.
  la::ensure_petsc();
  _petsc = std::make_unique<Petsc>(this);
  std::vector<std::vector<std::int32_t>> adj(static_cast<std::size_t>(nc));
  for (std::int32_t c = 0; c < _ncells; ++c)
    for (int i = 0; i < _nn; ++i)
      for (int j = 0; j < _nn; ++j)
        adj[_conn[static_cast<std::size_t>(c) * _nn + i]].push_back(
            _conn[static_cast<std::size_t>(c) * _nn + j]);
  std::vector<PetscInt> nnz(_xy.size());
  for (std::int32_t i = 0; i < nc; ++i) {
    auto& a = adj[i];
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    nnz[2 * i] = nnz[2 * i + 1] = static_cast<PetscInt>(2 * a.size());
  }
  const auto ndof = static_cast<PetscInt>(_xy.size());
  la::check(MatCreateSeqAIJ(PETSC_COMM_SELF, ndof, ndof, 0, nnz.data(), &_petsc->k),
            "MatCreateSeqAIJ");
  la::check(MatSetOption(_petsc->k, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
  la::check(MatSetOption(_petsc->k, MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE), "MatSetOption");
  la::check(VecCreateSeq(PETSC_COMM_SELF, ndof, &_petsc->x), "VecCreateSeq");
  la::check(VecDuplicate(_petsc->x, &_petsc->f), "VecDuplicate");
  _petsc->rows.assign(_cdof.begin(), _cdof.end());
  // The scale of the constrained rows: the mean diagonal of the stiffness
  // at the undeformed state (elastic).
  evaluate(0, true);
  {
    PetscReal sum = 0;
    la::check(MatGetDiagonal(_petsc->k, _petsc->f), "MatGetDiagonal");
    la::check(VecNorm(_petsc->f, NORM_1, &sum), "VecNorm");
    _petsc->diag = ndof > 0 && sum > 0 ? sum / static_cast<double>(ndof) : 1.0;
  }
  _petsc->make_snes();
}

std::array<double, 2> Model::total_load() const {
  std::array<double, 2> f{0, 0};
  for (std::size_t i = 0; i < _f_body.size(); ++i) f[i % 2] += _f_body[i];
  return f;
}

double Model::body_force_potential() const {
  double e = 0;
  for (std::size_t i = 0; i < _u.size(); ++i) e -= _f_gravity[i] * _u[i];
  return _lambda_b * e;
}

double Model::cell_measure(std::int32_t c) const {
  double a = 0;
  for (int g = 0; g < _ngp; ++g) a += _wdet[static_cast<std::size_t>(c) * _ngp + g];
  return a;
}

std::array<double, 2> Model::reaction(std::size_t bc) const {
  std::array<double, 2> f{0, 0};
  for (std::size_t k = 0; k < _cdof.size(); ++k)
    if (static_cast<std::size_t>(_cowner[k]) == bc) f[_cdof[k] % 2] += _reaction_force[_cdof[k]];
  // Friction: the body feels -T at the tangential dofs.
  for (std::size_t i = 0; i < _fric.size(); ++i)
    if (static_cast<std::size_t>(_fric[i].bc) == bc) f[_fric[i].t_dof % 2] -= _ft[i];
  return f;
}

std::vector<Model::FrictionNode> Model::friction_nodes() const {
  std::vector<FrictionNode> out;
  for (std::size_t i = 0; i < _fric.size(); ++i)
    out.push_back({_fric[i].bc, _fric[i].node, _ft[i], _fn[i], _fslipping[i] != 0});
  return out;
}

void Model::friction_pass(bool tangent) {
  for (std::size_t i = 0; i < _fric.size(); ++i) {
    const Friction& f = _fric[i];
    // The compressive normal reaction: f_int - f_ext at the prescribed
    // normal dof is the force the constraint puts on the body.
    const double n = std::max(0.0, f.sign * _resid[f.n_dof]);
    const double trial = f.k * (_u_trial[f.t_dof] - _fslip[i]);
    const double cap = f.mu * n;
    double t = trial;
    bool slipping = false;
    if (std::abs(trial) > cap) {
      t = std::copysign(cap, trial);
      slipping = true;
    }
    _ft_trial[i] = t;
    _fn_trial[i] = n;
    _fslipping_trial[i] = slipping;
    _fslip_trial[i] = slipping ? _u_trial[f.t_dof] - t / f.k : _fslip[i];
    _resid[f.t_dof] += t;
    // Stuck: the spring's stiffness. Slipping: mu N depends on the normal
    // reaction, whose derivative is left out (Newton converges linearly
    // where nodes slip).
    if (tangent && !slipping) {
      const PetscInt d = f.t_dof;
      la::check(MatSetValue(_petsc->k, d, d, f.k, ADD_VALUES), "MatSetValue");
    }
  }
}

void Model::evaluate(double lambda_body, bool tangent) {
  for (std::size_t i = 0; i < _resid.size(); ++i) _resid[i] = -lambda_body * _f_body[i];
  if (tangent) la::check(MatZeroEntries(_petsc->k), "MatZeroEntries");
  const int nd = 2 * _nn;
  PetscInt idx[12];
  double ue[12], fe[12];
  for (std::int32_t c = 0; c < _ncells; ++c) {
    const std::int32_t* cn = &_conn[static_cast<std::size_t>(c) * _nn];
    const MohrCoulomb& mat = _materials[_cell_material[c]];
    for (int i = 0; i < _nn; ++i) {
      idx[2 * i] = 2 * cn[i], idx[2 * i + 1] = 2 * cn[i] + 1;
      ue[2 * i] = _u_trial[2 * cn[i]], ue[2 * i + 1] = _u_trial[2 * cn[i] + 1];
    }
    std::fill(fe, fe + nd, 0.0);
    if (tangent) std::fill(_ke.begin(), _ke.begin() + nd * nd, 0.0);
    for (int g = 0; g < _ngp; ++g) {
      const std::size_t gp = static_cast<std::size_t>(c) * _ngp + g;
      const double* dx = &_dn[gp * nd];
      const double* dy = dx + _nn;
      // Hoop terms (axisymmetric, x = r): N_i / r, else 0.
      double hoop[6] = {0, 0, 0, 0, 0, 0};
      if (_axisymmetric)
        for (int i = 0; i < _nn; ++i) hoop[i] = _shape[g * _nn + i] / _rgp[gp];
      std::array<double, 4> eps{0, 0, 0, 0};
      for (int i = 0; i < _nn; ++i) {
        eps[0] += dx[i] * ue[2 * i];
        eps[1] += dy[i] * ue[2 * i + 1];
        eps[2] += dy[i] * ue[2 * i] + dx[i] * ue[2 * i + 1];
        eps[3] += hoop[i] * ue[2 * i];
      }
      const PointUpdate up = update(mat, eps, _hist[gp]);
      if (!std::isfinite(up.stress[0] + up.stress[1] + up.stress[2] + up.stress[3]))
        throw RunError(cat("continuum: non-finite stress in cell ", c, " at Gauss point ", g));
      std::copy(up.stress.begin(), up.stress.end(), &_stress_trial[4 * gp]);
      _hist_trial[gp] = up.history;
      _state_trial[gp] = static_cast<std::int8_t>(up.state);
      const double w = _wdet[gp];
      // f_e += B^T sigma w; B rows per node: (dx, 0), (0, dy), (dy, dx),
      // (hoop, 0).
      for (int i = 0; i < _nn; ++i) {
        fe[2 * i] += (dx[i] * up.stress[0] + dy[i] * up.stress[2] + hoop[i] * up.stress[3]) * w;
        fe[2 * i + 1] += (dy[i] * up.stress[1] + dx[i] * up.stress[2]) * w;
      }
      if (!tangent) continue;
      // k_e += B^T C B w, C = the 4 x 4 consistent tangent (its fourth row
      // and column meet zero hoop terms in plane strain). At a corner point
      // (apex, cut-off corner) the consistent tangent is zero; an element
      // whose points all sit at corners would leave its nodes without
      // stiffness and the matrix singular, so corner points take
      // corner_stiffness x the elastic tangent instead (Newton then
      // converges linearly where they change, quadratically elsewhere).
      double reg[16];
      const double* t = up.tangent.data();
      if (up.corner) {
        const double lam = corner_stiffness * lame_lambda(mat),
                     mu = corner_stiffness * shear_modulus(mat);
        const double d[16] = {lam + 2 * mu, lam, 0,   lam, lam, lam + 2 * mu, 0, lam, 0, 0,
                              mu,           0,   lam, lam, 0,   lam + 2 * mu};
        std::copy(d, d + 16, reg);
        t = reg;
      }
      for (int j = 0; j < _nn; ++j) {
        // C B_j for the two columns of node j: x = C (dx, 0, dy, hoop),
        // y = C (0, dy, dx, 0).
        double cx[4], cy[4];
        for (int r = 0; r < 4; ++r) {
          cx[r] = t[4 * r] * dx[j] + t[4 * r + 2] * dy[j] + t[4 * r + 3] * hoop[j];
          cy[r] = t[4 * r + 1] * dy[j] + t[4 * r + 2] * dx[j];
        }
        for (int i = 0; i < _nn; ++i) {
          double* row_x = &_ke[static_cast<std::size_t>(2 * i) * nd];
          double* row_y = row_x + nd;
          row_x[2 * j] += (dx[i] * cx[0] + dy[i] * cx[2] + hoop[i] * cx[3]) * w;
          row_x[2 * j + 1] += (dx[i] * cy[0] + dy[i] * cy[2] + hoop[i] * cy[3]) * w;
          row_y[2 * j] += (dy[i] * cx[1] + dx[i] * cx[2]) * w;
          row_y[2 * j + 1] += (dy[i] * cy[1] + dx[i] * cy[2]) * w;
        }
      }
    }
    for (int i = 0; i < nd; ++i) _resid[idx[i]] += fe[i];
    if (tangent)
      la::check(MatSetValues(_petsc->k, nd, idx, nd, idx, _ke.data(), ADD_VALUES), "MatSetValues");
  }
  if (!_fric.empty()) friction_pass(tangent);
  if (tangent) {
    la::check(MatAssemblyBegin(_petsc->k, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    la::check(MatAssemblyEnd(_petsc->k, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  }
}

} // namespace rubble::continuum
