# earol::lio: the LiDAR-inertial odometry (IESKF) of EAROL section IV on the voxel maps of
# earol::mapping. Eigen only; no YAML, bag or PCL types (those live in libs/io and apps/).
# Ceres solves the relocalization pose graph, PRIVATE inside src/pose_graph.cpp: no public
# header includes a Ceres header.
file(GLOB EAROL_LIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(Ceres REQUIRED)
# A static earol_lio carries Ceres into its consumers' link line: re-find it then.
set(_lio_find_deps "")
if(NOT EAROL_SHARED_LIBS)
  set(_lio_find_deps Ceres)
endif()
earol_add_library(lio
  SOURCES ${EAROL_LIO_SOURCES}
  PUBLIC_DEPS earol::core earol::mapping
  PRIVATE_DEPS Ceres::ceres
  FIND_DEPENDENCIES ${_lio_find_deps}
  EAROL_DEPS core mapping)
