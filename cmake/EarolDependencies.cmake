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
