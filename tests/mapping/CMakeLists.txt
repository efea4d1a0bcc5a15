# One executable per test_*.cpp (the voxel maps and the planning maps share this folder).
earol_find_pcl()
earol_add_tests_from_glob(mapping LIBS earol::mapping)
