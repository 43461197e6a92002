// Scene files: typed values, defaults, and every kind of bad input named by
// file, line, column and key; --set overrides.
#include "rubble/common/error.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/build.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

using namespace rubble;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

const std::string good = R"([scene]
name = "t"
seed = 7

[mesh]
file = "builtin:bond_pair.geo"

[materials.ice]
density = 920.0
young = 5000000000
poisson = 0.3

[time]
duration = 0.5
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    scene::parse_scene(text, "s.toml", source_dir, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

} // namespace

TEST(Scene, ValuesAndDefaults) {
  const auto s = scene::parse_scene(good, "s.toml", source_dir);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.dimension, 2);
  EXPECT_TRUE(s.mesh.builtin);
  ASSERT_EQ(s.materials.count("ice"), 1u);
  // An integer is accepted where a number is expected.
  EXPECT_EQ(s.materials.at("ice").young, 5e9);
  EXPECT_EQ(s.materials.at("ice").viscosity, 0.0);
  EXPECT_EQ(s.time.duration, 0.5);
  EXPECT_EQ(s.time.safety, 0.5);
  EXPECT_DOUBLE_EQ(s.environment.gravity, 9.81);
  // The resolved scene records the defaults too.
  EXPECT_THAT(s.resolved_toml, HasSubstr("safety = 0.5"));
  EXPECT_THAT(s.resolved_toml, HasSubstr("seed = 7"));
  EXPECT_THAT(s.resolved_toml, HasSubstr("viscosity = 0.0"));
  // ... and parses again to the same values.
  const auto again = scene::parse_scene(s.resolved_toml, "resolved.toml", source_dir);
  EXPECT_EQ(again.seed, 7u);
  EXPECT_EQ(again.time.safety, s.time.safety);
}

TEST(Scene, UnknownKeyIsNamedWithLine) {
  EXPECT_THAT(error_of(replace(good, "duration = 0.5", "duration = 0.5\ndurations = 1")),
              HasSubstr("s.toml:15:1: unknown key 'time.durations' (known keys here: "
                        "allow_unstable, dt, duration, mass_scale, safety)"));
  EXPECT_THAT(error_of(good + "\n[solver]\nx = 1\n"), HasSubstr("unknown key 'solver'"));
}

TEST(Scene, WrongTypeIsNamed) {
  EXPECT_THAT(
      error_of(replace(good, "density = 920.0", "density = \"heavy\"")),
      HasSubstr(
          "s.toml:9:11: key 'materials.ice.density': expected a number [kg/m^3], got a string"));
  EXPECT_THAT(error_of(replace(good, "seed = 7", "seed = 7.5")),
              HasSubstr("key 'scene.seed': expected an integer, got a number"));
  EXPECT_THAT(error_of("time = 3\n" + replace(good, "[time]", "[timex]")),
              HasSubstr("s.toml:1:8: key 'time': expected a table, got an integer"));
}

TEST(Scene, OutOfRangeIsNamed) {
  EXPECT_THAT(error_of(replace(good, "poisson = 0.3", "poisson = 0.5")),
              HasSubstr("s.toml:11:11: key 'materials.ice.poisson' = 0.5 [-] is out of range: must "
                        "be in (-1, 0.5)"));
  EXPECT_THAT(error_of(replace(good, "young = 5000000000", "young = -1")),
              HasSubstr("key 'materials.ice.young' = -1 [Pa] is out of range: must be in (0, "
                        "1e+300]"));
  EXPECT_THAT(error_of(replace(good, "duration = 0.5", "duration = nan")),
              HasSubstr("key 'time.duration' = nan is not a finite number"));
}

