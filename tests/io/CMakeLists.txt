earol_add_test(test_io_yaml_config MODULE io SOURCES test_yaml_config.cpp LIBS earol::io)
