#include "rubble/analysis/sweep.h"

#include "rubble/analysis/plots.h"
#include "rubble/analysis/punch.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"
#include "rubble/scene/reader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <map>
#include <ostream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace rubble::analysis {
namespace {

// A TOML value as the text `--set key=value` reads back to the same value
// and type (a float keeps a '.' or an exponent).
std::string toml_text(const toml::node& n, const std::string& where) {
  if (auto i = n.value_exact<std::int64_t>()) return std::to_string(*i);
  if (auto d = n.value_exact<double>()) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, *d); // shortest round trip
    std::string s(buf, r.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  if (auto s = n.value_exact<std::string>()) {
    std::string out = "\"";
    for (char c : *s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t k = 0; k < a->size(); ++k)
      out += (k ? ", " : "") + toml_text(*a->get(k), where);
    return out + "]";
  }
  throw InputError(cat(where, ": sweep values must be numbers, strings, booleans or arrays"));
}

// A short form of a value for run names and tables.
std::string plain(const std::string& v) {
  std::string s = v;
  s.erase(std::remove(s.begin(), s.end(), '"'), s.end());
  return s;
}

struct RunState {
  std::string status; // "complete", "failed", "stopped", "missing"
  std::string error;
  double wall = NAN;
};

RunState read_state(const std::filesystem::path& dir) {
  RunState st{"missing", "", NAN};
  std::error_code ec;
  if (!std::filesystem::exists(dir / "summary.json", ec)) return st;
  try {
    const io::Json j = io::read_json(dir / "summary.json");
    if (const auto* s = j.find("status"); s && s->string()) st.status = *s->string();
    if (const auto* e = j.find("error"); e && e->string()) st.error = *e->string();
    if (const auto* w = j.find("wall_time [s]"); w && w->number()) st.wall = *w->number();
  } catch (const InputError& e) {
    st.status = "failed";
    st.error = e.what();
  }
  return st;
}

bool finished(const SweepSpec& spec, const std::filesystem::path& dir) {
  std::error_code ec;
  return read_state(dir).status == "complete" &&
         (!spec.analyze || std::filesystem::exists(dir / "analysis.json", ec));
}

} // namespace

SweepSpec load_sweep(const std::filesystem::path& file, const std::vector<std::string>& sets) {
  const std::string source = file.string();
  toml::table root = scene::parse_toml(scene::read_input_file(file, "sweep"), source);
  toml::table resolved;
  scene::Reader top(root, resolved, "", source);
  scene::Reader r = top.table("sweep");
  SweepSpec s;
  s.source = source;
  s.name = r.file_name("name", file.stem().string());
  const std::string scene = r.string("scene", std::string());
  if (!scene.empty()) {
    std::filesystem::path p(scene);
    s.scene = p.is_absolute() ? p : file.parent_path() / p;
    if (const auto problem = io::input_file_problem(s.scene, "scene"); !problem.empty())
      throw InputError(cat(r.where("scene"), " = '", s.scene.string(), "': ", problem));
  }
  s.dir = r.string("dir", cat("runs/", s.name));
  s.jobs = static_cast<std::int32_t>(r.integer("jobs", 0, 0, 1024));
  s.repetitions = static_cast<std::int32_t>(r.integer("repetitions", 1, 1, 100000));
  s.analyze = r.boolean("analyze", true);
  {
    scene::Reader f = r.table("set");
    for (const auto& key : f.keys())
      s.fixed.push_back(cat(key, "=", toml_text(*f.raw(key), f.where(key))));
    f.finish();
  }
  for (const auto& o : sets) s.fixed.push_back(o);

  std::vector<std::vector<std::pair<std::string, std::string>>> points; // key, value
  const bool has_grid = r.has("grid"), has_list = r.has("runs");
  if (has_grid && has_list)
    throw InputError(cat(r.where("runs"), ": give [sweep.grid] or [[sweep.runs]], not both"));
  if (has_grid) {
    scene::Reader g = r.table("grid");
    points.push_back({});
    for (const auto& key : g.keys()) {
      const toml::node* n = g.raw(key);
      const toml::array* a = n->as_array();
      if (!a || a->empty())
        throw InputError(cat(g.where(key), ": a grid key takes a non-empty array of values"));
      s.columns.push_back(key);
      std::vector<std::vector<std::pair<std::string, std::string>>> next;
      for (const auto& p : points)
        for (const auto& v : *a) {
          auto q = p;
          q.emplace_back(key, toml_text(v, g.where(key)));
          next.push_back(std::move(q));
        }
      points = std::move(next);
    }
    g.finish();
  } else if (has_list) {
    const toml::node* n = r.raw("runs");
    const toml::array* a = n->as_array();
    if (!a || a->empty() || !a->is_array_of_tables())
      throw InputError(cat(r.where("runs"), ": [[sweep.runs]] must be a list of tables"));
    for (const auto& e : *a) {
      std::vector<std::pair<std::string, std::string>> p;
      for (const auto& [k, v] : *e.as_table()) {
        const std::string key(k.str());
        if (std::find(s.columns.begin(), s.columns.end(), key) == s.columns.end())
          s.columns.push_back(key);
        p.emplace_back(key, toml_text(v, r.where("runs")));
      }
      points.push_back(std::move(p));
    }
  } else {
    throw InputError(cat(source, ": [sweep] has neither a [sweep.grid] nor [[sweep.runs]]"));
  }
  r.finish();
  top.finish();

  const bool reps = s.repetitions > 1;
  if (reps) s.columns.push_back("scene.seed");
  std::int32_t k = 0;
  const std::size_t digits = std::to_string(points.size() * s.repetitions).size();
  for (const auto& p : points)
    for (std::int32_t rep = 1; rep <= s.repetitions; ++rep) {
      SweepRun run;
      const std::string id = std::to_string(++k);
      run.name = "r" + std::string(std::max<std::size_t>(3, digits) - id.size(), '0') + id;
      run.overrides = s.fixed;
      for (const auto& key : s.columns) {
        auto it = std::find_if(p.begin(), p.end(), [&](const auto& kv) { return kv.first == key; });
        std::string value;
        if (key == "scene.seed" && reps)
          value = std::to_string(rep);
        else if (it != p.end())
          value = it->second;
        run.keys.push_back(key);
        run.values.push_back(value);
        if (!value.empty()) run.overrides.push_back(cat(key, "=", value));
      }
      s.runs.push_back(std::move(run));
    }
  return s;
}

