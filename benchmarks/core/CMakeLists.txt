earol_add_benchmark(core SOURCES bench_core.cpp LIBS earol::core)
