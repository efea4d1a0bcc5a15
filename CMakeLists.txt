cmake_minimum_required(VERSION 3.25)
project(earol VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "EAROL: LiDAR-inertial odometry and perception-aware planning for drones with a tilted MID360")

# Release only when nothing was asked for (neither a build type nor a multi-config generator).
get_property(_earol_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT _earol_multi_config)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (earol default: Release)" FORCE)
endif()

option(EAROL_BUILD_TESTS "Build the earol tests" ${PROJECT_IS_TOP_LEVEL})
option(EAROL_BUILD_EXAMPLES "Build the earol examples" ${PROJECT_IS_TOP_LEVEL})
option(EAROL_BUILD_BENCHMARKS "Build the Google Benchmark kernels" ${PROJECT_IS_TOP_LEVEL})
option(EAROL_BUILD_APPS "Build the earol command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(EAROL_SHARED_LIBS "Build the earol libraries as shared libraries" ON)
set(EAROL_SANITIZE "" CACHE STRING "Sanitizers for earol targets, e.g. address,undefined")
option(EAROL_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(PROJECT_IS_TOP_LEVEL)
  find_program(EAROL_CCACHE ccache)
  if(EAROL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${EAROL_CCACHE}")
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(EarolHelpers)
include(EarolDependencies)

# Libraries in dependency order; each folder holds its own CMakeLists.txt.
set(EAROL_ALL_MODULES core mapping sim lio traj yaw nmpc tracking io)
foreach(module IN LISTS EAROL_ALL_MODULES)
  if(EXISTS "${PROJECT_SOURCE_DIR}/libs/${module}/CMakeLists.txt")
    add_subdirectory(libs/${module})
  endif()
endforeach()

if(EAROL_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(EAROL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(EAROL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EAROL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(EAROL_BUILD_FUZZERS AND NOT EAROL_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # with the tests, tests/CMakeLists.txt adds it
endif()

earol_install_package()
