cmake_minimum_required(VERSION 3.25)
project(clshade VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Only as the top-level project: a parent project's build type is its own business.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLSHADE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(CLSHADE_BUILD_TOOLS "Build the clshade and clshade-bench tools" ${PROJECT_IS_TOP_LEVEL})
# The bench is a tool like the CLI, with its own smoke tests; a build that only checks the
# library (the sanitizer build, scripts/test-sanitizers.sh) can leave it out.
option(CLSHADE_BUILD_BENCH "Build clshade-bench (with CLSHADE_BUILD_TOOLS)" ON)
option(CLSHADE_IO "Build clshade::io: G-buffers and images on disk and the demo geometry (needs OpenImageIO)" ON)
# The Python extension module (python/); pyproject.toml turns it on for `pip install .`.
option(CLSHADE_BUILD_PYTHON "Build the Python module clshade._core" OFF)

include(GNUInstallDirs)
include(cmake/embed.cmake)
include(cmake/sanitizers.cmake)
if(NOT CLSHADE_IO AND (CLSHADE_BUILD_TESTS OR CLSHADE_BUILD_TOOLS OR CLSHADE_FUZZ))
  message(FATAL_ERROR "the tests, the tools and the fuzzers read and write images: they need "
    "CLSHADE_IO=ON (or turn them off: -DCLSHADE_BUILD_TESTS=OFF -DCLSHADE_BUILD_TOOLS=OFF)")
endif()

include(cmake/clshadeDependencies.cmake)
if(CLSHADE_IO)
  include(cmake/clshadeIoDependencies.cmake)
  if(NOT OpenImageIO_FOUND)
    message(FATAL_ERROR "OpenImageIO was not found; clshade::io needs it (Debian: apt-get install "
      "libopenimageio-dev), or configure with -DCLSHADE_IO=OFF for the core library alone")
  endif()
endif()

# Kernels are real .cl files; they are embedded as raw strings at build time so the
# library needs no files at run time. Order matters: later files use earlier ones.
set(CLSHADE_KERNEL_SOURCES
  kernels/layout.h
  kernels/lanes.h
  kernels/estimates.cl
  kernels/math_precise.cl
  kernels/math_fast.cl
  kernels/half.cl
  kernels/model.cl
  kernels/samples.cl
  kernels/shade.cl
  kernels/shade_general.cl
  kernels/validate_samples.cl)
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_kernels.hpp ${CLSHADE_KERNEL_SOURCES})

set(CLSHADE_SCENE_SOURCES scenes/default.json scenes/many-lights.json)
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_scenes.hpp ${CLSHADE_SCENE_SOURCES})

add_library(clshade
  host/lib/errors.cpp
  host/lib/scene.cpp
  host/lib/scene_json.cpp
  host/lib/json_text.cpp
  host/lib/samples.cpp
  host/lib/device.cpp
  host/lib/program_cache.cpp
  host/lib/disk_cache.cpp
  host/lib/pocl_bundle.cpp
  host/lib/cull.cpp
  host/lib/tile_order.cpp
  host/lib/light_model.cpp
  host/lib/plan.cpp
  host/lib/pack.cpp
  host/lib/power_fit.cpp
  host/lib/validate.cpp
  host/lib/stage.cpp
  host/lib/half_convert.cpp
  host/lib/dispatch.cpp
  host/lib/shade_path.cpp
  host/lib/cull_path.cpp
  host/lib/light_lists.cpp
  host/lib/shader.cpp
  host/lib/interop.cpp
  host/lib/background.cpp
  host/lib/helper_process.cpp
  host/lib/builder_setting.cpp
  host/lib/build_priority.cpp
  host/lib/enums.cpp
  host/lib/reference.cpp
  host/lib/embedded.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_kernels.hpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_scenes.hpp)
