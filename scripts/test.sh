#!/usr/bin/env bash
# Builds clshade, then runs the whole test suite; exits non-zero if any test fails.
# Arguments go to ctest, e.g. ./scripts/test.sh -R install_consumer
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CLSHADE_BUILD_DIR:-$repo/build}
export CLSHADE_BUILD_DIR=$build_dir

"$repo/scripts/build.sh"

# --no-tests=error: a test tree without tests (e.g. tests not configured) is a failure.
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j "$(nproc)" "$@"
