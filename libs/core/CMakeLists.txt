# earol::core: header-only, needs Eigen only.
configure_file(include/earol/core/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/core/include/earol/core/version.hpp @ONLY)
earol_add_library(core
  PUBLIC_DEPS Eigen3::Eigen
  FIND_DEPENDENCIES "Eigen3 3.3 NO_MODULE")
target_include_directories(earol_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/core/include>)
install(FILES ${PROJECT_BINARY_DIR}/generated/core/include/earol/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/earol/core)
