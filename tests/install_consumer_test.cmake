# Builds and runs tests/consumer against clshade, as an outside project would:
#   cmake -DMODE=install -DCLSHADE_SOURCE_DIR=<src> -DCLSHADE_BINARY_DIR=<built tree>
#         -DSCRATCH_DIR=<dir> -P install_consumer_test.cmake
#     installs <built tree> into <dir>/prefix, then the consumer uses find_package(clshade).
#   cmake -DMODE=subdirectory -DCLSHADE_SOURCE_DIR=<src> -DSCRATCH_DIR=<dir> -P ...
#     the consumer uses add_subdirectory(<src>) (tests and tools off).
# Optional: CONSUMER_GENERATOR, CONSUMER_CXX_COMPILER, CONSUMER_BUILD_TYPE (default Release),
# CLSHADE_CONFIG (the configuration to install, for multi-config generators).
# Any failing step ends the script with FATAL_ERROR (a non-zero exit status).
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED MODE)
  set(MODE install)
endif()
if(NOT MODE MATCHES "^(install|subdirectory)$")
  message(FATAL_ERROR "MODE must be install or subdirectory, not '${MODE}'")
endif()
foreach(var CLSHADE_SOURCE_DIR SCRATCH_DIR)
  if(NOT ${var})
    message(FATAL_ERROR "${var} is not set")
  endif()
endforeach()
if(MODE STREQUAL "install" AND NOT CLSHADE_BINARY_DIR)
  message(FATAL_ERROR "CLSHADE_BINARY_DIR is not set (needed for MODE=install)")
endif()
if(NOT EXISTS "${CLSHADE_SOURCE_DIR}/tests/consumer/CMakeLists.txt")
  message(FATAL_ERROR "${CLSHADE_SOURCE_DIR} is not the clshade source tree (no tests/consumer)")
endif()
if(NOT CONSUMER_BUILD_TYPE)
  set(CONSUMER_BUILD_TYPE Release)
endif()

set(prefix "${SCRATCH_DIR}/prefix")
set(consumer_build "${SCRATCH_DIR}/consumer-build")
# Only what this script creates is removed, so a stale install cannot satisfy the test.
file(REMOVE_RECURSE "${prefix}" "${consumer_build}")
file(MAKE_DIRECTORY "${SCRATCH_DIR}")

# run(<step name> <command...>): runs the command, output shown, and fails on a non-zero status.
function(run step)
  message(STATUS "[${MODE}] ${step}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc TIMEOUT 1200)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "[${MODE}] ${step} failed (${rc}): ${ARGN}")
  endif()
endfunction()

set(configure_args -S "${CLSHADE_SOURCE_DIR}/tests/consumer" -B "${consumer_build}"
  "-DCMAKE_BUILD_TYPE=${CONSUMER_BUILD_TYPE}"
  # Find clshade only where this test put it: no package registries.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(CONSUMER_GENERATOR)
  list(APPEND configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(CONSUMER_CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()

if(MODE STREQUAL "install")
  set(install_args --install "${CLSHADE_BINARY_DIR}" --prefix "${prefix}")
  if(CLSHADE_CONFIG)
    list(APPEND install_args --config "${CLSHADE_CONFIG}")
  endif()
  run("install" "${CMAKE_COMMAND}" ${install_args})

  # The package files and headers must be in the prefix (lib/ or lib/<multiarch>/).
  file(GLOB_RECURSE configs LIST_DIRECTORIES false "${prefix}/*/cmake/clshade/clshadeConfig.cmake")
  list(LENGTH configs count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "[install] expected one clshadeConfig.cmake under ${prefix}, found ${count}: ${configs}")
  endif()
  get_filename_component(package_dir "${configs}" DIRECTORY)
  foreach(f clshadeConfigVersion.cmake clshadeTargets.cmake clshadeDependencies.cmake)
    if(NOT EXISTS "${package_dir}/${f}")
      message(FATAL_ERROR "[install] ${package_dir}/${f} was not installed")
    endif()
  endforeach()
  if(NOT EXISTS "${prefix}/include/clshade/clshade.hpp")
    message(FATAL_ERROR "[install] ${prefix}/include/clshade/clshade.hpp was not installed")
  endif()

  run("configure consumer (find_package)" "${CMAKE_COMMAND}" ${configure_args} "-DCMAKE_PREFIX_PATH=${prefix}")

  # find_package must have used the installed package, not another copy on the machine.
  file(STRINGS "${consumer_build}/CMakeCache.txt" found REGEX "^clshade_DIR:")
  string(REGEX REPLACE "^clshade_DIR:[A-Z]+=" "" found "${found}")
  if(NOT found STREQUAL package_dir)
    message(FATAL_ERROR "[install] the consumer found clshade in '${found}', not in ${package_dir}")
  endif()
else()
  run("configure consumer (add_subdirectory)" "${CMAKE_COMMAND}" ${configure_args}
    -DCONSUMER_VIA_SUBDIRECTORY=ON "-DCLSHADE_SOURCE_DIR=${CLSHADE_SOURCE_DIR}")
endif()

cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)
run("build consumer" "${CMAKE_COMMAND}" --build "${consumer_build}" --config "${CONSUMER_BUILD_TYPE}"
  --parallel ${cores})

set(path_file "${consumer_build}/consumer-path-${CONSUMER_BUILD_TYPE}.txt")
if(NOT EXISTS "${path_file}")
  message(FATAL_ERROR "[${MODE}] ${path_file} is missing: the consumer's configure did not write it")
endif()
file(READ "${path_file}" consumer)
run("run consumer" "${consumer}")
message(STATUS "[${MODE}] passed")
