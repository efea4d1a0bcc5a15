# earol::io: YAML configs and world files, ROS 1 bags (Debian's librosbag), ROS 2 bags (rosbag2
# SQLite storage through libsqlite3, MCAP with zstd / lz4 chunks), PCD, TUM files.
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
# ROS 2 recordings: no Debian package reads rosbag2 or MCAP, so the readers are earol's own and
# need only these libraries (Debian: libsqlite3-dev, libzstd-dev, liblz4-dev, and zlib1g-dev for
# the CRC-32 of MCAP chunks).
find_package(SQLite3 QUIET)
find_package(ZLIB QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(EAROL_ZSTD QUIET IMPORTED_TARGET GLOBAL libzstd)
  pkg_check_modules(EAROL_LZ4 QUIET IMPORTED_TARGET GLOBAL liblz4)
endif()
if(NOT SQLite3_FOUND OR NOT ZLIB_FOUND OR NOT EAROL_ZSTD_FOUND OR NOT EAROL_LZ4_FOUND)
  message(FATAL_ERROR "earol::io reads ROS 2 bags and needs SQLite 3, zlib, zstd and lz4 "
                      "(Debian: apt-get install libsqlite3-dev zlib1g-dev libzstd-dev liblz4-dev)")
endif()
earol_add_library(io
  SOURCES ${EAROL_IO_SOURCES}
  PUBLIC_DEPS ${_io_public_deps}
  FIND_DEPENDENCIES yaml-cpp
  EAROL_DEPS ${_io_earol_deps})
# Bags, their compression and PCL stay private: no io header exposes their types.
target_link_libraries(earol_io PRIVATE SQLite::SQLite3 ZLIB::ZLIB PkgConfig::EAROL_ZSTD
                                       PkgConfig::EAROL_LZ4)
if(TARGET earol_deps::rosbag)
  target_link_libraries(earol_io PRIVATE earol_deps::rosbag)
  target_compile_definitions(earol_io PUBLIC EAROL_HAVE_ROSBAG=1)
endif()
if(PCL_FOUND)
  target_include_directories(earol_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(earol_io PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(earol_io PRIVATE ${PCL_DEFINITIONS})
endif()