add_library(clshade::clshade ALIAS clshade)
target_include_directories(clshade
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
target_compile_definitions(clshade PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
  CL_TARGET_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
# OpenCL is public because opencl_interop.hpp exposes cl_mem; the other dependencies stay private.
target_link_libraries(clshade PUBLIC OpenCL::OpenCL PRIVATE nlohmann_json::nlohmann_json glm::glm
  Threads::Threads)
target_compile_options(clshade PRIVATE -Wall -Wextra)
set_target_properties(clshade PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The helper that builds programs in the background (host/lib/background.hpp): always built and
# installed with the library, which looks for it where an install puts it, then in this tree.
add_executable(clshade-builder host/builder/main.cpp)
target_include_directories(clshade-builder PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/host/lib
  ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
target_compile_definitions(clshade-builder PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_TARGET_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(clshade-builder PRIVATE clshade)
target_compile_options(clshade-builder PRIVATE -Wall -Wextra)
set_target_properties(clshade-builder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
install(TARGETS clshade-builder RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/clshade)
target_compile_definitions(clshade PRIVATE
  CLSHADE_BUILDER_INSTALLED="${CMAKE_INSTALL_FULL_LIBEXECDIR}/clshade/clshade-builder"
  CLSHADE_BUILDER_BUILD_TREE="${CMAKE_CURRENT_BINARY_DIR}/clshade-builder")

# clshade::io: what reads and writes files through OpenImageIO (include/clshade/image_io.hpp) and
# the demo geometry (include/clshade/demo.hpp), so that the core needs no image library.
if(CLSHADE_IO)
  add_library(clshade_io
    host/io/atomic_write.cpp
    host/io/gbuffer_exr.cpp
    host/io/image_io.cpp
    host/io/demo_gbuffer.cpp)
  add_library(clshade::io ALIAS clshade_io)
  target_link_libraries(clshade_io PUBLIC clshade PRIVATE OpenImageIO::OpenImageIO)
  target_compile_options(clshade_io PRIVATE -Wall -Wextra)
  set_target_properties(clshade_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
endif()

# The scenes' JSON, for add_subdirectory users (the installed package sets it too).
if(NOT PROJECT_IS_TOP_LEVEL)
  set(clshade_SCENE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenes PARENT_SCOPE)
endif()

# Before any add_subdirectory that registers tests (bench/ has a smoke test).
if(CLSHADE_BUILD_TESTS)
  enable_testing()
  # The program caches the tests use, in the build tree unless another build's is named: the
  # sanitizer build shares the Release build's, whose kernels are the same text.
  set(CLSHADE_TEST_CACHE_ROOT ${CMAKE_BINARY_DIR}/tests/cache CACHE PATH
    "Program caches (clshade's and PoCL's) for the tests")
  # Every test runs with these: its caches, and each call's kernel fixed (no background builds,
  # host/lib/background.hpp), unless the test says otherwise.
  set(CLSHADE_TEST_ENVIRONMENT "CLSHADE_CACHE_DIR=${CLSHADE_TEST_CACHE_ROOT}/clshade"
    "POCL_CACHE_DIR=${CLSHADE_TEST_CACHE_ROOT}/pocl" "CLSHADE_BUILDER=wait")
endif()

if(CLSHADE_BUILD_TOOLS)
  add_executable(clshade-cli host/cli/main.cpp host/cli/args.cpp host/cli/render.cpp host/cli/shade.cpp
    host/cli/devices.cpp host/cli/warm.cpp)
  set_target_properties(clshade-cli PROPERTIES OUTPUT_NAME clshade)
  target_link_libraries(clshade-cli PRIVATE clshade clshade_io)
  target_compile_options(clshade-cli PRIVATE -Wall -Wextra)
  install(TARGETS clshade-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(CLSHADE_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()

# Package: find_package(clshade CONFIG REQUIRED) then link clshade::clshade; with COMPONENTS io,
# clshade::io too (cmake/clshadeConfig.cmake.in).
include(CMakePackageConfigHelpers)
set(CLSHADE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/clshade)
set(CLSHADE_INSTALL_SCENEDIR ${CMAKE_INSTALL_DATADIR}/clshade/scenes)
install(TARGETS clshade EXPORT clshadeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT clshadeTargets NAMESPACE clshade:: DESTINATION ${CLSHADE_INSTALL_CMAKEDIR})
if(CLSHADE_IO)
  install(TARGETS clshade_io EXPORT clshadeIoTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT clshadeIoTargets NAMESPACE clshade:: DESTINATION ${CLSHADE_INSTALL_CMAKEDIR})
  install(DIRECTORY include/clshade DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  install(DIRECTORY include/clshade DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    PATTERN image_io.hpp EXCLUDE PATTERN demo.hpp EXCLUDE)
endif()
install(FILES ${CLSHADE_SCENE_SOURCES} DESTINATION ${CLSHADE_INSTALL_SCENEDIR})
configure_package_config_file(cmake/clshadeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfig.cmake
  INSTALL_DESTINATION ${CLSHADE_INSTALL_CMAKEDIR}
  PATH_VARS CLSHADE_INSTALL_SCENEDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clshadeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfigVersion.cmake
  cmake/clshadeDependencies.cmake cmake/clshadeIoDependencies.cmake
  DESTINATION ${CLSHADE_INSTALL_CMAKEDIR})

if(CLSHADE_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(CLSHADE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(CLSHADE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
