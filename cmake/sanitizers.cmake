# CLSHADE_SANITIZE=address,undefined builds clshade's own targets (the library, the tools, the
# tests, the fuzzers) with AddressSanitizer and UndefinedBehaviorSanitizer. Directory-scoped on
# purpose: a parent project that adds clshade with add_subdirectory keeps its own flags, and the
# dependencies (PoCL, OpenImageIO) stay as Debian built them. scripts/test-sanitizers.sh runs the
# suite this way, with the options and suppressions in tests/sanitizers/.
set(CLSHADE_SANITIZE "" CACHE STRING
  "Sanitizers for clshade's own targets: empty (none), address, undefined or address,undefined")
set_property(CACHE CLSHADE_SANITIZE PROPERTY STRINGS "" address undefined address,undefined)

if(CLSHADE_SANITIZE)
  if(NOT CLSHADE_SANITIZE MATCHES "^(address|undefined|address,undefined|undefined,address)$")
    message(FATAL_ERROR "CLSHADE_SANITIZE=${CLSHADE_SANITIZE}: use address, undefined or "
      "address,undefined")
  endif()
  set(clshade_sanitize_flags -fsanitize=${CLSHADE_SANITIZE} -fno-omit-frame-pointer)
  if(CLSHADE_SANITIZE MATCHES "undefined")
    # A report must fail the test that triggered it, not scroll past in its log.
    list(APPEND clshade_sanitize_flags -fno-sanitize-recover=undefined)
  endif()
  # Line numbers in the reports: line tables (-g1) where the build type has no debug info.
  if(NOT CMAKE_BUILD_TYPE MATCHES "^(Debug|RelWithDebInfo)$")
    list(APPEND clshade_sanitize_flags -g1)
  endif()
  add_compile_options(${clshade_sanitize_flags})
  add_link_options(${clshade_sanitize_flags})
  unset(clshade_sanitize_flags)
endif()

# The libFuzzer targets (fuzz/CMakeLists.txt); they need clang++.
option(CLSHADE_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang++)" OFF)
