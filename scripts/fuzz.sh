#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang++ under ASan and UBSan, then runs each on a copy
# of its seed corpus (fuzz/corpus/) for $CLSHADE_FUZZ_SECONDS seconds (default 30), both at
# once. Fails on any crash, sanitizer report, leak, uncaught exception, timeout or out-of-memory;
# the input that caused it is kept under <build>/fuzz-run/<fuzzer>/artifacts/ and its log
# printed. Build directory: build-fuzz/ at the repository root, or $CLSHADE_FUZZ_BUILD_DIR.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CLSHADE_FUZZ_BUILD_DIR:-$repo/build-fuzz}
seconds=${CLSHADE_FUZZ_SECONDS:-30}

die() { echo "fuzz.sh: $*" >&2; exit 1; }

"$repo/scripts/install-deps.sh"

cxx=$(command -v clang++ || command -v clang++-14 || true)
[[ -n $cxx ]] || die "clang++ not found (Debian package clang)"

# The fuzzers need only the library: no tests, no tools.
cmake -S "$repo" -B "$build_dir" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DCLSHADE_FUZZ=ON -DCLSHADE_BUILD_TESTS=OFF -DCLSHADE_BUILD_TOOLS=OFF
cmake --build "$build_dir" --parallel "$(nproc)" --target scene_json_fuzzer gbuffer_exr_fuzzer

# A small quarantine: the G-buffer fuzzer frees large buffers at a high rate, and freed memory
# held in quarantine counts against libFuzzer's RSS limit.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:quarantine_size_mb=64
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
if [[ -z ${ASAN_SYMBOLIZER_PATH:-} ]] && command -v llvm-symbolizer-14 >/dev/null 2>&1; then
  export ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer-14)
fi

run_fuzzer() {
  local name=$1 seeds=$2 dict=$3
  local work=$build_dir/fuzz-run/$name
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts" "$work/tmp"
  cp "$seeds"/* "$work/corpus/"
  # -timeout: one input taking 10 s is a hang. The corpus copy collects what the run finds.
  TMPDIR=$work/tmp "$build_dir/fuzz/$name" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
    -dict="$dict" "$work/corpus" >"$work/log" 2>&1
}

declare -A pids
run_fuzzer scene_json_fuzzer "$repo/fuzz/corpus/scene_json" "$repo/fuzz/scene_json.dict" &
pids[scene_json_fuzzer]=$!
run_fuzzer gbuffer_exr_fuzzer "$repo/fuzz/corpus/gbuffer_exr" "$repo/fuzz/gbuffer_exr.dict" &
pids[gbuffer_exr_fuzzer]=$!

failed=0
for name in scene_json_fuzzer gbuffer_exr_fuzzer; do
  work=$build_dir/fuzz-run/$name
  status=0
  wait "${pids[$name]}" || status=$?
  artifacts=$(find "$work/artifacts" -type f | head -n 5)
  if (( status != 0 )) || [[ -n $artifacts ]]; then
    failed=1
    echo "fuzz.sh: $name failed (exit status $status); its log ends:" >&2
    tail -n 60 "$work/log" >&2
    for a in $artifacts; do
      # In base64 too: CI's build directory does not outlive the run.
      echo "fuzz.sh: the input that triggered it: $a; in base64:" >&2
      head -c 16384 "$a" | base64 >&2
    done
  else
    echo "fuzz.sh: $name: $(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$work/log" | tail -n 1)s, no findings"
  fi
done
exit "$failed"
