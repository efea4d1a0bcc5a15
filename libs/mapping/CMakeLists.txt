# earol::mapping: the LIO's voxel hash maps and the planning maps (occupancy, entropy, ESDF,
# FCL collision). FCL stays inside src/collision*.cpp (PRIVATE dependency).
file(GLOB EAROL_MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(fcl QUIET)
find_package(octomap QUIET)
earol_add_library(mapping
  SOURCES ${EAROL_MAPPING_SOURCES}
  PUBLIC_DEPS earol::core
  EAROL_DEPS core)
if(TARGET fcl AND EAROL_MAPPING_SOURCES)
  target_link_libraries(earol_mapping PRIVATE fcl ${OCTOMAP_LIBRARIES})
  target_include_directories(earol_mapping PRIVATE ${OCTOMAP_INCLUDE_DIRS})
endif()
