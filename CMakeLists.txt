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
# The Python extension module (python/); pyproject.toml turns it on for `pip install .`.
option(CLSHADE_BUILD_PYTHON "Build the Python module clshade._core" OFF)

include(GNUInstallDirs)
include(cmake/embed.cmake)
include(cmake/sanitizers.cmake)

include(cmake/clshadeDependencies.cmake)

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
  kernels/shade.cl)
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_kernels.hpp ${CLSHADE_KERNEL_SOURCES})

set(CLSHADE_SCENE_SOURCES scenes/default.json scenes/many-lights.json)
clshade_embed(${CMAKE_CURRENT_BINARY_DIR}/generated/clshade_scenes.hpp ${CLSHADE_SCENE_SOURCES})

add_library(clshade
  host/lib/errors.cpp
  host/lib/scene.cpp
  host/lib/scene_json.cpp
  host/lib/samples.cpp
  host/lib/device.cpp
  host/lib/program_cache.cpp
  host/lib/disk_cache.cpp
  host/lib/cull.cpp
  host/lib/light_model.cpp
  host/lib/plan.cpp
  host/lib/pack.cpp
  host/lib/validate.cpp
  host/lib/stage.cpp
  host/lib/dispatch.cpp
  host/lib/shade_path.cpp
  host/lib/cull_path.cpp
  host/lib/shader.cpp
  host/lib/interop.cpp
  host/lib/enums.cpp
  host/lib/reference.cpp
  host/lib/gbuffer_exr.cpp
  host/lib/image_io.cpp
  host/lib/embedded.cpp
  host/lib/demo_gbuffer.cpp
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
target_link_libraries(clshade PUBLIC OpenCL::OpenCL PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json glm::glm
  Threads::Threads)
target_compile_options(clshade PRIVATE -Wall -Wextra)
set_target_properties(clshade PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Before any add_subdirectory that registers tests (bench/ has a smoke test).
if(CLSHADE_BUILD_TESTS)
  enable_testing()
endif()

if(CLSHADE_BUILD_TOOLS)
  add_executable(clshade-cli host/cli/main.cpp host/cli/args.cpp host/cli/render.cpp host/cli/shade.cpp
    host/cli/devices.cpp host/cli/warm.cpp)
  set_target_properties(clshade-cli PROPERTIES OUTPUT_NAME clshade)
  target_link_libraries(clshade-cli PRIVATE clshade)
  target_compile_options(clshade-cli PRIVATE -Wall -Wextra)
  install(TARGETS clshade-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_subdirectory(bench)
endif()

# Package: find_package(clshade CONFIG REQUIRED) then link clshade::clshade.
include(CMakePackageConfigHelpers)
install(TARGETS clshade EXPORT clshadeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/clshade DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT clshadeTargets NAMESPACE clshade:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clshade)
configure_package_config_file(cmake/clshadeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clshade)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clshadeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/clshadeConfigVersion.cmake
  cmake/clshadeDependencies.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clshade)

if(CLSHADE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CLSHADE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(CLSHADE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
