# Tests: tests/<module>/test_<unit>.cpp, one label per module (ctest -L core).
foreach(module IN LISTS EAROL_ALL_MODULES ITEMS apps package cluster fuzz)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
