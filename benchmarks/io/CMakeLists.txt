earol_add_benchmark(io SOURCES bench_bags.cpp LIBS earol::io)
