# Install earol into a scratch prefix, then configure and build a tiny outside project that
# uses find_package(earol REQUIRED COMPONENTS core io).
add_test(NAME package_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
# Libraries built with sanitizers need the consumer linked with the same runtime.
set(_earol_consumer_flags "")
if(EAROL_SANITIZE)
  set(_earol_consumer_flags "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${EAROL_SANITIZE}")
endif()
add_test(NAME package_consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${CMAKE_CURRENT_BINARY_DIR}/consumer
          -DCMAKE_PREFIX_PATH=${CMAKE_CURRENT_BINARY_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
          ${_earol_consumer_flags})
add_test(NAME package_consumer_build
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_CURRENT_BINARY_DIR}/consumer)
add_test(NAME package_consumer_run COMMAND ${CMAKE_CURRENT_BINARY_DIR}/consumer/consumer)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP earol_installed LABELS package)
set_tests_properties(package_consumer_configure PROPERTIES FIXTURES_REQUIRED earol_installed
                     FIXTURES_SETUP earol_consumer_configured LABELS package)
set_tests_properties(package_consumer_build PROPERTIES FIXTURES_REQUIRED earol_consumer_configured
                     FIXTURES_SETUP earol_consumer_built LABELS package)
set_tests_properties(package_consumer_run PROPERTIES FIXTURES_REQUIRED earol_consumer_built
                     LABELS package PASS_REGULAR_EXPRESSION "consumer ok")
