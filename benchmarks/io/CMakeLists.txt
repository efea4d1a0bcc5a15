# The .db3 of the read benchmark is written through SQLite directly (earol writes no .db3).
find_package(SQLite3 REQUIRED)
earol_add_benchmark(io SOURCES bench_bags.cpp LIBS earol::io SQLite::SQLite3)
