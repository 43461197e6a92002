// Golden results: the histories, VTK frames and checkpoint datasets of a
// set of small runs, and the states of reference problems (a) and (b),
// hashed, against tests/data/golden.json. A restructure
// of the core must change no result: every part must match to the last bit
// (FNV-1a hashes of the exact bytes and doubles), on one and two threads.
// A deliberate change of results regenerates the file:
//   RUBBLE_UPDATE_GOLDEN=1 build/release/tests/rubble_scene_tests --gtest_filter='Golden*'
// and its commit says what changed and why.
#include "../../apps/reference2d.h"
#include "rubble/continuum/run.h"
#include "rubble/io/checkpoint.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace rubble;
namespace fs = std::filesystem;

namespace {

const fs::path source(RUBBLE_SOURCE_DIR);
const fs::path golden_file = source / "tests/data/golden.json";
const fs::path root =
    fs::temp_directory_path() / ("rubble_test_golden_" + std::to_string(::getpid()));

struct Hash {
  std::uint64_t h = 14695981039346656037ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  void add(const std::string& s) { add(s.data(), s.size() + 1); }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
  }
};

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The parts of a run directory's results, hashed.
std::map<std::string, std::string> fingerprint(const fs::path& dir) {
  std::map<std::string, std::string> out;
  const auto h = io::read_history_h5(dir / "history.h5");
  Hash hist;
  for (const auto& c : h.columns) hist.add(c);
  hist.add(h.values.data(), h.values.size() * sizeof(double));
  out["history"] = hist.hex();
  out["rows"] = std::to_string(h.num_rows());
  // The frames in the index's order (the .vtu bytes are deterministic:
  // raw appended data, zlib level 1).
  for (const char* series : {"rubble.pvd", "bonds.pvd"}) {
    if (!fs::exists(dir / series)) continue;
    const std::string text = bytes_of(dir / series);
    Hash frames;
    int n = 0;
    for (auto at = text.find("file=\""); at != std::string::npos;
         at = text.find("file=\"", at + 1)) {
      const auto name = text.substr(at + 6, text.find('"', at + 6) - at - 6);
      frames.add(bytes_of(dir / name));
      ++n;
    }
    out[std::string(series) + " frames"] = frames.hex();
    out[std::string(series) + " count"] = std::to_string(n);
  }
  // The checkpoint's datasets, but for what names the run (its id, its
  // scene with the run's own output directory).
  if (fs::exists(dir / "checkpoint.h5")) {
    const auto c = io::read_checkpoint(dir / "checkpoint.h5");
    Hash cp;
    for (const auto& [name, v] : c.reals) {
      cp.add(name);
      cp.add(v.data(), v.size() * sizeof(double));
    }
    for (const auto& [name, v] : c.integers) {
      cp.add(name);
      cp.add(v.data(), v.size() * sizeof(std::int64_t));
    }
    for (const auto& [name, v] : c.strings)
      if (name != "run_id" && name != "scene" && name != "scene_hash") {
        cp.add(name);
        cp.add(v);
      }
    out["checkpoint"] = cp.hex();
  }
  return out;
}

fs::path discrete(const std::string& name, scene::Scene s, int threads) {
  const auto dir = root / name;
  s.output.dir = dir;
  solve::RunOptions o;
  o.quiet = true;
  o.threads = threads;
  std::ostringstream log;
  solve::run_scene(s, o, log);
  return dir;
}

