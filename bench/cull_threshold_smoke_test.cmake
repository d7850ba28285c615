# Script mode: runs clshade-bench --cull-threshold small with --json and checks that every
# clshade row carries the culling keys and its unculled twin, and that bad thresholds are usage
# errors.
#   cmake -DBENCH=<clshade-bench> -DOUTPUT=<file.json> -P cull_threshold_smoke_test.cmake
# No timing is asserted: the machine is shared.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/smoke_common.cmake)
foreach(bad -1 nan inf 1e999 "" 0.5x)
  execute_process(COMMAND ${BENCH} --cull-threshold "${bad}" --samples 64 --no-peers
    OUTPUT_QUIET ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "--cull-threshold '${bad}' exited with ${rc}, expected 2 (usage)")
  endif()
endforeach()
execute_process(COMMAND ${BENCH} --cull-threshold 0 --specialisation OUTPUT_QUIET ERROR_QUIET
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "--cull-threshold with --specialisation exited with ${rc}, expected 2")
endif()

run_bench_json(--samples 4096 --repetitions 1 --warmup 0 --lights point=2,spot=1
  --precision precise,fast --cull-threshold 0.0009765625 --no-peers --json)

require_type("${doc}" document cull_threshold NUMBER)
string(JSON count LENGTH "${doc}" results)
math(EXPR last "${count} - 1")
set(culled 0)
foreach(i RANGE ${last})
  string(JSON row GET "${doc}" results ${i})
  string(JSON name GET "${row}" name)
  string(JSON kind GET "${row}" kind)
  require_type("${row}" "${name}" unculled OBJECT)
  if(NOT kind STREQUAL "clshade")
    require_type("${row}" "${name}" cull_threshold NULL)
    continue()
  endif()
  math(EXPR culled "${culled} + 1")
  string(JSON t GET "${row}" cull_threshold)
  if(NOT t EQUAL 0.0009765625)
    message(FATAL_ERROR "${name}: cull_threshold ${t}, expected 0.0009765625")
  endif()
  foreach(key sample_lights_per_s kernel_sample_lights_per_s mean_lights_per_sample cull_bound
      speedup_vs_unculled max_abs_diff_vs_unculled diff_allowance_ratio end_to_end_seconds_median
      kernel_seconds_median)
    require_type("${row}" "${name}" ${key} NUMBER)
  endforeach()
  string(JSON unculled GET "${row}" unculled)
  require_type("${unculled}" "${name} unculled" cull_threshold NULL)
  foreach(key sample_lights_per_s kernel_sample_lights_per_s end_to_end_seconds_median)
    require_type("${unculled}" "${name} unculled" ${key} NUMBER)
  endforeach()
endforeach()
# precise and fast, each in both kernel shapes.
if(NOT culled EQUAL 4)
  message(FATAL_ERROR "${culled} culled clshade rows, expected 4")
endif()
message(STATUS "clshade-bench --cull-threshold JSON: ${culled} culled rows")
