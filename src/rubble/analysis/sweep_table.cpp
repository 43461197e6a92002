#include "rubble/analysis/sweep_rows.h"

#include "rubble/analysis/plots.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"
#include "rubble/scene/compare.h"
#include "rubble/scene/reader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <optional>
#include <sstream>

namespace rubble::analysis {
namespace detail {
namespace {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A value of scene::flatten_toml for people: floats in their shortest form.
std::string short_value(const std::string& v) {
  if (v.find_first_of(".eE") == std::string::npos || v.front() == '"' || v.front() == '[') return v;
  double d = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size()) return v;
  char buf[64];
  const auto w = std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, w.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// The keys a sweep's run sets itself: those of the base scene file and its
// --set overrides (the rest of its effective scene are defaults).
std::vector<std::string> explicit_keys(const SweepSpec& spec, const std::filesystem::path& dir) {
  std::vector<std::string> keys;
  if (!spec.scene.empty()) try {
      for (auto& [k, v] :
           scene::flatten_toml(scene::read_input_file(spec.scene, "scene"), spec.scene.string()))
        keys.push_back(k);
    } catch (const InputError&) {
    }
  for (const auto& run : spec.runs)
    if (run.name == dir.filename().string())
      for (const auto& o : run.overrides) keys.push_back(o.substr(0, o.find('=')));
  std::sort(keys.begin(), keys.end());
  return keys;
}

// Why the run directory does not hold a run of the effective scene
// `expected` (its scene.toml differs in a key other than output.dir, which
// the sweep sets, or a finished run has no scene.toml); empty when it holds
// a run of that scene or no run. A key absent from the run's scene.toml
// that the sweep leaves at its default is no difference: the run's binary
// is older than the key, and a key added to rubble defaults to the
// behaviour from before it (docs/sweeps.md).
std::string other_scene(const std::filesystem::path& dir, const std::string& expected,
                        const std::string& status, const std::vector<std::string>& explicit_set) {
  const auto file = dir / "scene.toml";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return status == "complete" || status == "stopped"
               ? cat("it holds a ", status, " run without a scene.toml to compare")
               : std::string();
  try {
    const std::string text = scene::read_input_file(file, "scene");
    const std::string sweep_source = "the sweep's scene";
    std::vector<std::string> keys =
        scene::differing_keys(text, file.string(), expected, sweep_source);
    std::erase(keys, std::string("output.dir"));
    const auto there = scene::flatten_toml(text, file.string());
    const auto here = scene::flatten_toml(expected, sweep_source);
    // The value of `key` in a flattened (sorted) scene; null if absent.
    auto find = [](const std::vector<std::pair<std::string, std::string>>& flat,
                   const std::string& key) -> const std::string* {
      const auto it = std::lower_bound(flat.begin(), flat.end(), key,
                                       [](const std::pair<std::string, std::string>& kv,
                                          const std::string& k) { return kv.first < k; });
      return it != flat.end() && it->first == key ? &it->second : nullptr;
    };
    std::erase_if(keys, [&](const std::string& k) {
      return !find(there, k) && find(here, k) &&
             !std::binary_search(explicit_set.begin(), explicit_set.end(), k);
    });
    if (keys.empty()) return {};
    auto value = [&](const std::vector<std::pair<std::string, std::string>>& flat,
                     const std::string& key) {
      const std::string* v = find(flat, key);
      return v ? short_value(*v) : std::string("(absent)");
    };
    std::string out =
        cat(file.string(), " differs in ", keys.size(), keys.size() == 1 ? " key: " : " keys: ");
    const std::size_t shown = std::min<std::size_t>(3, keys.size());
    for (std::size_t k = 0; k < shown; ++k)
      out += cat(k ? "; " : "", keys[k], " = ", value(there, keys[k]), " there, ",
                 value(here, keys[k]), " in the sweep");
    if (keys.size() > shown) out += "; ...";
    return out;
  } catch (const InputError& e) {
    return cat(file.string(), " cannot be compared: ", e.what());
  }
}

// A swept value as a CSV cell: a TOML string without its quotes; a value
// with commas (an array) quoted, so that it stays one cell.
std::string plain(const std::string& v) {
  std::string s = v;
  s.erase(std::remove(s.begin(), s.end(), '"'), s.end());
  return s.find(',') == std::string::npos ? s : "\"" + s + "\"";
}

// A table row's first cells: the run's name, swept values and status.
Row row_start(const SweepSpec& spec, const std::vector<std::string>& scenes, std::size_t i,
              std::ostringstream& out) {
  const SweepRun& run = spec.runs[i];
  const Row st = row_state(spec, spec.dir / run.name, scenes[i]);
  out << run.name;
  for (const auto& v : run.values) out << "," << plain(v);
  out << "," << st.status;
  return st;
}

// A run's error as one quoted CSV cell.
std::string quoted_error(std::string err) {
  std::replace(err.begin(), err.end(), '"', '\'');
  std::replace(err.begin(), err.end(), '\n', ' ');
  return "\"" + err + "\"";
}

// Writes DIR/sweep.csv.
std::filesystem::path write_out(const SweepSpec& spec, const std::ostringstream& out,
                                std::ostream& log) {
  const auto table = spec.dir / "sweep.csv";
  io::write_file_atomic(table, out.str());
  log << "wrote " << table.string() << "\n";
  return table;
}

// The table of a 3D sweep: each run's analysis.json (analysis/punch3d.h).
std::filesystem::path write_table3d(const SweepSpec& spec, const std::vector<std::string>& scenes,
                                    std::ostringstream& out, std::ostream& log) {
  static const char* const keys[] = {"peak_force [N]",        "peak_y [m]",
                                     "level_force [N]",       "rubble_peak_force [N]",
                                     "wall_initial [N]",      "wall_rise_at_peak [-]",
                                     "wall_rise_max [-]",     "displaced_volume_end [m^3]",
                                     "cone_angle_mean [deg]", "porosity_initial [-]",
                                     "tau_surface [Pa]",      "tau_eq_2_1 [Pa]",
                                     "buoyant_fraction [-]"};
  out << "run";
  for (const auto& c : spec.columns) out << "," << c;
  out << ",status";
  for (const char* k : keys) out << "," << k;
  out << ",wall_time [s],rubble_commit,error\n";
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const auto dir = spec.dir / spec.runs[i].name;
    const Row st = row_start(spec, scenes, i, out);
    std::optional<io::Json> a;
    if (st.numbers) try {
        a = io::read_json(dir / "analysis.json");
      } catch (const InputError&) {
      }
    const auto file = (dir / "analysis.json").string();
    for (const char* k : keys)
      out << "," << fmt_g(a ? io::number_member(*a, k, file).value_or(NAN) : NAN, 8);
    out << "," << fmt_g(st.wall, 8) << "," << st.commit;
    out << "," << quoted_error(st.error) << "\n";
  }
  const auto table = write_out(spec, out, log);
  return table;
}

} // namespace

RunState read_state(const std::filesystem::path& dir) {
  RunState st{"missing", "", NAN, ""};
  std::error_code ec;
  if (!std::filesystem::exists(dir / "summary.json", ec)) return st;
  try {
    const io::Json j = io::read_json(dir / "summary.json");
    const auto file = (dir / "summary.json").string();
    if (const auto* s = io::string_member(j, "status")) st.status = *s;
    if (const auto* e = io::string_member(j, "error")) st.error = *e;
    st.wall = io::number_member(j, "wall_time [s]", file).value_or(NAN);
    const auto* c = io::string_member(j, "rubble_commit");
    st.commit = c ? *c : "(not recorded)";
  } catch (const InputError& e) {
    st.status = "failed";
    st.error = e.what();
  }
  return st;
}

Row row_state(const SweepSpec& spec, const std::filesystem::path& dir,
              const std::string& expected) {
  const RunState st = read_state(dir);
  if (std::string why = other_scene(dir, expected, st.status, explicit_keys(spec, dir));
      !why.empty())
    return {"other_scene", std::move(why), NAN, false, st.commit};
  std::error_code ec;
  const bool analysed = std::filesystem::exists(dir / "analysis.json", ec);
  if (st.status == "complete" && spec.analyze && !analysed) {
    std::string err = read_text(dir / analysis_error_file);
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    if (err.empty())
      return {"unanalysed", "not analysed yet: the next sweep analyses the run", st.wall, false,
              st.commit};
    return {"analysis_failed", cat("analysis: ", err), st.wall, false, st.commit};
  }
  return {st.status, st.error, st.wall, st.status == "complete" && analysed, st.commit};
}

std::filesystem::path write_table(const SweepSpec& spec, const std::vector<std::string>& scenes,
                                  std::ostream& log) {
  io::ensure_directory(spec.dir);
  std::ostringstream out;
  out << "# rubble sweep '" << spec.name << "' from " << spec.source << "; scene "
      << (spec.scene.empty() ? std::string("<default scene>") : spec.scene.string()) << "\n";
  // A sweep of 3D punch-throughs has the 3D analysis's columns.
  bool three = false;
  for (const auto& text : scenes)
    if (!text.empty()) {
      const toml::table t = scene::parse_toml(text, spec.source);
      three = t["scene"]["dimension"].value_or<std::int64_t>(2) == 3;
      break;
    }
  if (three) return write_table3d(spec, scenes, out, log);
  out << "run";
  for (const auto& c : spec.columns) out << "," << c;
  out << ",status,peak_force [N/m],peak_y [m],max_force [N/m],residual_force [N/m],drop [-],"
         "tau_alpha0 [Pa],tau_displaced [Pa],tau_motion [Pa],failed_tensile [-],"
         "failed_shear [-],tau_bonded [Pa],bonded_plug_area [m^2/m],bonded_plug_load [N/m],"
         "bonded_plug_attached [-],bonded_at_start [-],bonded_plug_detach_y [m],first_failure_y "
         "[m],"
         "spikes [-],spike_max_force [N/m],"
         "wall_time [s],rubble_commit,error\n";
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const auto dir = spec.dir / spec.runs[i].name;
    const Row st = row_start(spec, scenes, i, out);
    double pf = NAN, py = NAN, mf = NAN, res = NAN, drop = NAN, ta = NAN, td = NAN, tm = NAN,
           ft = NAN, fsh = NAN, tb = NAN, ba = NAN, bl = NAN, batt = NAN, bst = NAN, bdy = NAN,
           ffy = NAN, spk = NAN, spm = NAN;
    if (st.numbers) {
      try {
        const io::Json a = io::read_json(dir / "analysis.json");
        // Absent or null (not finite when written): NaN, an empty cell.
        const auto file = (dir / "analysis.json").string();
        auto num = [&](const char* k) { return io::number_member(a, k, file).value_or(NAN); };
        pf = num("peak_force [N/m]");
        py = num("peak_y [m]");
        mf = num("max_force [N/m]");
        res = num("residual_force [N/m]");
        drop = num("drop [-]");
        ft = num("failed_tensile [-]");
        fsh = num("failed_shear [-]");
        // The bonded plug (2D runs with bonds; absent: NaN).
        if (num("bonded_plug_y [m]") >= 0) {
          ba = num("bonded_plug_area [m^2/m]");
          bl = num("bonded_plug_load [N/m]");
          if (const auto* at = io::member(a, "bonded_plug_attached"); at && at->is_boolean())
            batt = at->get<bool>() ? 1 : 0;
          if (const auto* at = io::member(a, "bonded_attached_at_start"); at && at->is_boolean())
            bst = at->get<bool>() ? 1 : 0;
          bdy = num("bonded_plug_detach_y [m]");
        }
        ffy = num("first_failure_y [m]");
        spk = num("spikes [-]");
        spm = num("spike_max_force [N/m]");
        if (const auto* e = io::member(a, "eq_2_1"); e && e->is_array())
          for (const auto& est : *e) {
            const auto* m = io::string_member(est, "method");
            const auto tau = io::number_member(est, "tau [Pa]", file, "eq_2_1");
            if (!m || !tau) continue;
            if (m->starts_with("plug")) ta = *tau;
            if (m->starts_with("displaced")) td = *tau;
            if (m->starts_with("recorded")) tm = *tau;
            if (m->starts_with("bonded")) tb = *tau;
          }
      } catch (const InputError&) {
      }
    }
    for (double v : {pf, py, mf, res,  drop, ta,  td,  tm,  ft,  fsh,
                     tb, ba, bl, batt, bst,  bdy, ffy, spk, spm, st.wall})
      out << "," << fmt_g(v, 8);
    out << "," << st.commit << "," << quoted_error(st.error) << "\n";
  }
  const auto table = write_out(spec, out, log);
  log << run_plot_script("plot_sweep.py", {table.string()});
  return table;
}

} // namespace detail

std::filesystem::path write_sweep_table(const SweepSpec& spec, std::ostream& log) {
  return detail::write_table(spec, sweep_scenes(spec), log);
}

} // namespace rubble::analysis
