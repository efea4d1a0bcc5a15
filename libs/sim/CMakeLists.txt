# earol::sim: quadrotor dynamics, MID360 and IMU simulation, worlds, moving target, recordings.
# Needs earol::core (Eigen) only.
file(GLOB EAROL_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
earol_add_library(sim
  SOURCES ${EAROL_SIM_SOURCES}
  PUBLIC_DEPS earol::core
  EAROL_DEPS core)