// The cases: the punch-through demo (bonds, buoyancy, friction, settling,
// the indentor), the dropping stack, the floating block, the rubble push
// with sleeping blocks, the continuum Prandtl footing and the sliding block
// on the incline, and the 3D DEM's settling basin and covered punch.
std::map<std::string, fs::path> run_cases() {
  std::map<std::string, fs::path> dirs;
  const std::vector<std::string> demo = {
      "settle.max_duration=0.2", "boundaries.indentor.velocity=[0.0, -2.0]",
      "indentor.ramp=0.01",      "indentor.stroke=0.04",
      "output.interval=0.005",   "output.checkpoint_interval=0.01"};
  dirs["demo, 1 thread"] = discrete("demo1", scene::default_scene(demo), 1);
  dirs["demo, 2 threads"] = discrete("demo2", scene::default_scene(demo), 2);
  dirs["stack"] = discrete("stack", scene::load_scene(source / "tests/data/stack_demo.toml"), 1);
  dirs["floating, 2 threads"] = discrete(
      "floating", scene::load_scene(source / "scenes/floating.toml", {"time.duration=0.2"}), 2);
  dirs["rubble push, sleeping"] = discrete(
      "push",
      scene::load_scene(source / "scenes/rubble_push.toml",
                        {"indentor.stroke=0.03", "settle.max_duration=0.25", "sleep.enabled=true"}),
      1);
  auto c =
      continuum::load_scene(source / "scenes/continuum/prandtl_phi0.toml",
                            {"continuum.steps=10", "boundaries.footing.displacement=[0.0,-0.05]"});
  c.output_dir = root / "prandtl";
  std::ostringstream log;
  continuum::run(c, true, log);
  dirs["continuum prandtl"] = c.output_dir;
  dirs["stack, rigid blocks"] = discrete(
      "stack_rigid",
      scene::load_scene(source / "tests/data/stack_demo.toml", {"materials.ice.rigid=true"}), 1);
  dirs["rubble push, rigid blocks, sleeping"] =
      discrete("push_rigid",
               scene::load_scene(source / "scenes/rubble_push.toml",
                                 {"indentor.stroke=0.03", "settle.max_duration=0.25",
                                  "sleep.enabled=true", "materials.ice.rigid=true"}),
               1);
  dirs["floating, rigid, 1 thread"] =
      discrete("floating_rigid",
               scene::load_scene(source / "scenes/floating.toml",
                                 {"time.duration=0.2", "time.dt=5e-4", "materials.ice.rigid=true"}),
               1);
  dirs["incline slide"] = discrete(
      "incline", scene::load_scene(source / "scenes/incline_slide.toml", {"time.duration=0.1"}), 1);
  // 3D DEM: blocks rained into a dry basin (contact, friction, mass
  // damping, settling), on 1 and 2 threads; the platen pushed into rubble
  // under covers (buoyancy, drag, plates, the indentor's measurements).
  const std::vector<std::string> settle3d = {"settle.max_duration=0.3", "settle.min_duration=0.3",
                                             "time.duration=0.1"};
  dirs["3D settle, 1 thread"] =
      discrete("settle3d1", scene::load_scene(source / "scenes/settle3d.toml", settle3d), 1);
  dirs["3D settle, 2 threads"] =
      discrete("settle3d2", scene::load_scene(source / "scenes/settle3d.toml", settle3d), 2);
  dirs["3D punch"] =
      discrete("punch3d",
               scene::load_scene(source / "scenes/punch3d.toml",
                                 {"settle.max_duration=0.3", "settle.min_duration=0.3",
                                  "indentor.stroke=0.01", "indentor.ramp=0.05"}),
               1);
  return dirs;
}

// The reference problems of docs/developer/benchmarks.md stepped as the benchmarks
// step them: (a) the free deforming block, (b) the pile of rigid-contact
// blocks; the state and energies after the steps, hashed.
std::map<std::string, std::string> reference_case(bool pile, int threads) {
  const reference::PileOptions o;
  const auto mesh =
      pile ? reference::pile_mesh(o) : reference::block_mesh(reference::block_grid(2000));
  solve::Model2D model(mesh, pile ? reference::pile_setup(o) : reference::block_setup());
  model.set_parallel_thresholds(0, 0, 0); // every pass threaded, however small
  model.set_threads(threads);
  if (pile)
    reference::set_pile_velocities(model, o);
  else
    reference::set_block_velocity(model);
  const auto lim = model.step_limits();
  const double dt = pile ? reference::pile_step_fraction * lim.element : 0.9 * lim.limit();
  for (int k = 0; k < 600; ++k) {
    if (k == 599) model.request_energy();
    model.step(dt);
  }
  Hash state, energy;
  state.add(model.x().data(), model.x().size() * sizeof(double));
  state.add(model.v().data(), model.v().size() * sizeof(double));
  const auto& e = model.energies();
  for (double v : {e.kinetic, e.strain, e.contact, e.work_in, e.dissipated, e.residual})
    energy.add(&v, sizeof v);
  return {{"state", state.hex()}, {"energies", energy.hex()}};
}

// The bonded pile of apps/reference2d.h (6 x 6 blocks, weak bonds: points
// soften), stepped as its benchmark steps it; the state, the
// energies and the bond counts after 400 steps, hashed.
std::map<std::string, std::string> bonded_pile_case(int threads) {
  const auto mesh = reference::bonded_pile_mesh(6);
  solve::Model2D model(mesh, reference::bonded_pile_setup(mesh, true));
  model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(threads);
  reference::set_bonded_pile_velocities(model, mesh);
  const double dt = 0.2 * model.step_limits().limit();
  for (int k = 0; k < 400; ++k) {
    if (k == 399) model.request_energy();
    model.step(dt);
  }
  Hash state, energy;
  state.add(model.x().data(), model.x().size() * sizeof(double));
  state.add(model.v().data(), model.v().size() * sizeof(double));
  const auto& e = model.energies();
  for (double v :
       {e.kinetic, e.strain, e.contact, e.bond, e.bond_dissipated, e.dissipated, e.residual})
    energy.add(&v, sizeof v);
  const auto c = model.bond_counts();
  return {{"state", state.hex()},
          {"energies", energy.hex()},
          {"bonds", std::to_string(c.intact) + " intact, " + std::to_string(c.softening) +
                        " softening, " + std::to_string(c.broken) + " broken"}};
}

