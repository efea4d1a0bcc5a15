# One executable per test_*.cpp. Closed-loop tests against the simulator's quadrotor are
# compiled in when earol::sim exists (EAROL_HAVE_SIM).
earol_add_tests_from_glob(nmpc LIBS earol::nmpc)
if(TARGET earol::sim)
  file(GLOB _nmpc_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(src IN LISTS _nmpc_tests)
    get_filename_component(stem ${src} NAME_WE)
    string(REGEX REPLACE "^test_" "" unit ${stem})
    target_link_libraries(test_nmpc_${unit} PRIVATE earol::sim)
    target_compile_definitions(test_nmpc_${unit} PRIVATE EAROL_HAVE_SIM=1)
  endforeach()
endif()
