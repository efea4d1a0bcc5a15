# earol::io: YAML configs, and (as later issues land) ROS 1 bags, PCD/PLY and TUM files.
earol_add_library(io
  SOURCES src/yaml_reader.cpp src/vehicle_config.cpp
  PUBLIC_DEPS earol::core yaml-cpp
  FIND_DEPENDENCIES yaml-cpp
  EAROL_DEPS core)
