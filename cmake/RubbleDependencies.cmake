# Finds rubble's dependencies, all from Debian 12 packages. The pitfalls that
# shaped this file are listed in docs/architecture.md (stack notes).

find_package(PkgConfig REQUIRED)

# PETSc 3.18 (libpetsc-real-dev). Its pkg-config file lacks the MPI include
# path, so MPI is linked explicitly.
find_package(MPI REQUIRED COMPONENTS C CXX)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)

# Eigen for small dense algebra.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# HDF5: the OpenMPI build, the same library PETSc links, so one process loads
# one HDF5.
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(WARNING "HDF5 found is not the parallel (OpenMPI) build: install libhdf5-openmpi-dev")
endif()

# VTK 9.1: only the components we use (a component-less call fails on 9.1 and
# would pull a second, serial HDF5).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# gmsh 4.8 ships no CMake config.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(rubble_gmsh INTERFACE)
target_include_directories(rubble_gmsh INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(rubble_gmsh INTERFACE ${GMSH_LIBRARY})

find_package(CGAL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
# nlohmann-json 3.11 (nlohmann-json3-dev), header-only: summary.json and the
# other JSON files (io/json.h).
find_package(nlohmann_json 3 REQUIRED)

if(RUBBLE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(RUBBLE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
