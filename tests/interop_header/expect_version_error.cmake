# cmake -DCXX=<compiler> -DINCLUDE_DIRS=<dir;dir> -DSOURCE=version_check.cpp -P this file
# The header's #error for target versions below OpenCL 1.2, set either way a user sets one;
# and, as the control that makes the failures mean something, a clean compile at 1.2.
set(expected "clshade/opencl_interop.hpp needs CL_TARGET_OPENCL_VERSION 120 or later")
set(includes)
foreach(dir IN LISTS INCLUDE_DIRS)
  list(APPEND includes "-I${dir}")
endforeach()

function(compile define result output)
  execute_process(COMMAND "${CXX}" -std=c++17 -fsyntax-only ${includes} "-D${define}" "${SOURCE}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
  set(${result} "${rc}" PARENT_SCOPE)
  set(${output} "${out}${err}" PARENT_SCOPE)
endfunction()

# The header alone compiles at 1.2, and with no version given at all (the OpenCL headers'
# default, which it sets without their warning).
foreach(define CL_TARGET_OPENCL_VERSION=120 CLSHADE_NO_OPENCL_VERSION_GIVEN)
  compile(${define} rc out)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "the header alone does not compile with -D${define}:\n${out}")
  endif()
  if(out MATCHES "CL_TARGET_OPENCL_VERSION is not defined")
    message(FATAL_ERROR "with -D${define} the OpenCL headers still warn:\n${out}")
  endif()
endforeach()
foreach(define CL_TARGET_OPENCL_VERSION=110 CL_HPP_TARGET_OPENCL_VERSION=110
    CL_TARGET_OPENCL_VERSION=100)
  compile(${define} rc out)
  if(rc STREQUAL "0")
    message(FATAL_ERROR "-D${define} compiled; the header must refuse it")
  endif()
  string(FIND "${out}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "-D${define} failed without the header's message '${expected}':\n${out}")
  endif()
  message(STATUS "-D${define}: refused with the header's #error")
endforeach()
