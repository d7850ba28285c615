#!/usr/bin/env bash
# Installs missing dependencies, then configures and builds clshade (Release) with every core.
# Build directory: build/ at the repository root, or $CLSHADE_BUILD_DIR.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CLSHADE_BUILD_DIR:-$repo/build}

"$repo/scripts/install-deps.sh"

cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" --parallel "$(nproc)"