TEST(Scene, MissingRequiredKeysAndFiles) {
  EXPECT_THAT(error_of(replace(good, "young = 5000000000", "")),
              HasSubstr("key 'materials.ice.young' [Pa] is required"));
  EXPECT_THAT(error_of(replace(good, "builtin:bond_pair.geo", "meshes/none.msh")),
              HasSubstr("s.toml:6:8: key 'mesh.file' = '"));
  EXPECT_THAT(error_of(replace(good, "builtin:bond_pair.geo", "meshes/none.msh")),
              HasSubstr("meshes/none.msh': no such file"));
  EXPECT_THAT(error_of(replace(good, "builtin:bond_pair.geo", "builtin:nothing.geo")),
              HasSubstr("no builtin geometry 'nothing.geo'"));
  EXPECT_THAT(error_of(replace(good, "builtin:bond_pair.geo", "CMakeLists.txt")),
              HasSubstr("expected a .msh mesh or a .geo script"));
  EXPECT_THAT(error_of("[scene\n"), HasSubstr("s.toml:1:"));
  try {
    scene::load_scene("/nonexistent/scene.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.toml: no such scene file"));
  }
}

TEST(Scene, SetOverridesAnyKey) {
  const auto s = scene::parse_scene(good, "s.toml", source_dir,
                                    {"time.dt=1e-5", "materials.ice.young=9e9", "scene.name=other",
                                     "output.vtk=false", "environment.water=true"});
  EXPECT_EQ(s.time.dt, 1e-5);
  EXPECT_EQ(s.materials.at("ice").young, 9e9);
  EXPECT_EQ(s.name, "other");
  EXPECT_FALSE(s.output.vtk);
  EXPECT_TRUE(s.environment.water);
  // A new material from the command line; a bare word is a string.
  const auto t = scene::parse_scene(good, "s.toml", source_dir,
                                    {"materials.steel.density=7850", "materials.steel.young=2e11",
                                     "scene.description=bare words"});
  EXPECT_EQ(t.materials.count("steel"), 1u);
  EXPECT_EQ(t.description, "bare words");
  // Errors in overrides name the override.
  EXPECT_THAT(error_of(good, {"time.dt=-1"}),
              HasSubstr("--set time.dt: key 'time.dt' = -1 [s] is out of range"));
  EXPECT_THAT(error_of(good, {"time.dtt=1"}), HasSubstr("--set time.dtt: unknown key 'time.dtt'"));
  EXPECT_THAT(error_of(good, {"time"}), HasSubstr("expected key=value"));
  EXPECT_THAT(error_of(good, {"time.duration.x=1"}), HasSubstr("'time.duration' is not a table"));
}

