# Geometry scripts (*.geo) are data; the ridge generator library lives here.
# It uses rubble_core (meshes, the scene reader for ridge.toml); rubble's
# scene builder uses it (src/rubble/CMakeLists.txt).
file(GLOB RUBBLE_MESHING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rubble_meshing STATIC ${RUBBLE_MESHING_SOURCES})
# Headers are included as "meshing/ridge.h".
target_include_directories(rubble_meshing PUBLIC ${PROJECT_SOURCE_DIR})
# toml++ for ridge.toml through rubble's scene reader; CGAL only in
# ridge_check.cpp.
target_link_libraries(rubble_meshing PUBLIC rubble_core
  PRIVATE rubble_gmsh CGAL::CGAL tomlplusplus::tomlplusplus)
if(RUBBLE_SANITIZE)
  # CGAL 5.5's arrangement iterators (under Boolean_set_operations_2) downcast
  # Arr_face* to its derived Face* with static_cast, which UBSan's vptr check
  # reports although the object is of the derived type (CGAL issues #5241,
  # #7484, #9140, not fixed in 5.5). Only that check is off, and only in the
  # one file that includes CGAL; AddressSanitizer and the other checks stay.
  set_source_files_properties(ridge_check.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
