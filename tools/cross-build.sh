#!/usr/bin/env bash
# Cross-compiles vtolpilot for an ARM board and runs its tests under qemu-user.
#
#   tools/cross-build.sh armhf|aarch64 [--build-dir DIR] [--no-setup] [--setup-only] [--no-test]
#                        [-- EXTRA CMAKE ARGS]
#
# Setup (as root, idempotent, skipped with --no-setup):
#   1. host packages: crossbuild-essential-<arch>, qemu-user, mmdebstrap, file;
#   2. a Debian tree of the target (VTOL_SYSROOT, default /opt/vtolpilot-sysroot/<arch>) holding the
#      target's -dev packages, made with `mmdebstrap --variant=extract` (unpacked only, nothing of
#      the target is executed). Plain multiarch (dpkg --add-architecture, libopencv-dev:armhf) does
#      not work beside the native build: libopencv-dev, libserial-dev and libgdal32 (a dependency
#      of libopencv-imgcodecs406) are not Multi-Arch: same, so apt would remove their amd64
#      versions. The tree is rebuilt only when its package list changes.
# Then configures DIR (default build-<arch>) with toolchains/<arch>.cmake, builds, runs ctest
# (each test binary under qemu, see CMAKE_CROSSCOMPILING_EMULATOR) and prints `file` of the
# binary. Exit status: ctest's (0 when every test passed).
#
# Environment: VTOL_SYSROOT, VTOL_SUITE (default: this machine's Debian codename),
# BUILD_TYPE (default RelWithDebInfo), JOBS (default nproc).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive

usage() {
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
  exit "${1:-2}"
}

[[ $# -ge 1 ]] || usage 2
arch="$1"
shift
case "$arch" in
  armhf) deb_arch=armhf; triplet=arm-linux-gnueabihf; qemu=qemu-arm ;;
  aarch64 | arm64) arch=aarch64; deb_arch=arm64; triplet=aarch64-linux-gnu; qemu=qemu-aarch64 ;;
  -h | --help) usage 0 ;;
  *) echo "cross-build.sh: unknown architecture '$arch' (armhf or aarch64)" >&2; exit 2 ;;
esac

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build-$arch"
do_setup=1
do_build=1
do_test=1
extra_cmake_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$(realpath -m "$2")"; shift 2 ;;
    --no-setup) do_setup=0; shift ;;
    --setup-only) do_build=0; shift ;;
    --no-test) do_test=0; shift ;;
    --) shift; extra_cmake_args=("$@"); break ;;
    -h | --help) usage 0 ;;
    *) echo "cross-build.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done

sysroot="$(realpath -m "${VTOL_SYSROOT:-/opt/vtolpilot-sysroot/$deb_arch}")"
if [[ "$sysroot" == / ]]; then
  # Multiarch on this machine (toolchain -DVTOL_SYSROOT=/) is set up by hand: see
  # docs/deployment.md. This script only makes separate trees.
  echo "cross-build.sh: VTOL_SYSROOT=/ is not a tree this script can make" >&2
  exit 2
fi
suite="${VTOL_SUITE:-$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")}"
build_type="${BUILD_TYPE:-RelWithDebInfo}"
jobs="${JOBS:-$(nproc)}"

# What the target tree holds: the C/C++ runtime and every library CMakeLists.txt looks for.
# (libstdc++-N-dev is added in setup_sysroot, N matching the cross compiler.)
target_packages=(
  libc6-dev
  libopencv-dev libeigen3-dev libtinyxml2-dev libserial-dev libi2c-dev libsystemd-dev
  libnanoflann-dev libgtest-dev libgmock-dev libbenchmark-dev
)
host_packages=("crossbuild-essential-$deb_arch" qemu-user mmdebstrap file cmake pkg-config)

log() { printf '[cross-build %s] %s\n' "$(date +%H:%M:%S)" "$*"; }
seconds_since() { echo $(($(date +%s) - $1)); }

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null || true)" == installed ]]
}

