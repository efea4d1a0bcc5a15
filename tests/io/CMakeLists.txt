earol_add_test(test_io_yaml_config MODULE io SOURCES test_yaml_config.cpp LIBS earol::io)
earol_add_test(test_io_tum MODULE io SOURCES test_tum.cpp LIBS earol::io)
earol_add_test(test_io_trajectory_eval MODULE io SOURCES test_trajectory_eval.cpp LIBS earol::io)
earol_find_pcl()
if(PCL_FOUND)
  earol_add_test(test_io_pcd MODULE io SOURCES test_pcd.cpp LIBS earol::io ${PCL_LIBRARIES})
  target_include_directories(test_io_pcd SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(test_io_pcd PRIVATE ${PCL_DEFINITIONS})
endif()
if(TARGET earol_deps::rosbag)
  # The test writes driver layouts with Debian's sensor_msgs as an independent encoder.
  earol_add_test(test_io_rosbag MODULE io SOURCES test_rosbag.cpp LIBS earol::io earol_deps::rosbag)
endif()
earol_add_test(test_io_lio_yaml MODULE io SOURCES test_lio_yaml.cpp LIBS earol::io)
earol_add_test(test_io_ros1_results MODULE io SOURCES test_ros1_results.cpp LIBS earol::io)
# The fuzz corpus and the inputs fuzzing once crashed on (tests/fuzz/), replayed (~1 s).
earol_add_test(test_io_fuzz_inputs MODULE io SOURCES test_fuzz_inputs.cpp LIBS earol::io)
# ROS 2 recordings: files from the test-side writer (ros2_bag_tool.py), chunks compressed here
# with Debian's zstd and lz4 as independent encoders.
earol_add_test(test_io_ros2_bag MODULE io SOURCES test_ros2_bag.cpp
               LIBS earol::io PkgConfig::EAROL_ZSTD PkgConfig::EAROL_LZ4)
# The same seed recorded as ROS 1, as MCAP and (by the test-side writer) as a rosbag2 .db3
# folder gives the same `earol lio` trajectory, bit for bit (~20 s).
if(TARGET earol_app AND TARGET earol_deps::rosbag)
  add_test(NAME io_ros2_lio_same_trajectory
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2_lio_same_trajectory.sh
                   $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_SOURCE_DIR}/ros2_bag_tool.py
                   ${CMAKE_CURRENT_BINARY_DIR}/ros2_lio_same_trajectory)
  set_tests_properties(io_ros2_lio_same_trajectory PROPERTIES LABELS io TIMEOUT 300
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # One sign for the IMU–LiDAR time offset, FAST-LIO's, in the bag reader and the odometry (~4 s).
  add_test(NAME io_lio_time_offset_sign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lio_time_offset_sign.sh
                   $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/lio_time_offset_sign)
  set_tests_properties(io_lio_time_offset_sign PROPERTIES LABELS io TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # `earol lio --format ros1`: result.bag read by `rosbag info` and python3-rosbag (~5 s).
  add_test(NAME io_lio_result_bag
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros1_result_bag.sh
                   $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_SOURCE_DIR}/ros1_result_check.py
                   ${CMAKE_CURRENT_BINARY_DIR}/lio_result_bag)
  set_tests_properties(io_lio_result_bag PROPERTIES LABELS io TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
# Bad input to the ROS 2 options: exit code 2 and a one-line reason (tests/apps/cli_check.sh).
if(TARGET earol_app)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/not_a_recording.mcap "hello\n")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/empty_folder)
  foreach(case IN ITEMS
      "io_cli_lio_not_a_recording|not a recording earol reads|lio;--bag;${CMAKE_CURRENT_BINARY_DIR}/not_a_recording.mcap;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_out"
      "io_cli_lio_empty_folder|no metadata.yaml|lio;--bag;${CMAKE_CURRENT_BINARY_DIR}/empty_folder;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_out"
      "io_cli_record_compression_needs_mcap|--compression applies to --format mcap|record;--world;maze;--compression;zstd;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_out.bag"
      "io_cli_record_unknown_format|--format|record;--world;maze;--format;db3;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_out.db3"
      "io_cli_lio_unknown_format|--format|lio;--bag;${CMAKE_CURRENT_BINARY_DIR}/not_a_recording.mcap;--format;db3;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_out")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 text)
    list(SUBLIST parts 2 -1 args)
    add_test(NAME ${name} COMMAND bash ${PROJECT_SOURCE_DIR}/tests/apps/cli_check.sh 2 "${text}"
                                  $<TARGET_FILE:earol_app> ${args})
    set_tests_properties(${name} PROPERTIES LABELS io WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
endif()
