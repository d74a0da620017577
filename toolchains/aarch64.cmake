# Cross build for 64-bit ARM boards (Raspberry Pi 3/4/5, Jetson, RK3399 ... on a Debian arm64 image).
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64.cmake
# tools/cross-build.sh aarch64 installs the compiler, qemu-user and the target tree this expects.
set(VTOL_CROSS_ARCH arm64)
set(VTOL_CROSS_TRIPLET aarch64-linux-gnu)
set(VTOL_CROSS_QEMU qemu-aarch64)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
# Generic ARMv8-A: runs on every 64-bit ARM core; tune with -DCMAKE_CXX_FLAGS=-mcpu=... per board.
set(VTOL_CROSS_CPU_FLAGS "")
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
