# The examples that docs/API.md and the README quote (tests/docs_test.cpp checks that the quotes
# are these files), built and run as tests from a directory of their own.
set(CLSHADE_EXAMPLES quickstart host_shading device_interop threads image_output)
set(run_dir ${CMAKE_CURRENT_BINARY_DIR}/run)
file(MAKE_DIRECTORY ${run_dir})
foreach(name IN LISTS CLSHADE_EXAMPLES)
  add_executable(example_${name} ${name}.cpp)
  target_link_libraries(example_${name} PRIVATE clshade)
  target_compile_options(example_${name} PRIVATE -Wall -Wextra)
  add_test(NAME example_${name} COMMAND example_${name})
  # The tests' own program caches (tests/CMakeLists.txt), never the user's.
  set_tests_properties(example_${name} PROPERTIES WORKING_DIRECTORY ${run_dir} TIMEOUT 600
    ENVIRONMENT "CLSHADE_CACHE_DIR=${PROJECT_BINARY_DIR}/tests/cache/clshade;POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/tests/cache/pocl")
endforeach()
target_link_libraries(example_image_output PRIVATE clshade_io)
target_link_libraries(example_threads PRIVATE Threads::Threads)
