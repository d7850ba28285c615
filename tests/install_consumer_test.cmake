# Builds and runs tests/consumer against clshade, as an outside project would:
#   cmake -DMODE=install -DCLSHADE_SOURCE_DIR=<src> -DCLSHADE_BINARY_DIR=<built tree>
#         -DSCRATCH_DIR=<dir> -P install_consumer_test.cmake
#     installs <built tree> into <dir>/prefix, then the consumer uses find_package(clshade): once
#     for the core alone, with OpenImageIO made unfindable, and once with COMPONENTS io.
#   cmake -DMODE=subdirectory -DCLSHADE_SOURCE_DIR=<src> -DSCRATCH_DIR=<dir> -P ...
#     the consumer uses add_subdirectory(<src>) (tests and tools off): the core alone configures
#     with OpenImageIO unfindable, and a build with clshade::io builds and runs every consumer.
# Either way the executables run from a directory of their own, outside both trees, and the core
# consumers must not need OpenImageIO at run time (the io consumer must, which shows the check
# sees it).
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
set(core_build "${SCRATCH_DIR}/consumer-core")
set(io_build "${SCRATCH_DIR}/consumer-io")
set(run_dir "${SCRATCH_DIR}/run")
# Only what this script creates is removed, so a stale install cannot satisfy the test.
file(REMOVE_RECURSE "${prefix}" "${core_build}" "${io_build}" "${run_dir}")
file(MAKE_DIRECTORY "${SCRATCH_DIR}" "${run_dir}")

# run(<step name> <command...>): runs the command, output shown, and fails on a non-zero status.
function(run step)
  message(STATUS "[${MODE}] ${step}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc TIMEOUT 1200)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "[${MODE}] ${step} failed (${rc}): ${ARGN}")
  endif()
endfunction()

# Runs an executable from run_dir, where no scene file or source tree is at hand.
function(run_elsewhere name exe)
  message(STATUS "[${MODE}] run ${name} in ${run_dir}")
  execute_process(COMMAND "${exe}" WORKING_DIRECTORY "${run_dir}" RESULT_VARIABLE rc TIMEOUT 600)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "[${MODE}] ${name} failed (${rc}) in ${run_dir}")
  endif()
endfunction()

# Fails unless `exe` needs (want = TRUE) or does not need (want = FALSE) an OpenImageIO library
# at run time, directly or through another library.
function(check_needs_openimageio exe want)
  file(GET_RUNTIME_DEPENDENCIES EXECUTABLES "${exe}" RESOLVED_DEPENDENCIES_VAR resolved
    UNRESOLVED_DEPENDENCIES_VAR unresolved)
  set(found FALSE)
  foreach(lib IN LISTS resolved unresolved)
    if(lib MATCHES "OpenImageIO")
      set(found TRUE)
    endif()
  endforeach()
  if(NOT found STREQUAL want)
    message(FATAL_ERROR "[${MODE}] ${exe}: needs OpenImageIO: ${found}, expected ${want}; its "
      "libraries: ${resolved} ${unresolved}")
  endif()
endfunction()

# Reads the paths the consumer's configure wrote into variables consumer_<name>.
function(read_paths build)
  set(path_file "${build}/consumer-paths-${CONSUMER_BUILD_TYPE}.txt")
  if(NOT EXISTS "${path_file}")
    message(FATAL_ERROR "[${MODE}] ${path_file} is missing: the consumer's configure did not write it")
  endif()
  file(STRINGS "${path_file}" lines)
  foreach(line IN LISTS lines)
    if(line MATCHES "^([a-z_]+)=(.*)$")
      set(consumer_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}" PARENT_SCOPE)
    endif()
  endforeach()
endfunction()

