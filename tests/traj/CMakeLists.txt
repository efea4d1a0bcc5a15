earol_add_tests_from_glob(traj LIBS earol::traj)
