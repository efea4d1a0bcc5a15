# One executable per test_*.cpp, ctest label `lio`. Tests that need files (real data, the
# simulator) link earol::io / earol::sim where those exist.
earol_add_tests_from_glob(lio LIBS earol::lio)
foreach(extra IN ITEMS registration odometry place_descriptor relocalizer virtual_views)
  if(TARGET test_lio_${extra})
    foreach(m IN ITEMS io sim)
      if(TARGET earol::${m})
        target_link_libraries(test_lio_${extra} PRIVATE earol::${m})
        string(TOUPPER ${m} M)
        target_compile_definitions(test_lio_${extra} PRIVATE EAROL_TEST_HAVE_${M}=1)
      endif()
    endforeach()
  endif()
endforeach()
# The rendered views take the mount's field of view from earol::yaw (MountVisibility).
if(TARGET test_lio_virtual_views AND TARGET earol::yaw)
  target_link_libraries(test_lio_virtual_views PRIVATE earol::yaw)
endif()
