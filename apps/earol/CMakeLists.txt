# The one command-line tool. Each subcommand is a thin file that wires libraries; add yours to
# EAROL_APP_SOURCES and its libraries to the link line.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(earol_app
  main.cpp
  app_common.cpp
  cmd_config.cpp
)
set_target_properties(earol_app PROPERTIES OUTPUT_NAME earol)
earol_target_defaults(earol_app)
target_link_libraries(earol_app PRIVATE earol::core earol::io CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS earol_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set_target_properties(earol_app PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
