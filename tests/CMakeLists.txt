find_package(GTest REQUIRED)

# One executable for the library tests: every tests/*_test.cpp file, named after what it tests.
# CLSHADE_TEST_GLOB narrows the set while working on one area (e.g. -DCLSHADE_TEST_GLOB=scene*).
set(CLSHADE_TEST_GLOB "*" CACHE STRING "Which tests/<glob>_test.cpp files to build")
file(GLOB CLSHADE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${CLSHADE_TEST_GLOB}_test.cpp)
add_executable(clshade_tests ${CLSHADE_TEST_SOURCES} test_support.cpp)
target_link_libraries(clshade_tests PRIVATE clshade clshade_io GTest::gtest GTest::gtest_main OpenImageIO::OpenImageIO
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
# ctest entries: one process per test suite, or per parameter value of a large parameterised
# suite (tests/cmake/discover_suites.cmake), listed after each build. Each process opens OpenCL
# once (test::context()); the caches live in the build tree, never in the user's home.
set(CLSHADE_TEST_LIST ${CMAKE_CURRENT_BINARY_DIR}/clshade_tests_list.cmake)
add_custom_command(OUTPUT ${CLSHADE_TEST_LIST}
  COMMAND ${CMAKE_COMMAND} -DTEST_EXECUTABLE=$<TARGET_FILE:clshade_tests>
    -DOUTPUT=${CLSHADE_TEST_LIST} -DCACHE_ROOT=${CLSHADE_TEST_CACHE_ROOT}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/discover_suites.cmake
  DEPENDS clshade_tests ${CMAKE_CURRENT_SOURCE_DIR}/cmake/discover_suites.cmake
  COMMENT "Listing the test suites of clshade_tests"
  VERBATIM)
add_custom_target(clshade_tests_list ALL DEPENDS ${CLSHADE_TEST_LIST})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/clshade_tests_include.cmake
  "if(EXISTS [==[${CLSHADE_TEST_LIST}]==])\n"
  "  include([==[${CLSHADE_TEST_LIST}]==])\n"
  "else()\n"
  "  add_test(clshade_tests_NOT_BUILT clshade_tests_NOT_BUILT)\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_BINARY_DIR}/clshade_tests_include.cmake)

# The interop header in both include orders with the C++ bindings at their newest target
# version: a program of its own, since the bindings' classes differ with that version.
add_executable(clshade_interop_header_tests interop_header/included_first.cpp
  interop_header/included_after.cpp)
target_link_libraries(clshade_interop_header_tests PRIVATE clshade GTest::gtest GTest::gtest_main)
# -Werror: a redefinition of the bindings' version macros is only a warning, and must fail.
target_compile_options(clshade_interop_header_tests PRIVATE -Wall -Wextra -Werror)
add_test(NAME interop_header_include_order COMMAND clshade_interop_header_tests)
# Below OpenCL 1.2 the header stops with its own #error.
add_test(NAME interop_header_below_opencl_1_2
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
    "-DINCLUDE_DIRS=${PROJECT_SOURCE_DIR}/include;${OpenCL_INCLUDE_DIRS}"
    -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/interop_header/version_check.cpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/interop_header/expect_version_error.cmake)
set_tests_properties(interop_header_include_order interop_header_below_opencl_1_2 PROPERTIES
  TIMEOUT 600
  ENVIRONMENT "CLSHADE_CACHE_DIR=${CLSHADE_TEST_CACHE_ROOT}/clshade;POCL_CACHE_DIR=${CLSHADE_TEST_CACHE_ROOT}/pocl")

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
set_tests_properties(install_consumer subdirectory_consumer PROPERTIES TIMEOUT 600
  ENVIRONMENT "${CLSHADE_TEST_ENVIRONMENT}")
