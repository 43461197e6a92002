#include "rubble/solve/run_checkpoint.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <limits>

namespace rubble::solve::detail {
namespace {

// The ten energies of the ledger, in one order for every dataset.
void append_energies(std::vector<double>& v, const Energies& e) {
  v.insert(v.end(), {e.kinetic, e.strain, e.contact, e.gravity, e.buoyancy, e.work_in, e.dissipated,
                     e.bond, e.bond_dissipated, e.residual});
}
Energies energies_at(const double* v) {
  Energies e;
  e.kinetic = v[0];
  e.strain = v[1];
  e.contact = v[2];
  e.gravity = v[3];
  e.buoyancy = v[4];
  e.work_in = v[5];
  e.dissipated = v[6];
  e.bond = v[7];
  e.bond_dissipated = v[8];
  e.residual = v[9];
  return e;
}

} // namespace

io::Checkpoint to_checkpoint(const Model2D::Snapshot& s, const std::string& phase) {
  io::Checkpoint c;
  c.reals["x"] = s.x;
  c.reals["v"] = s.v;
  c.reals["rigid"] = s.rigid;
  auto& scalars = c.reals["scalars"];
  scalars.push_back(s.time);
  append_energies(scalars, s.energy);
  scalars.push_back(s.energy0);
  c.integers["counters"] = {s.steps, s.energy0_set ? 1 : 0};
  const bonds::BondHistory& h = s.bonds;
  c.integers["bond_state"] = std::vector<std::int64_t>(h.state.size());
  for (std::size_t i = 0; i < h.state.size(); ++i)
    c.integers["bond_state"][i] = static_cast<std::int64_t>(h.state[i]);
  c.reals["bond_f0"] = h.f0;
  c.reals["bond_force0"] = h.force0;
  c.reals["bond_delta_f"] = h.delta_f;
  c.reals["bond_delta_0"] = h.delta_0;
  c.reals["bond_delta_m"] = h.delta_m;
  c.reals["bond_mix"] = h.mix;
  c.reals["bond_dissipated"] = h.dissipated;
  c.integers["friction_pairs"] =
      std::vector<std::int64_t>(s.friction_pairs.begin(), s.friction_pairs.end());
  c.reals["friction_force"] = s.friction_force;
  c.reals["friction_last_dt"] = {s.last_dt};
  c.reals["body_points"] = s.body_points;
  if (!s.asleep.empty()) {
    c.reals["sleep_asleep"] = std::vector<double>(s.asleep.begin(), s.asleep.end());
    c.reals["sleep_rest"] = s.rest;
    c.reals["sleep_scalars"] = {s.sleep_check_time, s.sleep.kinetic_removed};
    c.integers["sleep_counters"] = {s.sleep.cell_steps_skipped, s.sleep.sleeps, s.sleep.wakes};
  }
  c.strings["phase"] = phase;
  return c;
}

Model2D::Snapshot from_checkpoint(const io::Checkpoint& c, const std::filesystem::path& file) {
  auto need = [&](const char* name) -> const std::vector<double>& {
    auto it = c.reals.find(name);
    if (it == c.reals.end())
      throw InputError(cat(file.string(), ": checkpoint has no '", name, "'"));
    return it->second;
  };
  const auto& sc = need("scalars");
  auto it = c.integers.find("counters");
  auto st = c.integers.find("bond_state");
  if (sc.size() != 12 || it == c.integers.end() || it->second.size() != 2 || st == c.integers.end())
    throw InputError(cat(file.string(), ": not a rubble 2D checkpoint of this version"));
  Model2D::Snapshot s;
  s.time = sc[0];
  s.energy = energies_at(&sc[1]);
  s.energy0 = sc[11];
  s.steps = it->second[0];
  s.energy0_set = it->second[1] != 0;
  s.x = need("x");
  s.v = need("v");
  s.rigid = need("rigid");
  bonds::BondHistory& h = s.bonds;
  h.state.resize(st->second.size());
  for (std::size_t i = 0; i < h.state.size(); ++i)
    h.state[i] = static_cast<bonds::BondState>(st->second[i]);
  h.f0 = need("bond_f0");
  h.force0 = need("bond_force0");
  h.delta_f = need("bond_delta_f");
  h.delta_0 = need("bond_delta_0");
  h.delta_m = need("bond_delta_m");
  h.mix = need("bond_mix");
  h.dissipated = need("bond_dissipated");
  // Friction history (checkpoints from before it: none, and the next
  // step's dt for the first increment).
  s.last_dt = -1;
  if (auto fp = c.integers.find("friction_pairs"); fp != c.integers.end()) {
    for (std::int64_t v : fp->second) {
      if (v < 0 || v > std::numeric_limits<std::int32_t>::max())
        throw InputError(
            cat(file.string(), ": friction_pairs holds ", v, ", not a surface triangle index"));
      s.friction_pairs.push_back(static_cast<std::int32_t>(v));
    }
    s.friction_force = need("friction_force");
    const auto& ld = need("friction_last_dt");
    if (ld.size() != 1)
      throw InputError(cat(file.string(), ": friction_last_dt must hold one value"));
    s.last_dt = ld[0];
    s.body_points = need("body_points");
  }
  // Sleeping (checkpoints without it: every body awake).
  if (c.reals.count("sleep_asleep")) {
    for (double a : need("sleep_asleep")) s.asleep.push_back(a != 0 ? 1 : 0);
    s.rest = need("sleep_rest");
    const auto& sc2 = need("sleep_scalars");
    auto sn = c.integers.find("sleep_counters");
    if (sc2.size() != 2 || sn == c.integers.end() || sn->second.size() != 3 ||
        s.rest.size() != s.asleep.size())
      throw InputError(cat(file.string(), ": malformed sleeping state"));
    s.sleep_check_time = sc2[0];
    s.sleep.kinetic_removed = sc2[1];
    s.sleep.cell_steps_skipped = sn->second[0];
    s.sleep.sleeps = sn->second[1];
    s.sleep.wakes = sn->second[2];
  }
  return s;
}

void put_state(io::Checkpoint& c, const DriverState& d) {
  auto& v = c.reals["driver"];
  v = {d.phase,   d.t_offset, d.tare,         d.next_hist, d.next_frame,
       d.next_cp, d.impulse,  d.impulse_time, d.last_raw,  d.max_overlap};
  append_energies(v, d.first);
  c.integers["driver"] = {
      d.tared ? 1 : 0, d.settle_done ? 1 : 0, d.next_snap, d.have_first ? 1 : 0, d.rows, d.frames};
}

DriverState get_state(const io::Checkpoint& c, const std::filesystem::path& file) {
  auto r = c.reals.find("driver");
  auto i = c.integers.find("driver");
  if (r == c.reals.end() || i == c.integers.end() || r->second.size() != 20 ||
      i->second.size() != 6)
    throw InputError(cat(file.string(),
                         ": the checkpoint holds no run-loop state (written by an older rubble): "
                         "it cannot be resumed bit for bit; rerun the scene"));
  const auto& v = r->second;
  const auto& n = i->second;
  DriverState d;
  d.phase = v[0];
  d.t_offset = v[1];
  d.tare = v[2];
  d.next_hist = v[3];
  d.next_frame = v[4];
  d.next_cp = v[5];
  d.impulse = v[6];
  d.impulse_time = v[7];
  d.last_raw = v[8];
  d.max_overlap = v[9];
  d.first = energies_at(&v[10]);
  d.tared = n[0] != 0;
  d.settle_done = n[1] != 0;
  d.next_snap = n[2];
  d.have_first = n[3] != 0;
  d.rows = n[4];
  d.frames = n[5];
  if ((d.phase != 0 && d.phase != 1) || d.next_snap < 0 || d.rows < 0 || d.frames < 0)
    throw InputError(cat(file.string(), ": the checkpoint's run-loop state is malformed"));
  return d;
}

std::string checkpoint_string(const io::Checkpoint& c, const char* key,
                              const std::filesystem::path& file) {
  auto it = c.strings.find(key);
  if (it == c.strings.end())
    throw InputError(cat(file.string(), ": the checkpoint has no '", key,
                         "' (written by an older rubble): it cannot be resumed bit for bit; rerun "
                         "the scene"));
  return it->second;
}

} // namespace rubble::solve::detail
