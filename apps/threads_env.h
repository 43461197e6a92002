#pragma once
// OpenMP waiting policy for the programs (rubble, rubble_reference2d).
//
// libgomp reads OMP_WAIT_POLICY once, when it is loaded (before main). Its
// default lets a thread that waits at a barrier spin, which on this project's
// shared virtual machine made two threads 6-15 times slower than one: the
// spinning thread takes the processor from the one still working
// (docs/performance.md, "Threads"). With threads > 1 and no policy set, the
// program sets OMP_WAIT_POLICY=passive and executes itself again with the
// same arguments (once: the variable is then set). A user's own setting is
// kept. If the re-execution fails, the run goes on with the default policy.

#include <cstdlib>
#include <unistd.h>

namespace rubble::apps {

inline void prefer_passive_wait(int threads, char** argv) {
  if (threads <= 1 || std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv); // returns only on failure
}

} // namespace rubble::apps
