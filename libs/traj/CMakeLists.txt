# earol::traj: MINCO trajectories, penalties, L-BFGS (own + NLopt backend), front-end search.
# NLopt stays PRIVATE inside src/nlopt_backend.cpp; no public header includes nlopt.hpp.
file(GLOB EAROL_TRAJ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(NLopt REQUIRED)
set(_traj_public_deps earol::core)
set(_traj_earol_deps core)
# The OccupancyGrid adapter needs earol::mapping (docs/design.md: traj may depend on mapping).
if(TARGET earol::mapping)
  list(APPEND _traj_public_deps earol::mapping)
  list(APPEND _traj_earol_deps mapping)
else()
  list(REMOVE_ITEM EAROL_TRAJ_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/occupancy_adapter.cpp)
endif()
# A static earol_traj carries NLopt into its consumers' link line: re-find it then.
set(_traj_find_deps "")
if(NOT EAROL_SHARED_LIBS)
  set(_traj_find_deps NLopt)
endif()
earol_add_library(traj
  SOURCES ${EAROL_TRAJ_SOURCES}
  PUBLIC_DEPS ${_traj_public_deps}
  PRIVATE_DEPS NLopt::nlopt
  FIND_DEPENDENCIES ${_traj_find_deps}
  EAROL_DEPS ${_traj_earol_deps})
