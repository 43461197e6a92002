#include "rubble/analysis/sweep.h"
#include "rubble/analysis/sweep_rows.h"

#include "rubble/analysis/plots.h"
#include "rubble/analysis/punch.h"
#include "rubble/analysis/punch3d.h"
#include "rubble/common/build_info.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/continuum/run.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"
#include "rubble/io/run_dir.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/compare.h"
#include "rubble/scene/reader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace rubble::analysis {

using detail::analysis_error_file;
using detail::read_state;
using detail::Row;
using detail::row_state;
using detail::RunState;
using detail::write_table;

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

// The swept values of a run for messages: " (key = value, ...)".
std::string describe_values(const SweepRun& run) {
  std::string out;
  for (std::size_t k = 0; k < run.keys.size(); ++k)
    if (!run.values[k].empty())
      out += cat(out.empty() ? " (" : ", ", run.keys[k], " = ", run.values[k]);
  return out.empty() ? out : out + ")";
}

// The last non-empty line of a file.
std::string last_line(const std::filesystem::path& file) {
  std::string last;
  if (std::FILE* f = std::fopen(file.c_str(), "r")) {
    char buf[1024];
    while (std::fgets(buf, sizeof buf, f))
      if (buf[0] != '\n') last = buf;
    std::fclose(f);
  }
  while (!last.empty() && (last.back() == '\n' || last.back() == '\r')) last.pop_back();
  return last;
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

std::vector<std::string> sweep_scenes(const SweepSpec& spec) {
  std::string text;
  bool is_continuum = false;
  const std::string source = spec.scene.string();
  if (!spec.scene.empty()) {
    text = scene::read_input_file(spec.scene, "scene");
    is_continuum = continuum::is_continuum_scene(text, source);
  }
  std::vector<std::string> out;
  out.reserve(spec.runs.size());
  std::string first;
  std::size_t bad = 0;
  for (const auto& run : spec.runs) {
    try {
      if (spec.scene.empty())
        out.push_back(scene::default_scene(run.overrides).resolved_toml);
      else if (is_continuum)
        out.push_back(continuum::parse_scene(text, source, spec.scene.parent_path(), run.overrides)
                          .resolved_toml);
      else
        out.push_back(scene::parse_scene(text, source, spec.scene.parent_path(), run.overrides)
                          .resolved_toml);
    } catch (const InputError& e) {
      if (bad++ == 0) first = cat(run.name, describe_values(run), ": ", e.what());
      out.emplace_back();
    }
  }
  if (bad > 0)
    throw InputError(
        cat(spec.source, ": run ", first,
            bad > 1 ? cat(" (", bad, " of the ", spec.runs.size(), " runs are not valid scenes)")
                    : std::string()));
  return out;
}

int sweep_exit_code(const SweepResult& r) {
  if (r.signal > 0) return 128 + r.signal;
  if (r.failed > 0) return exit_runs_failed;
  return r.stopped > 0 ? 4 : exit_success;
}

namespace {

extern "C" void on_child_signal(int) {}

// While a sweep runs: SIGCHLD, and SIGINT and SIGTERM unless ignored, are
// blocked and taken with take(), so that neither a child's end nor a stop
// request is missed between two checks. The destructor takes what is still
// pending and restores the mask and SIGCHLD's handler.
class SweepSignals {
public:
  SweepSignals() {
    sigemptyset(&_set);
    sigaddset(&_set, SIGCHLD);
    for (int s : {SIGINT, SIGTERM}) {
      struct sigaction now {};
      if (::sigaction(s, nullptr, &now) == 0 && now.sa_handler != SIG_IGN) sigaddset(&_set, s);
    }
    // A handler, not SIG_DFL: a signal whose default is to be discarded
    // need not stay pending while blocked.
    struct sigaction chld {};
    chld.sa_handler = on_child_signal;
    sigemptyset(&chld.sa_mask);
    ::sigaction(SIGCHLD, &chld, &_old_chld);
    ::sigprocmask(SIG_BLOCK, &_set, &_old_mask);
  }
  SweepSignals(const SweepSignals&) = delete;
  SweepSignals& operator=(const SweepSignals&) = delete;
  ~SweepSignals() {
    while (take(0) > 0) {
    }
    ::sigprocmask(SIG_SETMASK, &_old_mask, nullptr);
    ::sigaction(SIGCHLD, &_old_chld, nullptr);
  }

  /// The next pending signal of the set, waiting at most `seconds`; 0: none.
  int take(int seconds) {
    const timespec timeout{seconds, 0};
    siginfo_t info;
    const int sig = ::sigtimedwait(&_set, &info, &timeout);
    return sig > 0 ? sig : 0;
  }

  /// The mask to restore in a child before it executes the run.
  const sigset_t& old_mask() const { return _old_mask; }

private:
  sigset_t _set, _old_mask;
  struct sigaction _old_chld {};
};

// The modification time of a run's summary.json (the minimum when there is
// none): a run wrote a summary when it changed.
std::filesystem::file_time_type summary_stamp(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto t = std::filesystem::last_write_time(dir / "summary.json", ec);
  return ec ? std::filesystem::file_time_type::min() : t;
}

// Analyses a complete run (analysis.json); a failure's message goes to
// analysis_error.txt and is returned (empty: analysed).
std::string analyse(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::remove(dir / analysis_error_file, ec);
  std::filesystem::remove(dir / "analysis.json", ec);
  try {
    std::ostringstream discard;
    analyze_runs({dir.string()}, "", "", false, discard); // 2D or 3D, as the run says
    return {};
  } catch (const std::exception& e) {
    const std::string message = e.what();
    io::write_file_atomic(dir / analysis_error_file, message + "\n");
    return message;
  }
}

// The exit codes of `rubble run` stopped before its end, resumable: 130
// after SIGINT, 143 after SIGTERM, 4 at its wall-time limit.
bool stopped_code(int code) {
  return code == 128 + SIGINT || code == 128 + SIGTERM || code == 4;
}

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

} // namespace

SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& exe, std::ostream& log) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  // Every run's scene is checked before anything runs.
  std::vector<std::string> scenes;
  try {
    scenes = sweep_scenes(spec);
  } catch (const InputError& e) {
    throw InputError(cat(e.what(), "; no run was started"));
  }
  io::ensure_directory(spec.dir);
  const std::int32_t jobs =
      spec.jobs > 0 ? spec.jobs
                    : std::max<std::int32_t>(
                          1, static_cast<std::int32_t>(std::thread::hardware_concurrency()));

  // What each run directory needs.
  enum class Action { skip, analyse, run, resume, overwrite };
  std::vector<Action> action(spec.runs.size(), Action::run);
  std::vector<std::size_t> conflicts, todo, to_analyse, other_binary;
  std::string first_conflict;
  std::int32_t resumed = 0, overwritten = 0;
  SweepResult result;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const auto dir = spec.dir / spec.runs[i].name;
    const Row row = row_state(spec, dir, scenes[i]);
    std::error_code ec;
    if (io::run_directory_in_use(dir)) {
      // A run in it now (another sweep, or a run by hand): left alone.
      action[i] = Action::skip;
      log << spec.runs[i].name << ": " << dir.string()
          << " is in use by a running run; left alone (the table shows it as it is)\n";
    } else if (row.status == "other_scene") {
      action[i] = Action::overwrite;
      if (!spec.overwrite && conflicts.empty()) first_conflict = row.error;
      if (!spec.overwrite) conflicts.push_back(i);
      ++overwritten;
    } else if (row.status == "complete") {
      action[i] = Action::skip;
    } else if (row.status == "unanalysed" || row.status == "analysis_failed") {
      action[i] = Action::analyse;
    } else if ((row.status == "stopped" || row.status == "running") &&
               std::filesystem::exists(dir / "checkpoint.h5", ec)) {
      // Stopped, or killed (its summary still says running): it continues
      // from its last checkpoint.
      action[i] = Action::resume;
      ++resumed;
    }
    // A run another binary wrote (kept or continued) and runs this one
    // would write cannot share a table.
    if (!row.commit.empty() && row.commit != build_commit() && action[i] != Action::overwrite)
      other_binary.push_back(i);
    if (action[i] == Action::skip)
      ++result.skipped;
    else if (action[i] == Action::analyse)
      to_analyse.push_back(i);
    else
      todo.push_back(i);
  }
  if (!conflicts.empty()) {
    const SweepRun& run = spec.runs[conflicts[0]];
    std::string more;
    if (conflicts.size() > 1) {
      more = cat("; so do ", conflicts.size() - 1, " more run directories (");
      for (std::size_t k = 1; k < std::min<std::size_t>(conflicts.size(), 6); ++k)
        more += cat(k > 1 ? ", " : "", spec.runs[conflicts[k]].name);
      more += conflicts.size() > 6 ? ", ...)" : ")";
    }
    throw InputError(cat(spec.source, ": run ", run.name, describe_values(run), ": ",
                         (spec.dir / run.name).string(), " holds a run of another scene (",
                         first_conflict, ")", more,
                         ". No run was started: give the sweep another sweep.name or sweep.dir, "
                         "or run it again with `rubble sweep --overwrite` to replace such runs"));
  }
  if (!other_binary.empty() && !todo.empty()) {
    const SweepRun& run = spec.runs[other_binary[0]];
    throw InputError(
        cat(spec.source, ": run ", run.name, describe_values(run), " in ", spec.dir.string(),
            " was written by rubble commit ",
            row_state(spec, spec.dir / run.name, scenes[other_binary[0]]).commit,
            other_binary.size() > 1
                ? cat(" (", other_binary.size(), " runs were written by other binaries)")
                : std::string(),
            ", this binary is commit ", build_commit(),
            ": a sweep does not mix binaries. No run was started: run the sweep with the binary "
            "that wrote its runs, or give it another sweep.dir"));
  }
  log << "sweep " << spec.name << ": " << spec.runs.size() << " runs, " << result.skipped
      << " already finished, ";
  if (!to_analyse.empty()) log << to_analyse.size() << " to analyse again, ";
  log << todo.size() << " to run";
  if (resumed > 0 || overwritten > 0) {
    log << " (";
    if (resumed > 0) log << resumed << " resumed from a checkpoint";
    if (resumed > 0 && overwritten > 0) log << ", ";
    if (overwritten > 0) log << overwritten << " over a run of another scene";
    log << ")";
  }
  log << ", " << jobs << " at a time\n" << std::flush;

  SweepSignals signals;
  auto stop = [&](int sig, const std::map<pid_t, std::size_t>& running) {
    if (sig != SIGINT && sig != SIGTERM) return;
    if (result.signal == 0) result.signal = sig;
    // A run treats a repeated stop request as one: on a terminal the runs
    // have the signal already, under a batch system only the sweep has it.
    for (const auto& [pid, i] : running) ::kill(pid, sig);
    log << "sweep: " << signal_name(sig) << ": stopping " << running.size()
        << " running runs, starting no more\n"
        << std::flush;
  };

  // Complete runs whose analysis failed or never ran are only analysed.
  for (const std::size_t i : to_analyse) {
    const SweepRun& run = spec.runs[i];
    const std::string err = analyse(spec.dir / run.name);
    if (err.empty()) {
      ++result.complete;
      log << run.name << ": analysed (the run finished before)\n";
    } else {
      ++result.failed;
      log << run.name << ": analysis failed: " << err << "\n";
    }
  }

  std::map<pid_t, std::size_t> running;
  std::vector<std::filesystem::file_time_type> stamp(spec.runs.size());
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
    std::error_code ec;
    if (action[i] == Action::resume) {
      // A stopped run continues from its checkpoint.
      args.push_back("--resume");
      args.push_back((dir / "checkpoint.h5").string());
    } else {
      // The analysis of an earlier run is not this run's.
      std::filesystem::remove(dir / "analysis.json", ec);
      std::filesystem::remove(dir / analysis_error_file, ec);
    }
    if (action[i] == Action::overwrite) {
      args.push_back("--overwrite");
      log << run.name << ": runs over the run of another scene in " << dir.string() << "\n";
    } else if (action[i] == Action::run) {
      // A failed or unfinished run of this scene is run again from the
      // start: its outputs are replaced (the run refuses a directory that
      // holds a run otherwise).
      args.push_back("--overwrite");
    }
    stamp[i] = summary_stamp(dir);
    // The log continues over a resumption and a rerun of a failed run, and
    // starts afresh over a run of another scene.
    const auto logfile = dir / "log.txt";
    const int mode = action[i] == Action::overwrite ? O_TRUNC : O_APPEND;
    const int fd = ::open(logfile.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | mode, 0644);
    if (fd < 0) throw io::file_error("write", logfile, std::strerror(errno));
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fd);
      throw RunError(cat("sweep: cannot start a process for ", run.name));
    }
    if (pid == 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::sigprocmask(SIG_SETMASK, &signals.old_mask(), nullptr);
      ::execv(argv[0], argv.data());
      const char msg[] = "rubble sweep: cannot execute the rubble binary\n";
      [[maybe_unused]] const auto n = ::write(2, msg, sizeof msg - 1);
      ::_exit(127);
    }
    ::close(fd);
    running[pid] = i;
  };
  auto finish = [&](std::size_t i, int status) {
    const SweepRun& run = spec.runs[i];
    const auto dir = spec.dir / run.name;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    // Only a summary the run wrote now tells how it ended.
    const bool wrote = summary_stamp(dir) != stamp[i];
    const RunState st = wrote ? read_state(dir) : RunState{"missing", "", NAN, ""};
    const char* outcome = "done";
    auto record = [&](const char* status_text) {
      // The run left no summary (bad input refused before the run, killed):
      // one with the exit code and the log's last line. A summary the run
      // wrote is kept.
      if (wrote) return;
      io::write_json(
          dir / "summary.json",
          io::Json::object({{"status", status_text},
                            {"exit_code", code},
                            {"rubble_commit", build_commit()},
                            {"error", cat("exit code ", code, ": ", last_line(dir / "log.txt"))}}));
    };
    if (code == 0 && st.status == "complete") {
      const std::string err = spec.analyze ? analyse(dir) : std::string();
      if (err.empty()) {
        ++result.complete;
      } else {
        ++result.failed;
        outcome = "ANALYSIS FAILED";
        log << run.name << ": analysis failed: " << err << "\n";
      }
    } else if (st.status == "stopped" || (stopped_code(code) && st.status != "failed")) {
      ++result.stopped;
      outcome = "stopped";
      record("stopped");
      log << run.name << ": stopped (exit code " << code << "); the next sweep "
          << (std::filesystem::exists(dir / "checkpoint.h5") ? "resumes it from its checkpoint"
                                                             : "runs it again")
          << "\n";
    } else {
      ++result.failed;
      outcome = "FAILED";
      record("failed");
      log << run.name << ": failed (exit code " << code << "), see " << (dir / "log.txt").string()
          << "\n";
    }
    ++done;
    const double elapsed = std::chrono::duration<double>(clock::now() - t0).count();
    const double left =
        static_cast<double>(todo.size() - done) * elapsed / static_cast<double>(done);
    log << "[" << done << "/" << todo.size() << "] " << run.name << " " << outcome << "  ("
        << result.complete << " complete, " << result.stopped << " stopped, " << result.failed
        << " failed, " << running.size() << " running)  elapsed " << hms(elapsed) << ", left ~"
        << (result.signal ? std::string("?") : hms(left)) << "\n"
        << std::flush;
  };
  auto reap = [&] {
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      const std::size_t i = it->second;
      running.erase(it);
      finish(i, status);
    }
  };
  try {
    while (true) {
      for (int sig = signals.take(0); sig > 0; sig = signals.take(0)) stop(sig, running);
      while (result.signal == 0 && next < todo.size() &&
             static_cast<std::int32_t>(running.size()) < jobs)
        start(todo[next++]);
      if (running.empty()) break;
      stop(signals.take(1), running);
      reap();
    }
  } catch (...) {
    // Leave no run behind: stop the running ones and wait for them.
    for (const auto& [pid, i] : running) ::kill(pid, SIGTERM);
    for (const auto& [pid, i] : running) {
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
    throw;
  }
  if (result.signal != 0 && next < todo.size())
    log << "sweep: " << todo.size() - next << " runs not started; the next sweep runs them\n";
  result.table = write_table(spec, scenes, log);
  return result;
}

} // namespace rubble::analysis