TEST(Scene, DefaultSceneBuildsItsMesh) {
  // The default scene is the demo punch-through test: it generates its keel.
  const auto s = scene::default_scene();
  EXPECT_EQ(s.name, "default");
  ASSERT_TRUE(s.ridge.has_value());
  EXPECT_EQ(s.indentor.name, "indentor");
  EXPECT_DOUBLE_EQ(s.indentor.velocity[1], -0.1);
  EXPECT_DOUBLE_EQ(s.indentor.rubble_thickness, 2.5); // from keel.depth
  EXPECT_DOUBLE_EQ(s.indentor.width, 2.0);            // from keel.indentor_width
  // stroke 0.1 m at 0.1 m/s after a 0.3 s ramp (half of it lost to the ramp)
  EXPECT_DOUBLE_EQ(s.time.duration, 0.1 / 0.1 + 0.15);
  EXPECT_THAT(s.resolved_toml, HasSubstr("[keel]"));
  const test::TempDir tmp;
  const auto dir = tmp / "keel";
  scene::GeneratedKeel keel;
  const auto m = scene::build_mesh(s, dir, &keel);
  EXPECT_GT(m.num_bodies(), 20); // blocks + three layer sections
  EXPECT_NEAR(keel.porosity, 0.38, 0.02);
  EXPECT_TRUE(std::filesystem::exists(dir / "keel.msh"));
  EXPECT_NE(m.find_boundary("indentor"), nullptr);
  EXPECT_NE(m.find_boundary("top"), nullptr);
  // A mesh material the scene does not define is refused with its name.
  const auto t = scene::parse_scene(replace(good, "[materials.ice]", "[materials.snow]"), "s.toml",
                                    source_dir);
  try {
    scene::build_mesh(t);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has blocks of material 'ice' (physical group 'block:ice') but "
                                    "the scene has no [materials.ice]"));
  }
  // The 2D scene read as a 3D one is refused by the first 2D key the 3D
  // tables do not have (a material's elastic constants).
  try {
    scene::parse_scene(good, "s.toml", source_dir, {"scene.dimension=3"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown key 'materials.ice."));
  }
}

TEST(Scene, EveryKeyIsDocumented) {
  // Every key of the resolved default scene (all keys with defaults) must be
  // described in docs/scenes.md as `section.key`.
  const std::string text = test::read_text(source_dir / "docs/scenes.md");
  ASSERT_FALSE(text.empty()) << "docs/scenes.md is missing";
  const auto s = scene::parse_scene(good, "s.toml", source_dir);
  std::istringstream resolved(s.resolved_toml);
  std::string line, section;
  int checked = 0;
  while (std::getline(resolved, line)) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(\[(.+)\])"))) {
      section =
          std::regex_replace(m[1].str(), std::regex(R"(^materials\.[^.]+)"), "materials.NAME");
    } else if (std::regex_match(line, m, std::regex(R"((\w+) = .*)"))) {
      const std::string key = "`" + section + "." + m[1].str() + "`";
      EXPECT_NE(text.find(key), std::string::npos) << key << " is not documented in docs/scenes.md";
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
  // The punch-through keys of the default scene; its ridge tables are
  // documented with the ridge generator (docs/meshing.md).
  const std::string mtext = test::read_text(source_dir / "docs/meshing.md");
  const auto d = scene::default_scene();
  std::istringstream dres(d.resolved_toml);
  while (std::getline(dres, line)) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(\[(.+)\])"))) {
      section = std::regex_replace(
          m[1].str(), std::regex(R"(^(materials|boundaries|interfaces)\.[^.]+)"), "$1.NAME");
    } else if (std::regex_match(line, m, std::regex(R"((\w+) = .*)"))) {
      const std::string key = "`" + section + "." + m[1].str() + "`";
      const bool ridge = section == "ridge" || section == "keel" || section == "blocks";
      EXPECT_NE((ridge ? mtext : text).find(key), std::string::npos)
          << key << " is not documented in docs/" << (ridge ? "meshing.md" : "scenes.md");
    }
  }
}

TEST(Scene, RidgeTablesAndIndentor) {
  const std::string text = scene::default_scene_text();
  // The ridge tables are validated with the scene, naming line and key.
  EXPECT_THAT(error_of(replace(text, "candidates = 16", "candidates = 16\nfrobs = 1")),
              HasSubstr("unknown key 'ridge.frobs'"));
  EXPECT_THAT(error_of(text, {"keel.depth=-1"}), HasSubstr("keel.depth"));
  // A scene generates its mesh or reads one, not both.
  EXPECT_THAT(error_of(text, {"mesh.file=\"x.msh\""}),
              HasSubstr("generates its mesh from its [ridge] tables; remove mesh.file"));
  EXPECT_THAT(error_of(text, {"ridge.dimension=3"}),
              HasSubstr("the [keel] table is for ridge.dimension = 2"));
  // The indentor must exist and move.
  EXPECT_THAT(error_of(text, {"indentor.name=\"nothing\""}),
              HasSubstr("no [boundaries.NAME] or [materials.NAME] of that name"));
  EXPECT_THAT(error_of(text, {"indentor.name=\"top\""}), HasSubstr("the indentor must move"));
  EXPECT_THAT(error_of(text, {"time.duration=1.0"}),
              HasSubstr("give the test's length as indentor.stroke or time.duration, not both"));
  EXPECT_THAT(error_of(text, {"indentor.stroke=0.0001"}),
              HasSubstr("shorter than the acceleration ramp's travel"));
  EXPECT_THAT(error_of(text, {"indentor.snapshots=[0.1, -1.0]"}),
              HasSubstr("key 'indentor.snapshots': value -1 [m] is out of range"));
  EXPECT_THAT(error_of(good, {"indentor.stroke=0.1"}), HasSubstr("set indentor.name first"));
  // Velocity thresholds default to 0.2, 0.5 and 0.9 of the indentor speed.
  const auto s = scene::parse_scene(text, "s.toml", source_dir);
  ASSERT_EQ(s.indentor.thresholds.size(), 3u);
  EXPECT_DOUBLE_EQ(s.indentor.thresholds[1], 0.05);
}

