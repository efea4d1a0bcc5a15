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
endif()
