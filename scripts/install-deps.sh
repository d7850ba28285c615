#!/usr/bin/env bash
# Installs the Debian 12 packages clshade needs to build, test and plot, and to run the sanitizer
# suite and the fuzzers (clang, its sanitizer and libFuzzer runtimes, llvm-symbolizer for
# readable reports), skipping those already installed. Prints nothing and needs no root when
# every package is present. libhalide14-0-dev is the bench's Halide peer (it pulls in
# llvm-14-dev, whose CMake package Halide's loads); python3-venv is for scripts/venv.sh, which
# installs the Dr.Jit peer's Python packages (Dr.Jit's LLVM backend needs LLVM 15 or newer and
# finds PoCL's libllvm15), and for scripts/python-test.sh, which with python3-dev (the headers
# the extension module compiles against) builds the Python package.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo
  libglm-dev libopenimageio-dev openimageio-tools nlohmann-json3-dev
  libgtest-dev googletest
  python3 python3-matplotlib
  clang libclang-rt-14-dev llvm-14
  libhalide14-0-dev python3-venv python3-dev
)

die() { echo "install-deps.sh: $*" >&2; exit 1; }

command -v dpkg-query >/dev/null 2>&1 ||
  die "dpkg-query not found: this script supports Debian 12; install these packages by hand: ${packages[*]}"

missing=()
for p in "${packages[@]}"; do
  # "ii" is the only state in which a package is fully installed.
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)
  [[ $status == ii* ]] || missing+=("$p")
done
(( ${#missing[@]} == 0 )) && exit 0

if (( EUID == 0 )); then
  as_root=(env)
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo env)
else
  die "missing packages: ${missing[*]}; run this script as root or install sudo"
fi

echo "install-deps.sh: installing ${missing[*]}" >&2
log=$(mktemp "${TMPDIR:-/tmp}/clshade-install-deps.XXXXXX")
trap 'rm -f "$log"' EXIT
apt=("${as_root[@]}" DEBIAN_FRONTEND=noninteractive apt-get -q -o DPkg::Lock::Timeout=300)
if ! "${apt[@]}" update >"$log" 2>&1 ||
   ! "${apt[@]}" install -y --no-install-recommends "${missing[@]}" >>"$log" 2>&1; then
  cat "$log" >&2
  die "apt-get failed (output above); missing packages: ${missing[*]}"
fi

# Check that apt really installed everything (e.g. a package held back or renamed).
for p in "${missing[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)
  [[ $status == ii* ]] || { cat "$log" >&2; die "$p is still not installed after apt-get install"; }
done