TEST(Scene, SnapshotCadenceByIndentorDisplacement) {
  const std::string indentor = good + R"(
[materials.indentor]
motion = "velocity"
velocity = [0.0, -0.02]
)";
  const auto s =
      scene::parse_scene(indentor, "s.toml", source_dir,
                         {"output.displacement_interval=0.001", "output.displacement_of=indentor"});
  // 1 mm of travel at 20 mm/s: a snapshot every 0.05 s (exact in binary? 0.001/0.02).
  EXPECT_DOUBLE_EQ(s.output.interval, 0.05);
  EXPECT_THAT(
      error_of(indentor, {"output.displacement_interval=0.001", "output.displacement_of=ice"}),
      HasSubstr("key 'output.displacement_of': must name a material with motion = \"velocity\""));
  EXPECT_THAT(error_of(indentor, {"output.displacement_interval=0.001",
                                  "output.displacement_of=indentor", "output.interval=0.1"}),
              HasSubstr("set output.interval or output.displacement_interval, not both"));
  EXPECT_THAT(error_of(replace(indentor, "velocity = [0.0, -0.02]", "velocity = [1, 2, 3]")),
              HasSubstr("key 'materials.indentor.velocity': expected an array of 2 numbers [m/s]"));
  EXPECT_THAT(error_of(replace(indentor, "motion = \"velocity\"", "motion = \"sideways\"")),
              HasSubstr("must be \"free\", \"fixed\" or \"velocity\", not \"sideways\""));
}

TEST(Scene, SleepTable) {
  // Off by default; the keys read with their units, and bad values named.
  const auto off = scene::parse_scene(good, "s.toml", source_dir);
  EXPECT_FALSE(off.sleep.enabled);
  EXPECT_EQ(off.sleep.speed, 1e-3);
  EXPECT_EQ(off.sleep.interval, 16);
  const auto on = scene::parse_scene(
      good + "\n[sleep]\nenabled = true\nspeed = 2e-3\ntime = 0.25\ndistance = 1.5\ninterval = 8\n",
      "s.toml", source_dir);
  EXPECT_TRUE(on.sleep.enabled);
  EXPECT_EQ(on.sleep.speed, 2e-3);
  EXPECT_EQ(on.sleep.time, 0.25);
  EXPECT_EQ(on.sleep.distance, 1.5);
  EXPECT_EQ(on.sleep.interval, 8);
  EXPECT_THAT(error_of(good + "\n[sleep]\nspeed = 0\n"),
              HasSubstr("key 'sleep.speed' = 0 [m/s] is out of range: must be in (0, 1e+300]"));
  EXPECT_THAT(error_of(good + "\n[sleep]\ninterval = 0\n"), HasSubstr("key 'sleep.interval'"));
  EXPECT_THAT(error_of(good + "\n[sleep]\nenable = true\n"),
              HasSubstr("unknown key 'sleep.enable'"));
}

