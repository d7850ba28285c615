# A minimal outside project that uses clshade the way a user would, built by
# tests/install_consumer_test.cmake:
#   default:                    find_package(clshade CONFIG REQUIRED) (set CMAKE_PREFIX_PATH)
#   -DCONSUMER_VIA_SUBDIRECTORY=ON -DCLSHADE_SOURCE_DIR=<clshade source>: add_subdirectory
cmake_minimum_required(VERSION 3.25)
project(clshade_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

option(CONSUMER_VIA_SUBDIRECTORY "Use add_subdirectory(CLSHADE_SOURCE_DIR) instead of find_package" OFF)
set(CLSHADE_SOURCE_DIR "" CACHE PATH "clshade source tree (CONSUMER_VIA_SUBDIRECTORY only)")

if(CONSUMER_VIA_SUBDIRECTORY)
  if(NOT EXISTS "${CLSHADE_SOURCE_DIR}/CMakeLists.txt")
    message(FATAL_ERROR "CONSUMER_VIA_SUBDIRECTORY needs CLSHADE_SOURCE_DIR set to the clshade source tree "
      "(got '${CLSHADE_SOURCE_DIR}')")
  endif()
  set(CLSHADE_BUILD_TESTS OFF)
  set(CLSHADE_BUILD_TOOLS OFF)
  add_subdirectory("${CLSHADE_SOURCE_DIR}" clshade EXCLUDE_FROM_ALL)
else()
  find_package(clshade CONFIG REQUIRED)
  message(STATUS "clshade ${clshade_VERSION} from ${clshade_DIR}")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE clshade::clshade)
target_compile_options(consumer PRIVATE -Wall -Wextra)

# Tells the test script where the executable is, whatever the generator.
file(GENERATE OUTPUT "${CMAKE_BINARY_DIR}/consumer-path-$<CONFIG>.txt" CONTENT "$<TARGET_FILE:consumer>")
