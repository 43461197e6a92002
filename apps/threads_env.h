#pragma once
// OpenMP waiting policy for the programs (rubble, rubble_reference2d).
//
// A step of a few hundred microseconds passes through several parallel
// regions and barriers. How a thread waits at them decides whether two
// threads pay (docs/performance.md, "Threads", "The waiting policy"):
//   - spinning: a waiting thread polls for a while (GOMP_SPINCOUNT
//     iterations) before it sleeps. When every thread has a free core, a
//     barrier then costs well under a microsecond; but when another
//     program shares a core, the spinning thread takes that core's time
//     from the thread still working, and two threads ran 2-20 times slower
//     than one on this project's shared virtual machine;
//   - passive: a waiting thread sleeps at once (a futex). Safe on a busy
//     machine, but every wake-up costs about 30 us on that machine, which
//     is most of the gain on problem (b).
// libgomp reads the policy once, when it is loaded (before main), so the
// program sets the variables and executes itself again with the same
// arguments (once: the variables are then set). `--wait auto` (the
// default) spins when the cores the threads need were idle over a short
// sample at start (/proc/stat) and the process may run on as many
// processors as threads (its affinity mask), else waits passively; `--wait spin` and
// `--wait passive` force one. A user's own OMP_WAIT_POLICY or
// GOMP_SPINCOUNT is kept as it is. If the re-execution fails, the run goes
// on with libgomp's default policy.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sched.h>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rubble::apps {

/// Spin iterations before a waiting thread sleeps, when spinning: as fast
/// as 10^5 with both cores free, and the least harm when a core turns out
/// busy (docs/performance.md, "The waiting policy").
inline constexpr const char* spin_count = "10000";

/// Idle processors over `seconds`, from /proc/stat (idle + iowait over all
/// time, steal counted as busy), and the number of processors; a negative
/// idle count when /proc/stat cannot be read.
struct IdleSample {
  double idle = -1;
  int cpus = 0;
};
inline IdleSample sample_idle(double seconds = 0.2) {
  auto read = [](double& idle, double& total, int& cpus) {
    std::ifstream in("/proc/stat");
    std::string line;
    if (!std::getline(in, line) || line.rfind("cpu ", 0) != 0) return false;
    std::istringstream s(line.substr(4));
    double v[10] = {0};
    int k = 0;
    while (k < 10 && s >> v[k]) ++k;
    if (k < 5) return false;
    idle = v[3] + v[4];
    total = 0;
    for (int i = 0; i < std::min(k, 8); ++i) total += v[i]; // guest time is inside user
    cpus = 0;
    while (std::getline(in, line) && line.rfind("cpu", 0) == 0) ++cpus;
    return true;
  };
  IdleSample r;
  double i0 = 0, t0 = 0, i1 = 0, t1 = 0;
  int c = 0;
  if (!read(i0, t0, c)) return r;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  if (!read(i1, t1, c) || t1 <= t0 || c < 1) return r;
  r.cpus = c;
  r.idle = c * (i1 - i0) / (t1 - t0);
  return r;
}

