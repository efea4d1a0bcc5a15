# earol::tracking: ring detection (Euclidean clustering + RANSAC of a 3-D circle) and the
# constant-velocity target tracker. Eigen and earol::core only: the clustering is earol's own
# (hash grid + union-find, exact), and the tests check it against PCL's
# EuclideanClusterExtraction as the trusted reference (tests/tracking).
file(GLOB EAROL_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
earol_add_library(tracking
  SOURCES ${EAROL_TRACKING_SOURCES}
  PUBLIC_DEPS earol::core
  EAROL_DEPS core)
