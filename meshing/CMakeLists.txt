# Geometry scripts (*.geo) are data; the ridge generator library lives here.
file(GLOB RUBBLE_MESHING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(RUBBLE_MESHING_SOURCES)
  add_library(rubble_meshing STATIC ${RUBBLE_MESHING_SOURCES})
  # Headers are included as "meshing/ridge.h".
  target_include_directories(rubble_meshing PUBLIC ${PROJECT_SOURCE_DIR})
  # toml++ for ridge.toml through rubble's scene reader; CGAL only in
  # ridge_check.cpp.
  target_link_libraries(rubble_meshing PUBLIC rubble
    PRIVATE rubble_gmsh CGAL::CGAL tomlplusplus::tomlplusplus)
endif()