// A sweep through the `rubble` binary: the shortened demo at two friction
// values, analysed; each run's history and the table's result columns.
std::map<std::string, std::string> sweep_case() {
  const auto dir = root / "sweep";
  fs::create_directories(dir);
  std::ofstream(dir / "demo.toml") << scene::default_scene_text();
  std::ofstream(dir / "sweep.toml") << R"([sweep]
name = "golden"
scene = "demo.toml"
dir = ")" + (dir / "runs").string() + R"("
jobs = 2
[sweep.set]
"settle.max_duration" = 0.2
"boundaries.indentor.velocity" = [0.0, -2.0]
"indentor.ramp" = 0.01
"indentor.stroke" = 0.02
"output.vtk" = false
[sweep.grid]
"contact.friction" = [0.1, 0.3]
)";
  const std::string cmd = std::string(RUBBLE_BINARY) + " sweep " + (dir / "sweep.toml").string() +
                          " > " + (dir / "log.txt").string() + " 2>&1";
  std::map<std::string, std::string> out;
  out["exit"] = std::to_string(std::system(cmd.c_str()));
  for (const char* run : {"r001", "r002"}) {
    const auto f = fingerprint(dir / "runs" / run);
    out[std::string(run) + " history"] = f.at("history");
  }
  // The table without its wall-time, path and binary (rubble_commit)
  // columns.
  std::ifstream in(dir / "runs/sweep.csv");
  std::string line, header;
  Hash table;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (keep.empty()) {
      for (const auto& c : cells)
        keep.push_back(c.find("wall") == std::string::npos && c.find("dir") == std::string::npos &&
                       c.find("run_id") == std::string::npos &&
                       c.find("rubble_commit") == std::string::npos);
    }
    for (std::size_t i = 0; i < cells.size() && i < keep.size(); ++i)
      if (keep[i]) table.add(cells[i]);
  }
  out["table"] = table.hex();
  return out;
}

} // namespace

TEST(Golden, ResultsAreBitIdenticalToTheGoldenFile) {
  fs::remove_all(root);
  std::map<std::string, std::map<std::string, std::string>> now;
  for (const auto& [name, dir] : run_cases()) now[name] = fingerprint(dir);
  fs::remove_all(root);
  now["reference (a), 1 thread"] = reference_case(false, 1);
  now["reference (a), 2 threads"] = reference_case(false, 2);
  now["reference (b), 1 thread"] = reference_case(true, 1);
  now["reference (b), 2 threads"] = reference_case(true, 2);
  now["bonded pile, 1 thread"] = bonded_pile_case(1);
  now["bonded pile, 2 threads"] = bonded_pile_case(2);
  now["sweep"] = sweep_case();
  fs::remove_all(root);

  if (const char* u = std::getenv("RUBBLE_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    io::Json j = io::Json::object();
    for (const auto& [name, parts] : now) {
      io::Json p = io::Json::object();
      for (const auto& [k, v] : parts) p[k] = v;
      j[name] = p;
    }
    io::write_json(golden_file, j);
    GTEST_SKIP() << "wrote " << golden_file;
  }
  ASSERT_TRUE(fs::exists(golden_file)) << golden_file << " is missing";
  const io::Json golden = io::read_json(golden_file);
  for (const auto& [name, parts] : now) {
    const io::Json* g = io::member(golden, name);
    ASSERT_NE(g, nullptr) << "no golden entry for '" << name << "'";
    for (const auto& [k, v] : parts) {
      const std::string* gv = io::string_member(*g, k);
      ASSERT_NE(gv, nullptr) << name << ": no golden '" << k << "'";
      EXPECT_EQ(*gv, v) << name << ": " << k << " differs from " << golden_file;
    }
  }
  // The same on one and two threads.
  EXPECT_EQ(now["demo, 1 thread"], now["demo, 2 threads"]);
  EXPECT_EQ(now["reference (a), 1 thread"], now["reference (a), 2 threads"]);
  EXPECT_EQ(now["reference (b), 1 thread"], now["reference (b), 2 threads"]);
  EXPECT_EQ(now["bonded pile, 1 thread"], now["bonded pile, 2 threads"]);
  EXPECT_EQ(now["sweep"]["exit"], "0");
}
