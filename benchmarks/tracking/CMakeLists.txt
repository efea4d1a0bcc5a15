# Ring detection and tracking on simulated MID360 frames of the moving ring (needs earol::sim).
if(TARGET earol::tracking AND TARGET earol::sim)
  earol_add_benchmark(tracking SOURCES bench_tracking.cpp LIBS earol::tracking earol::sim)
endif()
