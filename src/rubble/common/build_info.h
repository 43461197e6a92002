#pragma once
// What built this binary: the version and the git commit of its sources,
// recorded in every run's summary.json and manifest.json so that a study
// can tell which binary wrote each run (a sweep refuses to mix them).

namespace rubble {

/// The git commit of the sources (12 hex digits, with "-dirty" when the
/// tree had uncommitted changes to tracked files), or "unknown" when built
/// outside a git checkout. Written at build time (cmake/commit.cmake).
const char* build_commit();

} // namespace rubble
