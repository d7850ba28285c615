# Script mode: runs clshade-bench --culling tiny with --json and checks the document's shape: the
# culling keys of every row, the unculled figures beside them, and the target's reach.
#   cmake -DBENCH=<clshade-bench> -DOUTPUT=<file.json> -P culling_smoke_test.cmake
# No timing is asserted: the machine is shared.
cmake_minimum_required(VERSION 3.25)
execute_process(
  COMMAND ${BENCH} --culling --image 96x64 --table-image 48x32 --target-lights 256
    --light-counts 64,128 --repetitions 1 --json
  OUTPUT_FILE ${OUTPUT}
  ERROR_VARIABLE stderr
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "clshade-bench --culling exited with ${rc}:\n${stderr}")
endif()
file(READ ${OUTPUT} doc)

function(require_key json)
  string(JSON value ERROR_VARIABLE err GET "${json}" ${ARGN})
  if(err)
    message(FATAL_ERROR "missing key ${ARGN}: ${err}")
  endif()
endfunction()

# Fails unless `key` of `json` (named `name` in messages) has one of the JSON types that follow.
function(require_type json name key)
  string(JSON type ERROR_VARIABLE err TYPE "${json}" ${key})
  if(err)
    message(FATAL_ERROR "${name}: missing key ${key}")
  endif()
  if(NOT type IN_LIST ARGN)
    message(FATAL_ERROR "${name}: ${key} is ${type}, expected ${ARGN}")
  endif()
endfunction()

foreach(key device driver cpu_model command_line repetitions modes rates errors target table
    targets results load_average_start load_average_end)
  require_key("${doc}" ${key})
endforeach()
string(JSON mode GET "${doc}" mode)
if(NOT mode STREQUAL "culling")
  message(FATAL_ERROR "mode is '${mode}', expected 'culling'")
endif()
string(JSON target GET "${doc}" target)
foreach(key image shaded_samples light_count reached_lights_per_sample reached_lights_min
    reached_lights_max)
  require_type("${target}" target ${key} NUMBER STRING)
endforeach()
string(JSON image GET "${target}" image)
if(NOT image STREQUAL "96x64")
  message(FATAL_ERROR "target image is ${image}, expected 96x64")
endif()
foreach(name culling_target_speedup culling_target_equal_within_precision_bound
    culling_table_within_allowance)
  string(JSON count LENGTH "${doc}" targets)
  math(EXPR last "${count} - 1")
  set(found FALSE)
  foreach(i RANGE ${last})
    string(JSON t GET "${doc}" targets ${i})
    string(JSON tname GET "${t}" name)
    if(tname STREQUAL name)
      set(found TRUE)
      require_type("${t}" ${name} value NUMBER)
      require_type("${t}" ${name} met BOOLEAN)
    endif()
  endforeach()
  if(NOT found)
    message(FATAL_ERROR "no target ${name}")
  endif()
endforeach()

string(JSON count LENGTH "${doc}" results)
math(EXPR last "${count} - 1")
set(target_rows 0)
set(table_rows 0)
foreach(i RANGE ${last})
  string(JSON row GET "${doc}" results ${i})
  string(JSON name GET "${row}" name)
  require_type("${row}" "${name}" error NULL)
  foreach(key cull_threshold sample_lights_per_s kernel_sample_lights_per_s mean_lights_per_sample
      cull_bound cull_tiles cull_seconds_median speedup_vs_unculled kernel_speedup_vs_unculled
      max_abs_diff_vs_unculled diff_allowance_ratio mean_unculled_value kernel_seconds_median
      end_to_end_seconds_median light_count)
    require_type("${row}" "${name}" ${key} NUMBER)
  endforeach()
  require_type("${row}" "${name}" within_cull_allowance BOOLEAN)
  require_type("${row}" "${name}" max_abs_diff_vs_unculled_rgb ARRAY)
  string(JSON unculled GET "${row}" unculled)
  require_type("${unculled}" "${name} unculled" cull_threshold NULL)
  foreach(key sample_lights_per_s kernel_sample_lights_per_s mean_lights_per_sample
      kernel_seconds_median end_to_end_seconds_median)
    require_type("${unculled}" "${name} unculled" ${key} NUMBER)
  endforeach()
  string(JSON part GET "${row}" part)
  string(JSON light_set GET "${row}" light_set)
  if(light_set STREQUAL "ranged")
    require_type("${row}" "${name}" reached_lights_per_sample NUMBER)
  else()
    require_type("${row}" "${name}" reached_lights_per_sample NULL)
  endif()
  if(part STREQUAL "target")
    math(EXPR target_rows "${target_rows} + 1")
    string(JSON t GET "${row}" cull_threshold)
    if(NOT t EQUAL 0)
      message(FATAL_ERROR "${name}: the target is culled at ${t}, expected 0")
    endif()
  elseif(part STREQUAL "table")
    math(EXPR table_rows "${table_rows} + 1")
  else()
    message(FATAL_ERROR "${name}: part '${part}'")
  endif()
endforeach()
# The target's one row; the table's 2 counts x 5 thresholds, and the ranged set at T = 0 and
# the same 5.
if(NOT target_rows EQUAL 1 OR NOT table_rows EQUAL 16)
  message(FATAL_ERROR "${target_rows} target and ${table_rows} table rows, expected 1 and 16")
endif()
message(STATUS "clshade-bench --culling JSON: ${count} rows")
