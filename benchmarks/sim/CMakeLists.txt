earol_add_benchmark(sim SOURCES bench_sim.cpp LIBS earol::sim)