set(configure_args -S "${CLSHADE_SOURCE_DIR}/tests/consumer"
  "-DCMAKE_BUILD_TYPE=${CONSUMER_BUILD_TYPE}" "-DCLSHADE_SOURCE_DIR=${CLSHADE_SOURCE_DIR}"
  # Find clshade only where this test put it: no package registries.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(CONSUMER_GENERATOR)
  list(APPEND configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(CONSUMER_CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()
# A core consumer must configure with OpenImageIO unfindable: a REQUIRED search for it fails.
set(core_args -DCONSUMER_IO=OFF -DCMAKE_DISABLE_FIND_PACKAGE_OpenImageIO=ON)
set(io_args -DCONSUMER_IO=ON)
cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)

if(MODE STREQUAL "install")
  set(install_args --install "${CLSHADE_BINARY_DIR}" --prefix "${prefix}")
  if(CLSHADE_CONFIG)
    list(APPEND install_args --config "${CLSHADE_CONFIG}")
  endif()
  run("install" "${CMAKE_COMMAND}" ${install_args})

  # The package files, headers and scenes must be in the prefix (lib/ or lib/<multiarch>/).
  file(GLOB_RECURSE configs LIST_DIRECTORIES false "${prefix}/*/cmake/clshade/clshadeConfig.cmake")
  list(LENGTH configs count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "[install] expected one clshadeConfig.cmake under ${prefix}, found ${count}: ${configs}")
  endif()
  get_filename_component(package_dir "${configs}" DIRECTORY)
  foreach(f clshadeConfigVersion.cmake clshadeTargets.cmake clshadeDependencies.cmake
      clshadeIoTargets.cmake clshadeIoDependencies.cmake)
    if(NOT EXISTS "${package_dir}/${f}")
      message(FATAL_ERROR "[install] ${package_dir}/${f} was not installed")
    endif()
  endforeach()
  foreach(f clshade.hpp opencl_interop.hpp image_io.hpp demo.hpp)
    if(NOT EXISTS "${prefix}/include/clshade/${f}")
      message(FATAL_ERROR "[install] ${prefix}/include/clshade/${f} was not installed")
    endif()
  endforeach()
  file(GLOB scenes RELATIVE "${CLSHADE_SOURCE_DIR}/scenes" "${CLSHADE_SOURCE_DIR}/scenes/*.json")
  foreach(f IN LISTS scenes)
    if(NOT EXISTS "${prefix}/share/clshade/scenes/${f}")
      message(FATAL_ERROR "[install] ${prefix}/share/clshade/scenes/${f} was not installed")
    endif()
  endforeach()

  set(find_args "-DCMAKE_PREFIX_PATH=${prefix}")
  run("configure the core consumer (find_package, no OpenImageIO)" "${CMAKE_COMMAND}"
    ${configure_args} -B "${core_build}" ${core_args} ${find_args})
  # find_package must have used the installed package, not another copy on the machine.
  file(STRINGS "${core_build}/CMakeCache.txt" found REGEX "^clshade_DIR:")
  string(REGEX REPLACE "^clshade_DIR:[A-Z]+=" "" found "${found}")
  if(NOT found STREQUAL package_dir)
    message(FATAL_ERROR "[install] the consumer found clshade in '${found}', not in ${package_dir}")
  endif()
  run("build the core consumer" "${CMAKE_COMMAND}" --build "${core_build}" --config
    "${CONSUMER_BUILD_TYPE}" --parallel ${cores})
  read_paths("${core_build}")
  run_elsewhere(consumer "${consumer_consumer}")
  run_elsewhere(quickstart "${consumer_quickstart}")
  check_needs_openimageio("${consumer_consumer}" FALSE)
  check_needs_openimageio("${consumer_quickstart}" FALSE)

  run("configure the io consumer (find_package COMPONENTS io)" "${CMAKE_COMMAND}"
    ${configure_args} -B "${io_build}" ${io_args} ${find_args})
else()
  run("configure the core consumer (add_subdirectory, no OpenImageIO)" "${CMAKE_COMMAND}"
    ${configure_args} -B "${core_build}" ${core_args} -DCONSUMER_VIA_SUBDIRECTORY=ON)
  run("configure the io consumer (add_subdirectory)" "${CMAKE_COMMAND}"
    ${configure_args} -B "${io_build}" ${io_args} -DCONSUMER_VIA_SUBDIRECTORY=ON)
endif()

run("build the io consumer" "${CMAKE_COMMAND}" --build "${io_build}" --config
  "${CONSUMER_BUILD_TYPE}" --parallel ${cores})
read_paths("${io_build}")
if(MODE STREQUAL "subdirectory")
  run_elsewhere(consumer "${consumer_consumer}")
  run_elsewhere(quickstart "${consumer_quickstart}")
  check_needs_openimageio("${consumer_consumer}" FALSE)
  check_needs_openimageio("${consumer_quickstart}" FALSE)
endif()
run_elsewhere(io_consumer "${consumer_io_consumer}")
check_needs_openimageio("${consumer_io_consumer}" TRUE)
foreach(f gbuffer.exr render.png render.exr)
  if(NOT EXISTS "${run_dir}/${f}")
    message(FATAL_ERROR "[${MODE}] io_consumer did not write ${run_dir}/${f}")
  endif()
endforeach()
message(STATUS "[${MODE}] passed")
