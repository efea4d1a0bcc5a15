# One executable per test_*.cpp (the voxel maps and the planning maps share this folder).
# PCL is a trusted reference in some tests (voxel grid, kd-tree).
earol_find_pcl()
earol_add_tests_from_glob(mapping LIBS earol::mapping)
if(PCL_FOUND)
  file(GLOB _mapping_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src IN LISTS _mapping_tests)
    get_filename_component(stem ${src} NAME_WE)
    string(REGEX REPLACE "^test_" "" unit ${stem})
    target_include_directories(test_mapping_${unit} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(test_mapping_${unit} PRIVATE ${PCL_LIBRARIES})
  endforeach()
endif()
