# Shared by the bench smoke tests (bench/*_smoke_test.cmake), included in script mode.

# Runs ${BENCH} with the arguments given, its JSON to ${OUTPUT}; fails naming the run unless it
# exits with 0. Then leaves the document in `doc` in the caller's scope.
function(run_bench_json)
  execute_process(
    COMMAND ${BENCH} ${ARGN}
    OUTPUT_FILE ${OUTPUT}
    ERROR_VARIABLE stderr
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(JOIN " " args ${ARGN})
    message(FATAL_ERROR "clshade-bench ${args} exited with ${rc}:\n${stderr}")
  endif()
  file(READ ${OUTPUT} json)
  set(doc "${json}" PARENT_SCOPE)
endfunction()

# Fails unless the path of keys that follows exists in `json`.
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
