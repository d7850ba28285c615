# The examples that docs/API.md and the README quote (tests/docs_test.cpp checks that the quotes
# are these files): every .cpp here, built and run as a test from a directory of its own, so that
# no quoted example can go unbuilt.
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(CLSHADE_EXAMPLES)
foreach(source IN LISTS example_sources)
  get_filename_component(name ${source} NAME_WE)
  list(APPEND CLSHADE_EXAMPLES ${name})
endforeach()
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
