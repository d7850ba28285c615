# clshade-bench: clshade's kernels against peers and the device's roofline (docs/PERFORMANCE.md).
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The bench's own kernels, embedded like the library's (array clshade::embedded::bench_kernels).
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/bench_kernels.hpp peers/naive.cl roofline.cl
  tile_lists.cl driver_floor.cl)
# The Dr.Jit peer's and the Python API row's scripts, which the bench writes out for the Python it
# runs.
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/bench_scripts.hpp peers/drjit_peer.py
  peers/python_api.py)

add_executable(clshade-bench
  main.cpp
  targets.cpp
  options.cpp
  bench_scene.cpp
  cost_model.cpp
  accuracy.cpp
  timing.cpp
  report.cpp
  report_json.cpp
  report_csv.cpp
  report_table.cpp
  roofline.cpp
  modes.cpp
  machine.cpp
  specialisation.cpp
  specialisation_families.cpp
  specialisation_measure.cpp
  specialisation_report.cpp
  driver_floor.cpp
  temporary_caches.cpp
  culling.cpp
  culling_report.cpp
  cull_compare.cpp
  list_build.cpp
  opencl_util.cpp
  python_api.cpp
  peers/host_scene.cpp
  peers/scalar.cpp
  peers/openmp.cpp
  peers/naive_kernel.cpp
  peers/drjit_runner.cpp
  subprocess.cpp
  peers/run.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/bench_kernels.hpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/bench_scripts.hpp)
# The library through its installed interface only (include/clshade): no private header.
target_include_directories(clshade-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(clshade-bench PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_TARGET_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(clshade-bench PRIVATE clshade clshade_io nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX)
target_compile_options(clshade-bench PRIVATE -Wall -Wextra)
# The host peers are built the way someone tuning them for this machine would. -ffast-math only
# compiles openmp.cpp (glibc's vector powf needs it); it is not a link flag, so crtfastmath's
# flush-to-zero does not leak into the reference or the other peers.
set_source_files_properties(peers/scalar.cpp PROPERTIES COMPILE_OPTIONS "-O3;-march=native")
set_source_files_properties(peers/openmp.cpp PROPERTIES COMPILE_OPTIONS
  "-O3;-march=native;-mprefer-vector-width=512;-ffast-math")
install(TARGETS clshade-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Halide peer, where Halide is installed (Debian: libhalide14-0-dev). Without it the bench
# still builds and its Halide rows say that it was not built. Only the library component is
# asked for: by default the package also looks for libpng and libjpeg, which the JIT peer does
# not use. Debian's package loads LLVM's CMake package, whose FFI and terminfo probes compile C,
# so C is enabled first where a C compiler exists.
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER)
  enable_language(C)
  find_package(Halide QUIET COMPONENTS Halide shared)
endif()
if(Halide_FOUND)
  message(STATUS "clshade-bench: Halide ${Halide_VERSION} peer (${Halide_DIR})")
  # A module that the bench loads with a symbol scope of its own (see peers/halide_loader.cpp):
  # Halide's LLVM must not meet PoCL's.
  add_library(clshade-bench-halide MODULE peers/halide_peer.cpp)
  # clshade's headers only (peers.hpp): the module calls nothing in the library.
  target_include_directories(clshade-bench-halide PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    $<TARGET_PROPERTY:clshade,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(clshade-bench-halide PRIVATE Halide::Halide)
  target_compile_options(clshade-bench-halide PRIVATE -Wall -Wextra)
  set_target_properties(clshade-bench-halide PROPERTIES PREFIX "")
  add_dependencies(clshade-bench clshade-bench-halide)
  file(RELATIVE_PATH halide_module_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
    ${CMAKE_INSTALL_FULL_LIBDIR}/clshade/clshade-bench-halide.so)
  target_sources(clshade-bench PRIVATE peers/halide_loader.cpp)
  target_compile_definitions(clshade-bench PRIVATE CLSHADE_BENCH_HAVE_HALIDE
    CLSHADE_BENCH_HALIDE_MODULE="clshade-bench-halide.so"
    CLSHADE_BENCH_HALIDE_MODULE_FROM_BIN="${halide_module_from_bin}")
  target_link_libraries(clshade-bench PRIVATE ${CMAKE_DL_LIBS})
  install(TARGETS clshade-bench-halide LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/clshade)
else()
  message(STATUS "clshade-bench: Halide not found; its peer rows will be skipped")
endif()

# Smoke tests: a tiny run of each mode must print a JSON document with the contract's keys and
# finite errors. No timing is asserted: the machine is shared.
if(CLSHADE_BUILD_TESTS)
  # The top level enables testing only after add_subdirectory(bench); without this the test
  # below would be dropped.
  enable_testing()
  if(Halide_FOUND)
    set(halide_built ON)
  else()
    set(halide_built OFF)
  endif()
  add_test(NAME clshade_bench_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:clshade-bench>
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/smoke.json -DHALIDE=${halide_built}
      -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.cmake)
  set_tests_properties(clshade_bench_smoke PROPERTIES TIMEOUT 600)
  add_test(NAME clshade_bench_specialisation_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:clshade-bench>
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/specialisation_smoke.json
      -DUSER_CACHE=${CMAKE_CURRENT_BINARY_DIR}/specialisation_smoke_user_cache
      -P ${CMAKE_CURRENT_SOURCE_DIR}/specialisation_smoke_test.cmake)
  set_tests_properties(clshade_bench_specialisation_smoke PROPERTIES TIMEOUT 600)
  add_test(NAME clshade_bench_cull_threshold_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:clshade-bench>
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/cull_threshold_smoke.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cull_threshold_smoke_test.cmake)
  set_tests_properties(clshade_bench_cull_threshold_smoke PROPERTIES TIMEOUT 600)
  add_test(NAME clshade_bench_culling_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:clshade-bench>
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/culling_smoke.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/culling_smoke_test.cmake)
  set_tests_properties(clshade_bench_culling_smoke PROPERTIES TIMEOUT 600)
  set_tests_properties(clshade_bench_smoke clshade_bench_specialisation_smoke
    clshade_bench_cull_threshold_smoke clshade_bench_culling_smoke
    PROPERTIES ENVIRONMENT "${CLSHADE_TEST_ENVIRONMENT}")
endif()
