# The rubble library. One namespace per folder (common, graph, mesh, la,
# scene, io, fem, contact, loads, bonds, rigid, solve, analysis), in two
# layers around the ridge generator (meshing/, rubble_meshing), which uses
# the meshes, scene readers and helpers of the first and is used by the
# second:
#   rubble_core      every source but the two below;
#   rubble_meshing   the ridge generator (meshing/CMakeLists.txt), on rubble_core;
#   rubble           the scene builder (scene/build.cpp: a scene with [ridge]
#                    tables generates its keel with rubble_meshing) and the
#                    run drivers that call it (solve/run.cpp, solve/run3d.cpp,
#                    solve/input3d.cpp, solve/estimate3d.cpp), on both.
# Programs and tests link rubble.
file(GLOB_RECURSE RUBBLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(RUBBLE_TOP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scene/build.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/solve/run.cpp ${CMAKE_CURRENT_SOURCE_DIR}/solve/run3d.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/solve/input3d.cpp ${CMAKE_CURRENT_SOURCE_DIR}/solve/estimate3d.cpp)
list(REMOVE_ITEM RUBBLE_SOURCES ${RUBBLE_TOP_SOURCES})

# The sources' git commit (rubble::build_commit, common/build_info.h),
# checked at every build and rewritten only when it changes.
set(RUBBLE_COMMIT_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/build_commit.cpp)
add_custom_target(rubble_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${RUBBLE_COMMIT_SOURCE}
          -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${RUBBLE_COMMIT_SOURCE}
  COMMENT "Recording the sources' git commit"
  VERBATIM)

add_library(rubble_core STATIC ${RUBBLE_SOURCES} ${RUBBLE_COMMIT_SOURCE})
add_dependencies(rubble_core rubble_commit)
target_include_directories(rubble_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(rubble_core PUBLIC RUBBLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(rubble_core
  PUBLIC Eigen3::Eigen PkgConfig::PETSC MPI::MPI_C MPI::MPI_CXX nlohmann_json::nlohmann_json
  PRIVATE rubble_gmsh tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES} ${VTK_LIBRARIES})
target_include_directories(rubble_core SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(rubble_core PUBLIC OpenMP::OpenMP_CXX)
endif()

add_library(rubble STATIC ${RUBBLE_TOP_SOURCES})
target_link_libraries(rubble PUBLIC rubble_core PRIVATE rubble_meshing)

# Embed meshing/*.geo (reconfigured when a script changes).
file(GLOB RUBBLE_GEO_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/meshing/*.geo)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RUBBLE_GEO_SCRIPTS})
set(_geo_entries "")
foreach(_geo IN LISTS RUBBLE_GEO_SCRIPTS)
  get_filename_component(_name ${_geo} NAME)
  file(READ ${_geo} _text)
  string(APPEND _geo_entries "    {\"${_name}\", R\"rubble_geo(${_text})rubble_geo\"},\n")
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/mesh/builtin.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_geo.cpp @ONLY)
target_sources(rubble_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/builtin_geo.cpp)

# Embed scripts/plot_*.py, run by `rubble analyze` and `rubble sweep`.
file(GLOB RUBBLE_PLOT_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/plot_*.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RUBBLE_PLOT_SCRIPTS})
set(_script_entries "")
foreach(_script IN LISTS RUBBLE_PLOT_SCRIPTS)
  get_filename_component(_name ${_script} NAME)
  file(READ ${_script} _text)
  string(APPEND _script_entries "    {\"${_name}\", R\"rubble_py(${_text})rubble_py\"},\n")
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/analysis/builtin_scripts.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scripts.cpp @ONLY)
target_sources(rubble_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/builtin_scripts.cpp)
