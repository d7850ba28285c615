#!/usr/bin/env bash
# Builds clshade, its tools and its tests with AddressSanitizer and UndefinedBehaviorSanitizer,
# then runs the test suite under them: a memory error, undefined behaviour or a leak in clshade's
# code fails the test that hit it. Build directory: build-asan/ at the repository root, or
# $CLSHADE_ASAN_BUILD_DIR. Arguments go to ctest, e.g. ./scripts/test-sanitizers.sh -R SceneJson
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CLSHADE_ASAN_BUILD_DIR:-$repo/build-asan}
supp=$repo/tests/sanitizers

"$repo/scripts/install-deps.sh"

# Exported before the build too: test discovery runs the instrumented test binary.
# halt_on_error: the first report ends the process with a failure, also in the tool the CLI
# tests run. The suppressions cover only the uninstrumented OpenCL driver stack (see the file).
# intercept_tls_get_addr=0: GCC 12's sanitizer runtime takes a dynamic TLS block that happens to
# start 16 bytes into a page for a pre-2.25 glibc header and reads the words before it; PoCL's
# LLVM allocates such blocks, and the leak check at exit then died in its tracer ("Tracer caught
# signal 11") about once in eight cold runs of example_device_interop, with no leak found. With
# the interceptor off, 0 of 30 cold runs failed.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1
ASAN_OPTIONS+=:intercept_tls_get_addr=0
export LSAN_OPTIONS=suppressions=$supp/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp
if [[ -z ${ASAN_SYMBOLIZER_PATH:-} ]] && command -v llvm-symbolizer-14 >/dev/null 2>&1; then
  export ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer-14)
fi

# -O1 and line tables only (-g1): most of the build's time went to optimising the tests and
# writing their debug information, and reports need only file:line. The kernels run in the
# uninstrumented driver either way.
# The program caches of the Release build (scripts/test.sh): the kernels are the same text, so
# what that run compiled is not compiled again here.
# No bench: it is measurement code around the library's public calls, and its smoke tests run in
# the Release suite; under the sanitizers its build and its runs cost CI minutes and check
# nothing of the library that the suite does not.
release_build_dir=${CLSHADE_BUILD_DIR:-$repo/build}
cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DCLSHADE_SANITIZE=address,undefined -DCLSHADE_BUILD_BENCH=OFF \
  "-DCLSHADE_TEST_CACHE_ROOT=$release_build_dir/tests/cache"
cmake --build "$build_dir" --parallel "$(nproc)"

# The consumer tests build an outside, uninstrumented project against this instrumented
# library, which cannot link; the Release suite (scripts/test.sh) runs them.
# The suites parameterised by precision mode and kernel shape (one ctest entry per mode) run
# here in three modes that between them take every host path of a call: reference_scalar
# (double outputs, the scalar shape's staging), precise_vector_half (half conversions) and
# fast_vector. The other modes differ only in the kernel, which runs in the uninstrumented
# driver, so under the sanitizers they would repeat the same host code with other numbers;
# the Release suite runs every mode.
other_modes='reference_vector|precise_vector|precise_scalar|fast_scalar|precise_scalar_half'
other_modes+='|fast_vector_half|fast_scalar_half|precise_vector4|[a-z_]+_generic'
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j "$(nproc)" \
  -E "^(install_consumer|subdirectory_consumer)\$|^(AllModes|AllPrecisions|FloatModes)/[^/]+/($other_modes)\$" \
  "$@"
