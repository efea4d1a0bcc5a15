# Every third-party dependency is found here, once, from Debian's packages.
include_guard(GLOBAL)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Optional heavy dependencies: a module that needs one is skipped with a message when absent,
# so that a user who links only earol::core does not need PCL or ROS installed.
find_package(yaml-cpp QUIET)
find_package(CLI11 QUIET)
find_package(nlohmann_json 3 QUIET)

if(EAROL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(EAROL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# PCL without VTK (DEBIAN-NOTES): a 2 s configure and no VTK/Qt/MPI in the build. Call from
# the folder that needs it; sets PCL_FOUND, PCL_INCLUDE_DIRS, PCL_LIBRARIES.
macro(earol_find_pcl)
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  find_package(PCL 1.10 QUIET COMPONENTS common io filters sample_consensus segmentation kdtree search)
endmacro()

# ROS 1 bags without ROS (DEBIAN-NOTES): Debian's rosbag_storage.pc is broken and
# find_package(rosbag) needs Python, so the libraries are found by name. Defines the imported
# target earol_deps::rosbag when everything is there.
function(earol_find_rosbag)
  if(TARGET earol_deps::rosbag)
    return()
  endif()
  set(_libs rosbag_storage roscpp_serialization rostime cpp_common roslz4 console_bridge boost_filesystem)
  set(_found "")
  foreach(lib IN LISTS _libs)
    find_library(EAROL_LIB_${lib} NAMES ${lib})
    if(NOT EAROL_LIB_${lib})
      message(STATUS "earol: ROS 1 bag support off (missing lib${lib})")
      return()
    endif()
    list(APPEND _found ${EAROL_LIB_${lib}})
  endforeach()
  find_path(EAROL_ROSBAG_INCLUDE rosbag/bag.h)
  if(NOT EAROL_ROSBAG_INCLUDE)
    message(STATUS "earol: ROS 1 bag support off (no rosbag/bag.h)")
    return()
  endif()
  add_library(earol_deps_rosbag INTERFACE IMPORTED GLOBAL)
  add_library(earol_deps::rosbag ALIAS earol_deps_rosbag)
  set(_incs ${EAROL_ROSBAG_INCLUDE})
  foreach(sub pluginlib class_loader rcutils rcpputils ament_index_cpp)
    if(EXISTS ${EAROL_ROSBAG_INCLUDE}/${sub})
      list(APPEND _incs ${EAROL_ROSBAG_INCLUDE}/${sub})
    endif()
  endforeach()
  set_target_properties(earol_deps_rosbag PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_incs}"
                                                     INTERFACE_LINK_LIBRARIES "${_found}")
endfunction()
