# Cross build for the Pandaboard (OMAP4430/4460: dual Cortex-A9 with NEON, hard-float ABI).
#   cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=toolchains/armhf.cmake
# tools/cross-build.sh armhf installs the compiler, qemu-user and the target tree this expects.
set(VTOL_CROSS_ARCH armhf)
set(VTOL_CROSS_TRIPLET arm-linux-gnueabihf)
set(VTOL_CROSS_QEMU qemu-arm)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(VTOL_CROSS_CPU_FLAGS "-mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
