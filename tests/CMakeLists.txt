find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for the library tests: every tests/*_test.cpp file, named after what it tests.
# CLSHADE_TEST_GLOB narrows the set while working on one area (e.g. -DCLSHADE_TEST_GLOB=scene*).
set(CLSHADE_TEST_GLOB "*" CACHE STRING "Which tests/<glob>_test.cpp files to build")
file(GLOB CLSHADE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${CLSHADE_TEST_GLOB}_test.cpp)
add_executable(clshade_tests ${CLSHADE_TEST_SOURCES} test_support.cpp)
target_link_libraries(clshade_tests PRIVATE clshade GTest::gtest GTest::gtest_main OpenImageIO::OpenImageIO
  nlohmann_json::nlohmann_json glm::glm)
target_include_directories(clshade_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/kernels
  ${CMAKE_SOURCE_DIR}/host/lib
  ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(clshade_tests PRIVATE
  CLSHADE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CLSHADE_CLI_PATH="$<TARGET_FILE:clshade-cli>"
  CLSHADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  CLSHADE_CMAKE_COMMAND="${CMAKE_COMMAND}"
  CLSHADE_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(clshade_tests clshade-cli)
# Test names are discovered at build time; PoCL compiles kernels on first use, so allow time.
gtest_discover_tests(clshade_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# tests/consumer as an outside project: against the installed package, and via add_subdirectory.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DMODE=install
    -DCLSHADE_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCLSHADE_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DCLSHADE_CONFIG=$<CONFIG>
    "-DCONSUMER_GENERATOR=${CMAKE_GENERATOR}" -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.cmake)
add_test(NAME subdirectory_consumer
  COMMAND ${CMAKE_COMMAND} -DMODE=subdirectory -DCLSHADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/subdirectory_consumer
    "-DCONSUMER_GENERATOR=${CMAKE_GENERATOR}" -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.cmake)
set_tests_properties(install_consumer subdirectory_consumer PROPERTIES TIMEOUT 600)
