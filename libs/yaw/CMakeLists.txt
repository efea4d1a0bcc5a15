# earol::yaw: perception-aware yaw planning (EAROL section V-B). The adapter to earol::mapping's
# entropy map (entropy_map_source.hpp) is header-only; earol::yaw links earol::mapping so that
# including it just works.
set(_yaw_sources src/layered_graph.cpp src/yaw_spline.cpp src/visibility.cpp src/yaw_planner.cpp
                 src/mount_point_source.cpp src/fov_band.cpp)
if(TARGET earol::mapping)
  set(_yaw_deps earol::core earol::mapping)
  set(_yaw_earol_deps core mapping)
  # The FOV entropy over the occupancy grid (mount_entropy_source.hpp) needs earol::mapping.
  list(APPEND _yaw_sources src/mount_entropy_source.cpp)
else()
  set(_yaw_deps earol::core)
  set(_yaw_earol_deps core)
endif()
earol_add_library(yaw
  SOURCES ${_yaw_sources}
  PUBLIC_DEPS ${_yaw_deps}
  EAROL_DEPS ${_yaw_earol_deps})
