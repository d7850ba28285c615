# libFuzzer targets for the two loaders that read untrusted files (CLSHADE_FUZZ=ON, clang++).
# scripts/fuzz.sh builds and runs them; fuzz/corpus/ holds their seed inputs.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLSHADE_FUZZ needs clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
    "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# libFuzzer steers by the coverage of the code under test, so the library gets the coverage
# instrumentation too; fuzzer-no-link leaves libFuzzer's main() to the fuzz targets. The loaders
# are fuzzed under ASan and UBSan whether or not CLSHADE_SANITIZE already asks for them.
set(clshade_fuzz_sanitizers address,undefined)
foreach(library clshade clshade_io)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,${clshade_fuzz_sanitizers}
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endforeach()

foreach(name scene_json_fuzzer gbuffer_exr_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE clshade clshade_io)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${clshade_fuzz_sanitizers}
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wall -Wextra)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${clshade_fuzz_sanitizers})
endforeach()

# Writes fuzz/corpus/gbuffer_exr/ (checked in; rerun it after changing the writer or the format).
add_executable(make_gbuffer_corpus make_gbuffer_corpus.cpp)
target_link_libraries(make_gbuffer_corpus PRIVATE clshade clshade_io OpenImageIO::OpenImageIO)
target_link_options(make_gbuffer_corpus PRIVATE -fsanitize=${clshade_fuzz_sanitizers})
