# Google Benchmark kernels: benchmarks/<module>/ builds build/bin/bench_<module>.
foreach(module IN LISTS EAROL_ALL_MODULES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
