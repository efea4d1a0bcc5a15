# Helpers shared by every earol target. Nothing here touches global flags.
include_guard(GLOBAL)
include(CMakePackageConfigHelpers)

set_property(GLOBAL PROPERTY EAROL_INSTALLED_MODULES "")

# Warnings and sanitizers, applied PRIVATE to earol's own targets only.
function(earol_target_defaults target)
  target_compile_features(${target} PRIVATE cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
                                             -Wnon-virtual-dtor -Wno-deprecated-copy)
  endif()
  if(EAROL_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${EAROL_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=${EAROL_SANITIZE})
    if(EAROL_SANITIZE MATCHES "undefined")
      # Undefined behaviour stops the program (a failed test), not a line in its log.
      target_compile_options(${target} PRIVATE -fno-sanitize-recover=undefined)
    endif()
  endif()
endfunction()

# earol_add_library(<module>
#   [SOURCES src/a.cpp ...]          compiled once; omit for a header-only module
#   [PUBLIC_DEPS earol::core Eigen3::Eigen ...]
#   [PRIVATE_DEPS pcl_common ...]
#   [FIND_DEPENDENCIES "Eigen3 3.4" ...]   re-found by earolConfig.cmake for this component
#   [EAROL_DEPS core ...])            earol components this one needs
# Defines target earol_<module>, alias earol::<module>, headers in include/earol/<module>/.
function(earol_add_library module)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;FIND_DEPENDENCIES;EAROL_DEPS" ${ARGN})
  set(target earol_${module})
  if(ARG_SOURCES)
    if(EAROL_SHARED_LIBS)
      add_library(${target} SHARED ${ARG_SOURCES})
    else()
      add_library(${target} STATIC ${ARG_SOURCES})
    endif()
    # Installed libraries find their earol siblings next to themselves (transitive deps).
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                               VERSION ${PROJECT_VERSION}
                                               SOVERSION ${PROJECT_VERSION_MAJOR})
    earol_target_defaults(${target})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_features(${target} PUBLIC cxx_std_17)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC_DEPS})
    target_compile_features(${target} INTERFACE cxx_std_17)
  endif()
  add_library(earol::${module} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${module})

  install(TARGETS ${target} EXPORT earol_${module}Targets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN "*.in" EXCLUDE)
  install(EXPORT earol_${module}Targets NAMESPACE earol::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/earol)

  # Per-component dependency file read by earolConfig.cmake.
  set(deps_content "# Generated: dependencies of earol::${module}\n")
  foreach(dep IN LISTS ARG_EAROL_DEPS)
    string(APPEND deps_content "earol_load_component(${dep})\n")
  endforeach()
  foreach(dep IN LISTS ARG_FIND_DEPENDENCIES)
    string(APPEND deps_content "find_dependency(${dep})\n")
  endforeach()
  file(WRITE ${PROJECT_BINARY_DIR}/earol_${module}Deps.cmake "${deps_content}")
  install(FILES ${PROJECT_BINARY_DIR}/earol_${module}Deps.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/earol)
  set_property(GLOBAL APPEND PROPERTY EAROL_INSTALLED_MODULES ${module})
endfunction()

# earol_add_test(<name> MODULE <label> SOURCES ... [LIBS ...])
# One gtest executable per unit, every test case registered with ctest and labelled.
function(earol_add_test name)
  cmake_parse_arguments(ARG "" "MODULE;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  earol_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE EAROL_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS ${ARG_MODULE} TIMEOUT ${ARG_TIMEOUT}
                       ENVIRONMENT "EAROL_SOURCE_DIR=${PROJECT_SOURCE_DIR};EAROL_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

# earol_add_benchmark(<module> SOURCES ... [LIBS ...]) -> build/bin/bench_<module>
function(earol_add_benchmark module)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(bench_${module} ${ARG_SOURCES})
  earol_target_defaults(bench_${module})
  target_link_libraries(bench_${module} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()

function(earol_install_package)
  get_property(modules GLOBAL PROPERTY EAROL_INSTALLED_MODULES)
  set(EAROL_PACKAGE_MODULES "${modules}")
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/earolConfig.cmake.in
    ${PROJECT_BINARY_DIR}/earolConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/earol)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/earolConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/earolConfig.cmake ${PROJECT_BINARY_DIR}/earolConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/earol)
endfunction()

# earol_add_tests_from_glob(<module> LIBS ...): one gtest executable per tests/<module>/test_*.cpp.
function(earol_add_tests_from_glob module)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(stem ${src} NAME_WE)
    string(REGEX REPLACE "^test_" "" unit ${stem})
    earol_add_test(test_${module}_${unit} MODULE ${module} SOURCES ${src} LIBS ${ARG_LIBS})
  endforeach()
endfunction()
