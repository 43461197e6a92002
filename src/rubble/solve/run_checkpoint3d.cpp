// The checkpoint layout of a 3D run (run_parts3d.h) and its reading for
// the estimate from a checkpoint (run3d.h).
#include "rubble/solve/run3d.h"
#include "rubble/solve/run_parts3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

namespace rubble::solve {
namespace detail {

io::Checkpoint to_checkpoint3d(const dem3d::Model3D::Snapshot& s) {
  io::Checkpoint c;
  c.format = checkpoint_format3d;
  c.strings["model"] = "dem3d";
  c.reals["time"] = {s.time};
  c.integers["steps"] = {s.steps};
  c.reals["body_centre"] = s.x;
  c.reals["body_velocity"] = s.v;
  c.reals["body_quaternion"] = s.q;
  c.reals["body_momentum"] = s.p;
  c.reals["body_force"] = s.f;
  c.reals["body_torque"] = s.tau;
  c.reals["plane_point"] = s.plane_point;
  c.reals["plane_force"] = s.plane_force;
  c.reals["plane_moment"] = s.plane_moment;
  c.reals["plane_history"] = s.plane_rows;
  c.integers["friction_pairs"] =
      std::vector<std::int64_t>(s.history_pairs.begin(), s.history_pairs.end());
  c.reals["friction_history"] = s.history_values;
  c.reals["ledger"] = {s.work_in,  s.dissipated,     s.energy0,        s.power,
                       s.power_in, s.contact_energy, s.buoyancy_energy};
  c.integers["energy0_set"] = {s.energy0_set ? 1 : 0};
  return c;
}

dem3d::Model3D::Snapshot from_checkpoint3d(const io::Checkpoint& c,
                                           const std::filesystem::path& file) {
  const io::CheckpointReader in{c, file};
  dem3d::Model3D::Snapshot s;
  const auto& ledger = in.reals("ledger");
  if (ledger.size() != 7)
    throw InputError(cat(file.string(), ": the checkpoint's 'reals/ledger' holds ", ledger.size(),
                         " values, not 7"));
  s.time = in.real("time");
  s.steps = in.integer("steps");
  s.x = in.reals("body_centre");
  s.v = in.reals("body_velocity");
  s.q = in.reals("body_quaternion");
  s.p = in.reals("body_momentum");
  s.f = in.reals("body_force");
  s.tau = in.reals("body_torque");
  s.plane_point = in.reals("plane_point");
  s.plane_force = in.reals("plane_force");
  s.plane_moment = in.reals("plane_moment");
  s.plane_rows = in.reals("plane_history");
  for (const std::int64_t v : in.integers("friction_pairs"))
    s.history_pairs.push_back(static_cast<std::int32_t>(v));
  s.history_values = in.reals("friction_history");
  s.work_in = ledger[0];
  s.dissipated = ledger[1];
  s.energy0 = ledger[2];
  s.power = ledger[3];
  s.power_in = ledger[4];
  s.contact_energy = ledger[5];
  s.buoyancy_energy = ledger[6];
  s.energy0_set = in.integer("energy0_set") != 0;
  return s;
}

void check_format3d(const io::Checkpoint& c, const std::filesystem::path& file) {
  const io::CheckpointReader in{c, file};
  if (c.format != checkpoint_format3d || in.string("model") != "dem3d")
    throw InputError(cat(file.string(), ": not a checkpoint of a 3D run of this format (format ",
                         c.format, ", this build reads ", checkpoint_format3d, ")"));
}

} // namespace detail

Checkpoint3D read_checkpoint3d(const std::filesystem::path& file) {
  const io::Checkpoint cp = io::read_checkpoint(file);
  detail::check_format3d(cp, file);
  const io::CheckpointReader in{cp, file};
  Checkpoint3D c;
  c.state = detail::from_checkpoint3d(cp, file);
  const auto& r = in.reals("driver_times");
  if (r.size() != 6)
    throw InputError(cat(file.string(), ": the checkpoint's driver state is malformed"));
  c.test_start = r[3];
  c.phase = r[4];
  if (cp.reals.count("driver_step")) {
    const auto& st = in.reals("driver_step");
    if (st.empty() || !(st[0] > 0))
      throw InputError(cat(file.string(), ": the checkpoint's 'reals/driver_step' is malformed"));
    c.step = st[0];
  }
  return c;
}

} // namespace rubble::solve