TEST(Scene, ContactPairLawsTakeTheirDefaultsFromContactAndAreChecked) {
  const std::string two = good + R"(
[materials.floor]
motion = "fixed"

[contact]
friction = 0.4
damping = 10.0

[contact.pairs.ice_floor]
materials = ["ice", "floor"]
friction = 0.1
)";
  const auto s = scene::parse_scene(two, "s.toml", source_dir);
  ASSERT_EQ(s.contact.pairs.size(), 1u);
  const auto& p = s.contact.pairs[0];
  EXPECT_EQ(p.name, "ice_floor");
  EXPECT_EQ(p.materials[0], "ice");
  EXPECT_EQ(p.materials[1], "floor");
  EXPECT_EQ(p.friction, 0.1);
  EXPECT_EQ(p.damping, 10.0); // contact.damping
  EXPECT_EQ(p.penalty, 0.0);  // contact.penalty: the default penalty
  // The effective scene records all three values of the pair.
  const auto again = scene::parse_scene(s.resolved_toml, "resolved.toml", source_dir);
  ASSERT_EQ(again.contact.pairs.size(), 1u);
  EXPECT_EQ(again.contact.pairs[0].damping, 10.0);
  EXPECT_THAT(s.resolved_toml, HasSubstr("[contact.pairs.ice_floor]"));
  // A material the scene does not have, the same pair twice (in either
  // order), a misspelt key and a wrong type are refused, naming the key.
  EXPECT_THAT(error_of(replace(two, "[\"ice\", \"floor\"]", "[\"ice\", \"flor\"]")),
              HasSubstr("key 'contact.pairs.ice_floor.materials': the scene has no material "
                        "'flor'"));
  EXPECT_THAT(error_of(two + "[contact.pairs.again]\nmaterials = [\"floor\", \"ice\"]\n"),
              HasSubstr("already sets the law of"));
  EXPECT_THAT(error_of(two + "fricton = 0.2\n"),
              HasSubstr("unknown key 'contact.pairs.ice_floor.fricton'"));
  EXPECT_THAT(error_of(replace(two, "[\"ice\", \"floor\"]", "[\"ice\", 3]")),
              HasSubstr("expected an array of 2 strings"));
  EXPECT_THAT(error_of(replace(two, "friction = 0.1", "friction = -0.1")),
              HasSubstr("contact.pairs.ice_floor.friction"));
}

// scene.base: the base file's tables with this file's keys over them
// (tables merged key by key, values replaced), the base's scene.name not
// inherited, bases of bases, --set applied to this file's keys (scene.base
// among them) before the merge; a missing base, a base that is not a
// string and a cycle are refused naming the key.
TEST(Scene, ABaseSceneUnderItsKeys) {
  const test::TempDir tmp;
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(tmp / name) << text;
    return tmp / name;
  };
  write("base.toml", replace(good, "duration = 0.5", "duration = 0.5\ndt = 1e-5"));
  write("mid.toml", "[scene]\nbase = \"base.toml\"\n\n[materials.ice]\ndensity = 900.0\n");
  const auto top = write("top.toml", "[scene]\nbase = \"mid.toml\"\n\n[time]\nduration = 0.25\n");
  const scene::Scene s = scene::load_scene(top);
  EXPECT_EQ(s.name, "top"); // not the base's "t"
  EXPECT_EQ(s.seed, 7u);
  EXPECT_DOUBLE_EQ(s.time.duration, 0.25);
  EXPECT_DOUBLE_EQ(s.time.dt, 1e-5);
  EXPECT_DOUBLE_EQ(s.materials.at("ice").density, 900.0);
  EXPECT_DOUBLE_EQ(s.materials.at("ice").young, 5e9);
  EXPECT_THAT(s.resolved_toml, ::testing::Not(HasSubstr("base")));
  // --set scene.base picks another base.
  const auto other = scene::load_scene(top, {"scene.base=\"base.toml\""});
  EXPECT_DOUBLE_EQ(other.materials.at("ice").density, 920.0);
  EXPECT_DOUBLE_EQ(other.time.duration, 0.25);
  auto refusal = [&](const std::filesystem::path& f) {
    try {
      scene::load_scene(f);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(refusal(write("none.toml", "[scene]\nbase = \"absent.toml\"\n")),
              HasSubstr("absent.toml"));
  EXPECT_THAT(refusal(write("num.toml", "[scene]\nbase = 3\n")), HasSubstr("'scene.base'"));
  write("a.toml", "[scene]\nbase = \"b.toml\"\n");
  EXPECT_THAT(refusal(write("b.toml", "[scene]\nbase = \"a.toml\"\n")),
              HasSubstr("more than 8 bases"));
}