/// How the threads wait, chosen before anything runs (see the top of this
/// file). `wait` is "auto", "spin" or "passive"; the program re-executes
/// itself once. The choice and its reason are left in RUBBLE_OMP_WAIT for
/// wait_policy_note().
inline void choose_wait_policy(int threads, const std::string& wait, char** argv) {
  if (threads <= 1 || std::getenv("RUBBLE_OMP_WAIT") != nullptr) return;
  std::string note;
  bool spin = false;
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) {
    const char* p = std::getenv("OMP_WAIT_POLICY");
    const char* c = std::getenv("GOMP_SPINCOUNT");
    note = std::string("as set in the environment (OMP_WAIT_POLICY=") + (p ? p : "") +
           ", GOMP_SPINCOUNT=" + (c ? c : "") + ")";
    setenv("RUBBLE_OMP_WAIT", note.c_str(), 1);
    return; // nothing to change: libgomp already read them
  }
  if (wait == "spin") {
    spin = true;
    note = "spin (--wait spin)";
  } else if (wait == "passive") {
    note = "passive (--wait passive)";
  } else {
    const IdleSample s = sample_idle();
    char buf[160];
    cpu_set_t mask;
    CPU_ZERO(&mask);
    const int allowed = sched_getaffinity(0, sizeof mask, &mask) == 0 ? CPU_COUNT(&mask) : 0;
    if (allowed > 0 && allowed < threads) {
      // (taskset: the threads would share processors, where spinning
      // takes the time of the thread still working)
      std::snprintf(buf, sizeof buf, "passive (--wait auto: %d processor%s allowed for %d threads)",
                    allowed, allowed == 1 ? "" : "s", threads);
      note = buf;
    } else if (s.idle < 0) {
      note = "passive (--wait auto: /proc/stat unreadable)";
    } else {
      // Every thread needs a core of its own (this program is not running yet).
      spin = s.idle >= threads - 0.25;
      std::snprintf(buf, sizeof buf, "%s (--wait auto: %.1f of %d processors idle at start)",
                    spin ? "spin" : "passive", s.idle, s.cpus);
      note = buf;
    }
  }
  if (spin) {
    setenv("OMP_WAIT_POLICY", "active", 1);
    setenv("GOMP_SPINCOUNT", spin_count, 1);
    note += std::string(", GOMP_SPINCOUNT=") + spin_count;
  } else {
    setenv("OMP_WAIT_POLICY", "passive", 1);
  }
  setenv("RUBBLE_OMP_WAIT", note.c_str(), 1);
  execv("/proc/self/exe", argv); // returns only on failure
  // libgomp read the variables before they were set: say what it runs with.
  setenv("RUBBLE_OMP_WAIT", "libgomp's default (re-execution to set the policy failed)", 1);
}

/// How the threads wait and why, for people ("" on one thread).
inline std::string wait_policy_note(int threads) {
  if (threads <= 1) return {};
  const char* n = std::getenv("RUBBLE_OMP_WAIT");
  return n ? n : "libgomp's default";
}

/// The processors a team of `threads` OpenMP threads may run on: the union
/// of the threads' affinity masks (0 when they cannot be read). Fewer than
/// `threads` when OMP_PROC_BIND, OMP_PLACES or taskset put two threads on
/// one processor (on this project's virtual machine OMP_PROC_BIND=true bound
/// both threads to CPU 0: docs/performance.md, "Thread binding").
inline int team_cpus([[maybe_unused]] int threads) {
  cpu_set_t all;
  CPU_ZERO(&all);
  bool ok = true;
#ifdef _OPENMP
#pragma omp parallel num_threads(threads)
#endif
  {
    cpu_set_t mine;
    CPU_ZERO(&mine);
    const bool read = sched_getaffinity(0, sizeof mine, &mine) == 0;
#ifdef _OPENMP
#pragma omp critical(rubble_team_cpus)
#endif
    {
      ok = ok && read;
      CPU_OR(&all, &all, &mine);
    }
  }
  return ok ? CPU_COUNT(&all) : 0;
}

/// A warning when the threads must share processors ("" when each may have
/// its own, on one thread, or when the masks cannot be read).
inline std::string affinity_note(int threads) {
  if (threads <= 1) return {};
  const int cpus = team_cpus(threads);
  if (cpus <= 0 || cpus >= threads) return {};
  return "the " + std::to_string(threads) + " threads may run on " + std::to_string(cpus) +
         (cpus == 1 ? " processor" : " processors") +
         " only (OMP_PROC_BIND, OMP_PLACES or taskset): they share them, and the run is slower "
         "than on fewer threads; unset OMP_PROC_BIND and OMP_PLACES, or allow more processors";
}

} // namespace rubble::apps
