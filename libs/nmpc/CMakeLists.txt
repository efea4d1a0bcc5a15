# earol::nmpc: quadrotor model with Jacobians, the real-time NMPC (box-constrained iLQR),
# the geometric SE(3) baseline, the disturbance estimator and the flight state machine.
# Needs only earol::core (Eigen).
file(GLOB EAROL_NMPC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
earol_add_library(nmpc
  SOURCES ${EAROL_NMPC_SOURCES}
  PUBLIC_DEPS earol::core
  EAROL_DEPS core)
