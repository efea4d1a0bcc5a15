file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(sources)
  earol_add_benchmark(nmpc SOURCES ${sources} LIBS earol::nmpc)
endif()
