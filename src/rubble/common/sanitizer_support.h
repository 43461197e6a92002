#pragma once
// Under AddressSanitizer, OpenMPI's plugins (dlopen'ed at MPI_Init) leak
// their start-up allocations and are unloaded before LeakSanitizer runs, so
// their frames cannot be named and tests/lsan.supp cannot suppress them.
// Keeping every shared object loaded (a dlclose that does nothing) lets the
// suppressions match. Include this header in exactly one translation unit of
// an executable (its main file). It does nothing without the sanitizer.

#if defined(__SANITIZE_ADDRESS__)
extern "C" int dlclose(void*) {
  return 0;
}
#endif
