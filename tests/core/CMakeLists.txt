earol_add_test(test_core_so3 MODULE core SOURCES test_so3.cpp LIBS earol::core)
earol_add_test(test_core_se3 MODULE core SOURCES test_se3.cpp LIBS earol::core)
earol_add_test(test_core_trajectory MODULE core SOURCES test_trajectory.cpp LIBS earol::core)
earol_add_test(test_core_types MODULE core SOURCES test_types.cpp LIBS earol::core)
