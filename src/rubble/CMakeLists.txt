# The rubble library. One namespace per folder (common, graph, mesh, la,
# scene, io, fem, contact, loads, bonds, rigid, solve, analysis); the sources
# of every folder are compiled into one library.
file(GLOB_RECURSE RUBBLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

add_library(rubble STATIC ${RUBBLE_SOURCES})
target_include_directories(rubble PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(rubble PUBLIC RUBBLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(rubble
  PUBLIC Eigen3::Eigen PkgConfig::PETSC MPI::MPI_C MPI::MPI_CXX
  PRIVATE rubble_gmsh tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES} ${VTK_LIBRARIES})
target_include_directories(rubble SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
