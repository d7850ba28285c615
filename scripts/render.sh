#!/usr/bin/env bash
# Builds clshade, then renders the default scene: ./scripts/render.sh [clshade render options]
# Writes render.png in the current directory unless the options include --out.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${CLSHADE_BUILD_DIR:-$repo/build}
export CLSHADE_BUILD_DIR=$build_dir

"$repo/scripts/build.sh"

cli=$build_dir/clshade
[[ -x $cli ]] || { echo "render.sh: $cli was not built" >&2; exit 1; }

out=(--out render.png)
for arg in "$@"; do
  if [[ $arg == --out || $arg == --out=* ]]; then out=(); fi
done
exec "$cli" render "${out[@]}" "$@"