setup_host() {
  local missing=() p
  for p in "${host_packages[@]}"; do is_installed "$p" || missing+=("$p"); done
  if [[ ${#missing[@]} -eq 0 ]]; then
    log "host packages already installed"
    return
  fi
  log "installing host packages: ${missing[*]}"
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
}

# Repairs what an unpacked tree lacks or has wrongly; cheap and idempotent, so run every time.
fix_tree() {
  local root="$1" libdir="$1/usr/lib/$triplet" dir lib
  # Debian makes libblas.so.3 / liblapack.so.3 with update-alternatives in maintainer scripts,
  # which an unpacked tree never ran: link the reference implementations, as an install would.
  for dir in blas lapack; do
    [[ -d "$libdir/$dir" ]] || continue
    for lib in "$libdir/$dir"/lib*.so.[0-9]; do
      [[ -e "$lib" ]] || continue
      [[ -e "$libdir/$(basename "$lib")" ]] || ln -s "$dir/$(basename "$lib")" "$libdir/$(basename "$lib")"
    done
  done
  # qemu-user -L opens a path inside the tree whenever the tree has it. mmdebstrap leaves device
  # nodes in <tree>/dev, and its ptmx belongs to no devpts mount: openpty() under qemu would fail.
  # Without them the tests use the real /dev (and /tmp).
  rm -rf "$root/dev" "$root/tmp"
}

setup_sysroot() {
  local stamp="$sysroot/.vtolpilot-sysroot" wanted gcc_major
  gcc_major="$("$triplet-g++" -dumpversion | cut -d. -f1)"
  target_packages=("libstdc++-$gcc_major-dev" "${target_packages[@]}")
  wanted="suite=$suite arch=$deb_arch packages=${target_packages[*]}"
  if [[ -f "$stamp" && "$(cat "$stamp")" == "$wanted" ]]; then
    log "target tree $sysroot is up to date"
    return
  fi
  # Only a tree this script made (it has the stamp) is ever replaced.
  if [[ -e "$sysroot" && ! -f "$stamp" ]]; then
    echo "cross-build.sh: $sysroot exists but was not made by this script; remove it or set" \
      "VTOL_SYSROOT to another directory" >&2
    exit 1
  fi
  log "making the target tree $sysroot ($suite, $deb_arch)"
  local tmp="$sysroot.new"
  rm -rf "$tmp"
  mkdir -p "$(dirname "$sysroot")"
  local include
  include="$(IFS=,; echo "${target_packages[*]}")"
  mmdebstrap --arch="$deb_arch" --variant=extract --include="$include" "$suite" "$tmp"
  echo "$wanted" >"$tmp/.vtolpilot-sysroot"
  rm -rf "$sysroot"
  mv "$tmp" "$sysroot"
}

if [[ $do_setup -eq 1 ]]; then
  if [[ $EUID -ne 0 ]]; then
    echo "cross-build.sh: setup needs root (or pass --no-setup)" >&2
    exit 1
  fi
  t0=$(date +%s)
  setup_host
  setup_sysroot
  fix_tree "$sysroot"
  log "setup took $(seconds_since "$t0") s"
fi
[[ $do_build -eq 1 ]] || exit 0

command -v "$qemu" >/dev/null || { echo "cross-build.sh: $qemu not found (run setup)" >&2; exit 1; }

t0=$(date +%s)
log "configuring $build_dir"
cmake -S "$repo" -B "$build_dir" \
  -DCMAKE_TOOLCHAIN_FILE="$repo/toolchains/$arch.cmake" \
  -DVTOL_SYSROOT="$sysroot" \
  -DCMAKE_BUILD_TYPE="$build_type" \
  "${extra_cmake_args[@]}"
log "building with $jobs jobs"
cmake --build "$build_dir" -j "$jobs"
log "build took $(seconds_since "$t0") s"

status=0
if [[ $do_test -eq 1 ]]; then
  t0=$(date +%s)
  log "running the tests under $qemu"
  # The interop tests run the host's node (node-mavlink) beside the emulated test binary.
  "$repo/tools/interop/install.sh" "$build_dir/interop" || log "node-mavlink missing: interop tests will fail"
  export VTOL_NODE_MODULES="$build_dir/interop/node_modules"
  unset VTOL_INTEROP_SKIP
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 300 || status=$?
  log "tests took $(seconds_since "$t0") s (ctest exit status $status)"
fi
file "$build_dir/vtolpilot"
exit "$status"
