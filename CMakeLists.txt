cmake_minimum_required(VERSION 3.22)
project(rubble VERSION 0.1.0 LANGUAGES C CXX)

# rubble: sea-ice rubble with the discrete and the combined finite-discrete
# element method. Every dependency comes from Debian 12 packages
# (scripts/install-deps.sh); nothing is downloaded at build time.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RUBBLE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(RUBBLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RUBBLE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The host's vector instructions (-march=native: AVX2, FMA, ... where the
# processor has them), as GROMACS and LAMMPS select their SIMD level. Off by
# default: a binary built with it runs only on processors like the build
# host. With it, -ffp-contract=off keeps the compiler from fusing a multiply
# and an add into one FMA (which rounds once, not twice), so the native
# build gives the default build's results bit for bit, on any thread count.
# (The default x86-64 target has no FMA instructions to fuse into.)
option(RUBBLE_NATIVE "Build for the host's vector instructions (-march=native)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(RUBBLE_NATIVE)
  add_compile_options(-march=native -ffp-contract=off)
endif()
if(RUBBLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RubbleDependencies)
# Threads (common/parallel.h, the only place the library uses OpenMP): GCC's
# libgomp, part of Debian's gcc. Without OpenMP (not found, or
# -DRUBBLE_OPENMP=OFF) every pass runs on one thread, with the same results.
option(RUBBLE_OPENMP "Threads through OpenMP" ON)
if(RUBBLE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()
if(NOT OpenMP_CXX_FOUND)
  # The `#pragma omp` lines are then plain loops (-Wall would warn of each).
  add_compile_options(-Wno-unknown-pragmas)
endif()

add_subdirectory(src/rubble)
add_subdirectory(meshing)
add_subdirectory(apps)
if(RUBBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
