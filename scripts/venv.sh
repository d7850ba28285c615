#!/usr/bin/env bash
# Creates (or updates) the Python virtual environment of clshade-bench's Dr.Jit peer with the
# pinned packages of scripts/requirements-bench.txt, then prints its interpreter, the path to pass
# as `clshade-bench --python`. Location: build/venv at the repository root, or $CLSHADE_VENV;
# interpreter it is made from: python3, or $CLSHADE_PYTHON. Does nothing slow when the venv
# already has every pinned package.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${CLSHADE_VENV:-$repo/build/venv}
requirements=$repo/scripts/requirements-bench.txt
python=${CLSHADE_PYTHON:-python3}

die() { echo "venv.sh: $*" >&2; exit 1; }

if [[ ! -x $venv/bin/python ]]; then
  # Debian's python3 has no venv module without python3-venv.
  "$python" -c 'import ensurepip, venv' 2>/dev/null || "$repo/scripts/install-deps.sh"
  "$python" -c 'import ensurepip, venv' 2>/dev/null ||
    die "$python cannot make virtual environments (on Debian: apt-get install python3-venv)"
  echo "venv.sh: creating $venv" >&2
  "$python" -m venv "$venv"
fi

# Every pin already installed: pip is not asked (it is slow to start and may go to the network).
pins_met() {
  "$venv/bin/python" - "$requirements" <<'PY'
import sys
from importlib.metadata import PackageNotFoundError, version
for line in open(sys.argv[1]):
    line = line.split("#", 1)[0].strip()
    if not line:
        continue
    name, _, want = line.partition("==")
    try:
        if version(name.strip()) != want.strip():
            sys.exit(1)
    except PackageNotFoundError:
        sys.exit(1)
PY
}
if ! pins_met; then
  echo "venv.sh: installing $(grep -v '^#' "$requirements" | xargs) into $venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
  pins_met || die "pip did not install the pins of $requirements"
fi

echo "$venv/bin/python"
