add_executable(rubble_cli rubble.cpp)
set_target_properties(rubble_cli PROPERTIES OUTPUT_NAME rubble)
# rubble_meshing for `rubble mesh` on a ridge.toml.
target_link_libraries(rubble_cli PRIVATE rubble rubble_meshing CLI11::CLI11)

# The timed 2D reference problems of docs/developer/benchmarks.md (issue 8).
add_executable(rubble_reference2d reference2d.cpp)
target_link_libraries(rubble_reference2d PRIVATE rubble CLI11::CLI11)

if(RUBBLE_BUILD_BENCHMARKS)
  file(GLOB RUBBLE_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(RUBBLE_BENCHMARKS)
    add_executable(rubble_bench ${RUBBLE_BENCHMARKS})
    target_link_libraries(rubble_bench PRIVATE rubble rubble_meshing benchmark::benchmark
      benchmark::benchmark_main)
  endif()
endif()
