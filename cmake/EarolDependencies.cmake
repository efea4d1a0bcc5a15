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
