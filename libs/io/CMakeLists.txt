# earol::io: YAML configs and world files, ROS 1 bags (Debian's librosbag), PCD, TUM files.
# Sources are collected from src/; io may use every other earol library.
file(GLOB EAROL_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(_io_earol_deps core)
set(_io_public_deps earol::core yaml-cpp)
foreach(m IN ITEMS mapping sim lio)
  if(TARGET earol::${m})
    list(APPEND _io_earol_deps ${m})
    list(APPEND _io_public_deps earol::${m})
  endif()
endforeach()
earol_find_rosbag()
earol_find_pcl()
earol_add_library(io
  SOURCES ${EAROL_IO_SOURCES}
  PUBLIC_DEPS ${_io_public_deps}
  FIND_DEPENDENCIES yaml-cpp
  EAROL_DEPS ${_io_earol_deps})
# Bags and PCL stay private: no io header exposes their types.
if(TARGET earol_deps::rosbag)
  target_link_libraries(earol_io PRIVATE earol_deps::rosbag)
  target_compile_definitions(earol_io PUBLIC EAROL_HAVE_ROSBAG=1)
endif()
if(PCL_FOUND)
  target_include_directories(earol_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(earol_io PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(earol_io PRIVATE ${PCL_DEFINITIONS})
endif()
