# One executable per test_*.cpp (earol::yaw links earol::mapping for the entropy-map tests).
earol_add_tests_from_glob(yaw LIBS earol::yaw)
