#include "rubble/solve/run_checkpoint.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <limits>

namespace rubble::solve::detail {
namespace {

// The energy ledger's members by dataset name.
constexpr std::pair<const char*, double Energies::*> energy_fields[] = {
    {"kinetic", &Energies::kinetic},
    {"strain", &Energies::strain},
    {"contact", &Energies::contact},
    {"gravity", &Energies::gravity},
    {"buoyancy", &Energies::buoyancy},
    {"work_in", &Energies::work_in},
    {"dissipated", &Energies::dissipated},
    {"bond", &Energies::bond},
    {"bond_dissipated", &Energies::bond_dissipated},
    {"residual", &Energies::residual}};

void put_energies(io::Checkpoint& c, const std::string& prefix, const Energies& e) {
  for (const auto& [name, m] : energy_fields) c.reals[prefix + name] = {e.*m};
}

// Reads the datasets of a checkpoint (io::CheckpointReader) and the
// energy ledger's.
struct Reader : io::CheckpointReader {
  Energies energies(const std::string& prefix) const {
    Energies e;
    for (const auto& [name, m] : energy_fields) e.*m = real(prefix + name);
    return e;
  }
};

void check_format(const io::Checkpoint& c, const std::filesystem::path& file) {
  if (c.format == checkpoint_format) return;
  throw InputError(cat(file.string(), ": checkpoint format ",
                       c.format == 0 ? std::string("without a version (older rubble)")
                                     : std::to_string(c.format),
                       "; this rubble reads format ", checkpoint_format,
                       ": rerun the scene, or resume it with the rubble that wrote it"));
}

} // namespace

io::Checkpoint to_checkpoint(const Model2D::Snapshot& s, const std::string& phase) {
  io::Checkpoint c;
  c.format = checkpoint_format;
  c.reals["x"] = s.x;
  c.reals["v"] = s.v;
  // Rigid blocks: 6 values per block in the snapshot.
  auto& centre = c.reals["rigid_centre"];
  auto& angle = c.reals["rigid_angle"];
  auto& velocity = c.reals["rigid_velocity"];
  auto& spin = c.reals["rigid_spin"];
  for (std::size_t r = 0; 6 * r < s.rigid.size(); ++r) {
    const double* q = &s.rigid[6 * r];
    centre.insert(centre.end(), {q[0], q[1]});
    angle.push_back(q[2]);
    velocity.insert(velocity.end(), {q[3], q[4]});
    spin.push_back(q[5]);
  }
  c.reals["time"] = {s.time};
  put_energies(c, "energy_", s.energy);
  c.reals["energy0"] = {s.energy0};
  c.integers["steps"] = {s.steps};
  c.integers["energy0_set"] = {s.energy0_set ? 1 : 0};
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
  if (!h.locked.empty()) c.reals["bond_locked"] = h.locked;
  c.integers["friction_pairs"] =
      std::vector<std::int64_t>(s.friction_pairs.begin(), s.friction_pairs.end());
  c.reals["friction_force"] = s.friction_force;
  c.reals["friction_last_dt"] = {s.last_dt};
  c.reals["body_points"] = s.body_points;
  if (!s.asleep.empty()) {
    c.integers["sleep_asleep"] = std::vector<std::int64_t>(s.asleep.begin(), s.asleep.end());
    c.reals["sleep_rest"] = s.rest;
    c.reals["sleep_check_time"] = {s.sleep_check_time};
    c.reals["sleep_kinetic_removed"] = {s.sleep.kinetic_removed};
    c.integers["sleep_cell_steps_skipped"] = {s.sleep.cell_steps_skipped};
    c.integers["sleep_sleeps"] = {s.sleep.sleeps};
    c.integers["sleep_wakes"] = {s.sleep.wakes};
  }
  c.strings["phase"] = phase;
  return c;
}

Model2D::Snapshot from_checkpoint(const io::Checkpoint& c, const std::filesystem::path& file) {
  check_format(c, file);
  const Reader in{c, file};
  Model2D::Snapshot s;
  s.time = in.real("time");
  s.energy = in.energies("energy_");
  s.energy0 = in.real("energy0");
  s.steps = in.integer("steps");
  s.energy0_set = in.integer("energy0_set") != 0;
  s.x = in.reals("x");
  s.v = in.reals("v");
  {
    const auto& centre = in.reals("rigid_centre");
    const auto& angle = in.reals("rigid_angle");
    const auto& velocity = in.reals("rigid_velocity");
    const auto& spin = in.reals("rigid_spin");
    const std::size_t n = angle.size();
    if (centre.size() != 2 * n || velocity.size() != 2 * n || spin.size() != n)
      throw InputError(cat(file.string(), ": the checkpoint's rigid-block datasets disagree on "
                                          "the number of blocks"));
    for (std::size_t r = 0; r < n; ++r)
      s.rigid.insert(s.rigid.end(), {centre[2 * r], centre[2 * r + 1], angle[r], velocity[2 * r],
                                     velocity[2 * r + 1], spin[r]});
  }
  bonds::BondHistory& h = s.bonds;
  const auto& st = in.integers("bond_state");
  h.state.resize(st.size());
  for (std::size_t i = 0; i < h.state.size(); ++i) {
    if (st[i] < 0 || st[i] > static_cast<std::int64_t>(bonds::BondState::broken))
      throw InputError(
          cat(file.string(), ": bond_state[", i, "] = ", st[i], " is not a bond state"));
    h.state[i] = static_cast<bonds::BondState>(st[i]);
  }
  h.f0 = in.reals("bond_f0");
  h.force0 = in.reals("bond_force0");
  h.delta_f = in.reals("bond_delta_f");
  h.delta_0 = in.reals("bond_delta_0");
  h.delta_m = in.reals("bond_delta_m");
  h.mix = in.reals("bond_mix");
  h.dissipated = in.reals("bond_dissipated");
  // Bonds frozen at rest (settle.freeze = "rest"): their locked-in forces.
  if (c.reals.count("bond_locked")) h.locked = in.reals("bond_locked");
  for (std::int64_t v : in.integers("friction_pairs")) {
    if (v < 0 || v > std::numeric_limits<std::int32_t>::max())
      throw InputError(
          cat(file.string(), ": friction_pairs holds ", v, ", not a surface triangle index"));
    s.friction_pairs.push_back(static_cast<std::int32_t>(v));
  }
  s.friction_force = in.reals("friction_force");
  s.last_dt = in.real("friction_last_dt");
  s.body_points = in.reals("body_points");
  // Sleeping (a run without it: every body awake).
  if (c.integers.count("sleep_asleep")) {
    for (std::int64_t a : in.integers("sleep_asleep")) s.asleep.push_back(a != 0 ? 1 : 0);
    s.rest = in.reals("sleep_rest");
    if (s.rest.size() != s.asleep.size())
      throw InputError(cat(file.string(), ": malformed sleeping state (", s.asleep.size(),
                           " bodies asleep or awake, ", s.rest.size(), " rest times)"));
    s.sleep_check_time = in.real("sleep_check_time");
    s.sleep.kinetic_removed = in.real("sleep_kinetic_removed");
    s.sleep.cell_steps_skipped = in.integer("sleep_cell_steps_skipped");
    s.sleep.sleeps = in.integer("sleep_sleeps");
    s.sleep.wakes = in.integer("sleep_wakes");
  }
  return s;
}

void put_state(io::Checkpoint& c, const DriverState& d) {
  auto put = [&](const char* name, double v) { c.reals[std::string("driver_") + name] = {v}; };
  auto put_int = [&](const char* name, std::int64_t v) {
    c.integers[std::string("driver_") + name] = {v};
  };
  put("phase", d.phase);
  put("t_offset", d.t_offset);
  put("tare", d.tare);
  put("next_history", d.hist.next);
  put("next_frame", d.frame.next);
  put("next_checkpoint", d.cp.next);
  put("impulse", d.impulse);
  put("impulse_time", d.impulse_time);
  put("last_raw_force", d.last_raw);
  put("max_overlap", d.max_overlap);
  put_energies(c, "driver_first_energy_", d.first);
  put_int("tared", d.tared ? 1 : 0);
  put_int("settle_done", d.settle_done ? 1 : 0);
  put("rest_since", d.rest_since);
  put("release_end", d.release_end);
  put_int("release_intact", d.release_intact);
  put_int("release_failed", d.release_failed);
  if (d.frozen_over >= 0) put_int("frozen_over", d.frozen_over); // only when frozen at rest
  put_int("next_snapshot", d.next_snap);
  put_int("have_first", d.have_first ? 1 : 0);
  put_int("rows", d.rows);
  put_int("frames", d.frames);
}

DriverState get_state(const io::Checkpoint& c, const std::filesystem::path& file) {
  check_format(c, file);
  const Reader in{c, file};
  DriverState d;
  d.phase = in.real("driver_phase");
  d.t_offset = in.real("driver_t_offset");
  d.tare = in.real("driver_tare");
  d.hist.next = in.real("driver_next_history");
  d.frame.next = in.real("driver_next_frame");
  d.cp.next = in.real("driver_next_checkpoint");
  d.impulse = in.real("driver_impulse");
  d.impulse_time = in.real("driver_impulse_time");
  d.last_raw = in.real("driver_last_raw_force");
  d.max_overlap = in.real("driver_max_overlap");
  d.first = in.energies("driver_first_energy_");
  d.tared = in.integer("driver_tared") != 0;
  d.settle_done = in.integer("driver_settle_done") != 0;
  // Written since settle.rest_time and settle.release_time: a checkpoint
  // without them was written with neither (their defaults, 0).
  if (c.reals.count("driver_rest_since")) d.rest_since = in.real("driver_rest_since");
  if (c.reals.count("driver_release_end")) d.release_end = in.real("driver_release_end");
  if (c.integers.count("driver_release_intact"))
    d.release_intact = in.integer("driver_release_intact");
  if (c.integers.count("driver_release_failed"))
    d.release_failed = in.integer("driver_release_failed");
  if (c.integers.count("driver_frozen_over")) d.frozen_over = in.integer("driver_frozen_over");
  d.next_snap = in.integer("driver_next_snapshot");
  d.have_first = in.integer("driver_have_first") != 0;
  d.rows = in.integer("driver_rows");
  d.frames = in.integer("driver_frames");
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
