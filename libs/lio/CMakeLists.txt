# earol::lio: the LiDAR-inertial odometry (IESKF) of EAROL section IV on the voxel maps of
# earol::mapping. Eigen only; no YAML, bag or PCL types (those live in libs/io and apps/).
file(GLOB EAROL_LIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
earol_add_library(lio
  SOURCES ${EAROL_LIO_SOURCES}
  PUBLIC_DEPS earol::core earol::mapping
  EAROL_DEPS core mapping)
