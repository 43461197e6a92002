# One GoogleTest binary for the unit tests (label "unit": they run under the
# sanitizers too) and one for the small-scene tests (label "scene").
include(GoogleTest)

# What the test files share (tests/support): temporary directories, the CLI
# runner, history columns by name, the reference problems of apps/. The
# paths of the sources and of the `rubble` binary come with it.
add_library(rubble_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/support.cpp)
target_include_directories(rubble_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rubble_test_support PUBLIC rubble GTest::gtest)
target_compile_definitions(rubble_test_support PUBLIC
  RUBBLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RUBBLE_BINARY="$<TARGET_FILE:rubble_cli>")

file(GLOB RUBBLE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(rubble_unit_tests ${RUBBLE_UNIT_TESTS})
target_link_libraries(rubble_unit_tests PRIVATE rubble_test_support rubble rubble_meshing
  GTest::gtest GTest::gmock)
add_dependencies(rubble_unit_tests rubble_cli)
# The exact-geometry oracle of the 3D contact tests (tests/support3d): CGAL
# in an object library of its own, so that CGAL's compile options
# (-frounding-math) stay out of the other tests.
add_library(rubble_test_oracle3d OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/support3d/cgal_oracle3d.cpp)
target_include_directories(rubble_test_oracle3d PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rubble_test_oracle3d PRIVATE CGAL::CGAL)
target_link_libraries(rubble_unit_tests PRIVATE rubble_test_oracle3d)
# test_io.cpp reads history files back with the HDF5 C API itself rather
# than through rubble's reader (rubble links HDF5 privately).
target_include_directories(rubble_unit_tests SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(rubble_unit_tests PRIVATE ${HDF5_C_LIBRARIES})
gtest_discover_tests(rubble_unit_tests
  PROPERTIES LABELS unit
  DISCOVERY_MODE PRE_TEST
  DISCOVERY_TIMEOUT 60)

file(GLOB RUBBLE_SCENE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp)
if(RUBBLE_SCENE_TESTS)
  add_executable(rubble_scene_tests ${RUBBLE_SCENE_TESTS})
  target_link_libraries(rubble_scene_tests PRIVATE rubble_test_support rubble rubble_meshing
    GTest::gtest GTest::gmock GTest::gtest_main)
  add_dependencies(rubble_scene_tests rubble_cli)
  # Threads that wait passively: the README's ctest -j2 runs a two-thread
  # scene beside another test, and a spinning waiter then takes the working
  # thread's core (a 2-thread scene ran 7 times slower beside one busy core;
  # docs/performance.md, "The waiting policy"). Results do not depend on it.
  gtest_discover_tests(rubble_scene_tests
    PROPERTIES LABELS scene ENVIRONMENT OMP_WAIT_POLICY=passive
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60)
endif()

# scripts/render_run.py on a tiny run (release only, label "scene"); it
# reports itself skipped (exit 77) where python3-vtk9 or xvfb-run is missing.
add_test(NAME render_run
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_render_run.py
          $<TARGET_FILE:rubble_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(render_run PROPERTIES LABELS scene SKIP_RETURN_CODE 77 TIMEOUT 300)
