earol_add_benchmark(traj SOURCES bench_traj.cpp LIBS earol::traj)