std::filesystem::path write_sweep_table(const SweepSpec& spec, std::ostream& log) {
  io::ensure_directory(spec.dir);
  std::ostringstream out;
  out << "# rubble sweep '" << spec.name << "' from " << spec.source << "; scene "
      << (spec.scene.empty() ? std::string("<default scene>") : spec.scene.string()) << "\n";
  out << "run";
  for (const auto& c : spec.columns) out << "," << c;
  out << ",status,peak_force [N/m],peak_y [m],max_force [N/m],residual_force [N/m],drop [-],"
         "tau_alpha0 [Pa],tau_displaced [Pa],tau_motion [Pa],failed_tensile [-],"
         "failed_shear [-],wall_time [s],error\n";
  for (const auto& run : spec.runs) {
    const auto dir = spec.dir / run.name;
    const RunState st = read_state(dir);
    out << run.name;
    for (const auto& v : run.values) out << "," << plain(v);
    out << "," << st.status;
    double pf = NAN, py = NAN, mf = NAN, res = NAN, drop = NAN, ta = NAN, td = NAN, tm = NAN,
           ft = NAN, fsh = NAN;
    std::error_code ec;
    if (std::filesystem::exists(dir / "analysis.json", ec)) {
      try {
        const io::Json a = io::read_json(dir / "analysis.json");
        auto num = [&](const char* k) {
          const auto* v = a.find(k);
          return v && v->number() ? *v->number() : NAN;
        };
        pf = num("peak_force [N/m]");
        py = num("peak_y [m]");
        mf = num("max_force [N/m]");
        res = num("residual_force [N/m]");
        drop = num("drop [-]");
        ft = num("failed_tensile [-]");
        fsh = num("failed_shear [-]");
        if (const auto* e = a.find("eq_2_1"); e && e->array_items())
          for (const auto& est : *e->array_items()) {
            const auto* m = est.find("method");
            const auto* tau = est.find("tau [Pa]");
            if (!m || !m->string() || !tau || !tau->number()) continue;
            if (m->string()->rfind("plug", 0) == 0) ta = *tau->number();
            if (m->string()->rfind("displaced", 0) == 0) td = *tau->number();
            if (m->string()->rfind("recorded", 0) == 0) tm = *tau->number();
          }
      } catch (const InputError&) {
      }
    }
    for (double v : {pf, py, mf, res, drop, ta, td, tm, ft, fsh, st.wall})
      out << "," << fmt_g(v, 8);
    std::string err = st.error;
    std::replace(err.begin(), err.end(), '"', '\'');
    std::replace(err.begin(), err.end(), '\n', ' ');
    out << ",\"" << err << "\"\n";
  }
  const auto table = spec.dir / "sweep.csv";
  io::write_file_atomic(table, out.str());
  log << "wrote " << table.string() << "\n";
  log << run_plot_script("plot_sweep.py", {table.string()});
  return table;
}

SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& exe, std::ostream& log) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  io::ensure_directory(spec.dir);
  const std::int32_t jobs =
      spec.jobs > 0 ? spec.jobs
                    : std::max<std::int32_t>(
                          1, static_cast<std::int32_t>(std::thread::hardware_concurrency()));
  SweepResult result;
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    if (finished(spec, spec.dir / spec.runs[i].name))
      ++result.skipped;
    else
      todo.push_back(i);
  }
  log << "sweep " << spec.name << ": " << spec.runs.size() << " runs, " << result.skipped
      << " already finished, " << todo.size() << " to run, " << jobs << " at a time\n"
      << std::flush;

  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  auto start = [&](std::size_t i) {
    const SweepRun& run = spec.runs[i];
    const auto dir = spec.dir / run.name;
    io::ensure_directory(dir);
    std::vector<std::string> args = {exe.string(), "run"};
    if (!spec.scene.empty()) args.push_back(spec.scene.string());
    for (const auto& o : run.overrides) {
      args.push_back("--set");
      args.push_back(o);
    }
    args.push_back("--out");
    args.push_back(dir.string());
    args.push_back("-q");
    // A run stopped on request continues from its checkpoint.
    std::error_code ec;
    if (read_state(dir).status == "stopped" && std::filesystem::exists(dir / "checkpoint.h5", ec)) {
      args.push_back("--resume");
      args.push_back((dir / "checkpoint.h5").string());
    }
    const std::string logfile = (dir / "log.txt").string();
    const pid_t pid = ::fork();
    if (pid < 0) throw RunError(cat("sweep: cannot start a process for ", run.name));
    if (pid == 0) {
      const int fd = ::open(logfile.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::fprintf(stderr, "cannot run %s\n", argv[0]);
      ::_exit(127);
    }
    running[pid] = i;
  };
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<std::int32_t>(running.size()) < jobs)
      start(todo[next++]);
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    const SweepRun& run = spec.runs[i];
    const auto dir = spec.dir / run.name;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    RunState st = read_state(dir);
    if (code == 0 && st.status == "complete") {
      if (spec.analyze) {
        try {
          std::ostringstream discard;
          analyze_run(dir, false, discard);
        } catch (const InputError& e) {
          st.status = "failed";
          log << run.name << ": analysis failed: " << e.what() << "\n";
        }
      }
      if (st.status == "complete")
        ++result.complete;
      else
        ++result.failed;
    } else {
      ++result.failed;
      if (st.status == "missing" || st.status == "complete") {
        // No summary of the failure (e.g. bad input refused before the run):
        // record the exit code and the log's last line.
        std::string last;
        if (std::FILE* f = std::fopen((dir / "log.txt").c_str(), "r")) {
          char buf[1024];
          while (std::fgets(buf, sizeof buf, f))
            if (buf[0] != '\n') last = buf;
          std::fclose(f);
        }
        while (!last.empty() && (last.back() == '\n' || last.back() == '\r')) last.pop_back();
        io::write_json(dir / "summary.json",
                       io::Json::object({{"status", "failed"},
                                         {"exit_code", code},
                                         {"error", cat("exit code ", code, ": ", last)}}));
      }
      log << run.name << ": failed (exit code " << code << "), see " << (dir / "log.txt").string()
          << "\n";
    }
    ++done;
    const double elapsed = std::chrono::duration<double>(clock::now() - t0).count();
    const double left =
        static_cast<double>(todo.size() - done) * elapsed / static_cast<double>(done);
    log << "[" << done << "/" << todo.size() << "] " << run.name << " "
        << (code == 0 ? "done" : "FAILED") << "  (" << result.complete << " complete, "
        << result.failed << " failed, " << running.size() << " running)  elapsed " << hms(elapsed)
        << ", left ~" << hms(left) << "\n"
        << std::flush;
  }
  result.table = write_sweep_table(spec, log);
  return result;
}

} // namespace rubble::analysis
