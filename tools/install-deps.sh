#!/usr/bin/env bash
# Installs everything needed to build, test and run vtolpilot on Debian 12 (bookworm).
#
#   sudo tools/install-deps.sh          install what is missing, print what was installed
#   tools/install-deps.sh --check       print each package and whether it is installed (no root)
#
# Idempotent: packages dpkg already reports as installed are skipped, so a second run installs
# nothing. The cross-compilation extras (compilers, qemu, target tree) are in tools/cross-build.sh.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive

packages=(
  # toolchain
  build-essential cmake pkg-config git
  # libraries the daemon links
  libopencv-dev libeigen3-dev libtinyxml2-dev libserial-dev libi2c-dev libsystemd-dev
  # tests and benchmarks
  # the terrain map's k-d tree (header-only)
  libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev socat
  # aerial photographs (aero1.jpg, aero3.jpg) used as ground texture by the vision tests
  opencv-doc
  # systemd-analyze for the unit checks in tests/deploy
  systemd
  # MAVLink interop tests (node-mavlink from npm)
  nodejs npm
  # the libFuzzer targets (tools/fuzz.sh): clang, its sanitizer and libFuzzer runtimes (only
  # recommended by clang, and recommends are not installed here), llvm-symbolizer for reports
  clang libclang-rt-dev llvm
)

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null || true)" == installed ]]
}

# NodeSource's nodejs bundles npm and Conflicts: with Debian's npm package: an npm command that
# already works counts as installed.
satisfied() {
  is_installed "$1" && return 0
  [[ "$1" == npm ]] && command -v npm >/dev/null 2>&1 && return 0
  return 1
}

if [[ "${1:-}" == --check ]]; then
  for p in "${packages[@]}"; do
    if satisfied "$p"; then echo "installed $p"; else echo "missing   $p"; fi
  done
  exit 0
elif [[ $# -gt 0 ]]; then
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
  exit 2
fi

if [[ $EUID -ne 0 ]]; then
  echo "install-deps.sh: run as root (sudo $0)" >&2
  exit 1
fi

apt-get update

missing=()
for p in "${packages[@]}"; do
  satisfied "$p" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed, nothing to do"
  exit 0
fi

# Fail early, naming the packages this Debian does not know, rather than in the middle of apt.
unknown=()
for p in "${missing[@]}"; do
  apt-cache show --no-all-versions "$p" >/dev/null 2>&1 || unknown+=("$p")
done
if [[ ${#unknown[@]} -gt 0 ]]; then
  echo "install-deps.sh: no such package in the apt sources: ${unknown[*]}" >&2
  exit 1
fi

apt-get install -y --no-install-recommends "${missing[@]}"
echo "install-deps.sh: installed ${missing[*]}"
