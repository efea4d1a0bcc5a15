earol_add_benchmark(yaw SOURCES bench_yaw.cpp LIBS earol::yaw)
