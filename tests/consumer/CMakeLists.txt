# A minimal outside project that uses clshade the way a user would, built by
# tests/install_consumer_test.cmake:
#   default:                    find_package(clshade CONFIG REQUIRED) (set CMAKE_PREFIX_PATH)
#   -DCONSUMER_VIA_SUBDIRECTORY=ON: add_subdirectory(CLSHADE_SOURCE_DIR)
#   -DCONSUMER_IO=ON:           also io_consumer, against clshade::io (COMPONENTS io); without
#                               it nothing here asks for OpenImageIO
# CLSHADE_SOURCE_DIR is needed in both modes: the README's example is built from it.
cmake_minimum_required(VERSION 3.25)
project(clshade_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

option(CONSUMER_VIA_SUBDIRECTORY "Use add_subdirectory(CLSHADE_SOURCE_DIR) instead of find_package" OFF)
option(CONSUMER_IO "Also build io_consumer, which uses clshade::io" OFF)
set(CLSHADE_SOURCE_DIR "" CACHE PATH "clshade source tree")
if(NOT EXISTS "${CLSHADE_SOURCE_DIR}/examples/quickstart.cpp")
  message(FATAL_ERROR "CLSHADE_SOURCE_DIR must be the clshade source tree (got '${CLSHADE_SOURCE_DIR}')")
endif()

if(CONSUMER_VIA_SUBDIRECTORY)
  set(CLSHADE_BUILD_TESTS OFF)
  set(CLSHADE_BUILD_TOOLS OFF)
  set(CLSHADE_IO ${CONSUMER_IO})
  add_subdirectory("${CLSHADE_SOURCE_DIR}" clshade EXCLUDE_FROM_ALL)
elseif(CONSUMER_IO)
  find_package(clshade CONFIG REQUIRED COMPONENTS io)
else()
  find_package(clshade CONFIG REQUIRED)
endif()
if(NOT CONSUMER_VIA_SUBDIRECTORY)
  message(STATUS "clshade ${clshade_VERSION} from ${clshade_DIR}")
endif()
if(NOT IS_DIRECTORY "${clshade_SCENE_DIR}")
  message(FATAL_ERROR "clshade_SCENE_DIR is not a directory: '${clshade_SCENE_DIR}'")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE clshade::clshade)
target_compile_definitions(consumer PRIVATE CONSUMER_SCENE_DIR="${clshade_SCENE_DIR}")
target_compile_options(consumer PRIVATE -Wall -Wextra)

# The README's example, as a reader would copy it.
add_executable(quickstart "${CLSHADE_SOURCE_DIR}/examples/quickstart.cpp")
target_link_libraries(quickstart PRIVATE clshade::clshade)

set(paths "consumer=$<TARGET_FILE:consumer>\nquickstart=$<TARGET_FILE:quickstart>\n")
if(CONSUMER_IO)
  add_executable(io_consumer io_main.cpp)
  target_link_libraries(io_consumer PRIVATE clshade::io)
  target_compile_options(io_consumer PRIVATE -Wall -Wextra)
  string(APPEND paths "io_consumer=$<TARGET_FILE:io_consumer>\n")
endif()

# Tells the test script where the executables are, whatever the generator.
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/consumer-paths-$<CONFIG>.txt" CONTENT "${paths}")
