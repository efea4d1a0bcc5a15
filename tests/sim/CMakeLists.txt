# earol::sim tests: one executable per test_*.cpp (label sim).
earol_add_tests_from_glob(sim LIBS earol::sim)

# World files go through earol::io (YAML, PCD).
if(TARGET earol::io)
  earol_add_test(test_sim_world_yaml MODULE sim SOURCES world_yaml_test.cpp LIBS earol::io earol::sim)
endif()

# `earol record` end to end, checked with Debian's python3-rosbag (an independent reader).
if(TARGET earol_app AND TARGET earol_deps::rosbag)
  find_program(EAROL_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(EAROL_SYSTEM_PYTHON3)
    add_test(NAME sim_record_bag_python_rosbag
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_bag_check.sh $<TARGET_FILE:earol_app>
                     ${EAROL_SYSTEM_PYTHON3} ${CMAKE_CURRENT_BINARY_DIR}/record_check)
    set_tests_properties(sim_record_bag_python_rosbag PROPERTIES LABELS sim TIMEOUT 300
                         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME sim_record_bad_input
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_bad_input.sh $<TARGET_FILE:earol_app>
                     ${CMAKE_CURRENT_BINARY_DIR}/record_bad)
    set_tests_properties(sim_record_bad_input PROPERTIES LABELS sim TIMEOUT 120
                         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
endif()
