#!/usr/bin/env bash
# Builds and installs the Python package into a virtual environment with `pip install .` from
# the repository root (scikit-build-core and nanobind, pinned in pyproject.toml, come from PyPI),
# then runs its tests, python/tests/, with pytest. Arguments go to pytest, e.g.
#   ./scripts/python-test.sh -k threads
# Virtual environment: build/venv-python, or $CLSHADE_PYTHON_VENV; made from python3, or
# $CLSHADE_PYTHON. The module's build tree is kept in build/python/, so a second run rebuilds
# only what changed.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${CLSHADE_PYTHON_VENV:-$repo/build/venv-python}
requirements=$repo/scripts/requirements-python.txt
python=${CLSHADE_PYTHON:-python3}

die() { echo "python-test.sh: $*" >&2; exit 1; }

"$repo/scripts/install-deps.sh"

if [[ ! -x $venv/bin/python ]]; then
  # Debian's python3 has no venv module without python3-venv (install-deps.sh installs it).
  "$python" -c 'import ensurepip, venv' 2>/dev/null ||
    die "$python cannot make virtual environments (on Debian: apt-get install python3-venv)"
  echo "python-test.sh: creating $venv" >&2
  "$python" -m venv "$venv"
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check)
"${pip[@]}" install --quiet -r "$requirements"

echo "python-test.sh: pip install $repo" >&2
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}
"${pip[@]}" install --quiet "$repo"

# Program caches inside the build tree: hermetic, and warm on the next run. Those of the C++
# suite (scripts/test.sh) when it has run: the kernels are the same text, so what it compiled is
# not compiled again here.
cache_root=$repo/build/python-test
if [[ -d ${CLSHADE_BUILD_DIR:-$repo/build}/tests/cache/pocl ]]; then
  cache_root=${CLSHADE_BUILD_DIR:-$repo/build}/tests/cache
  export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$cache_root/pocl}
  export CLSHADE_CACHE_DIR=${CLSHADE_CACHE_DIR:-$cache_root/clshade}
else
  export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$cache_root/pocl-cache}
  export CLSHADE_CACHE_DIR=${CLSHADE_CACHE_DIR:-$cache_root/clshade-cache}
fi
mkdir -p "$POCL_CACHE_DIR" "$CLSHADE_CACHE_DIR"

# From the repository root, which has no clshade/ of its own (python/ has the sources without the
# module): the tests import the installed package.
cd "$repo"
exec "$venv/bin/python" -m pytest -p no:cacheprovider "$repo/python/tests" "$@"
