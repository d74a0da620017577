# Shared part of toolchains/armhf.cmake and toolchains/aarch64.cmake: a Debian cross compiler
# (crossbuild-essential-<arch>) building against the target's Debian libraries, with the tests run
# under qemu-user. Expects VTOL_CROSS_ARCH, VTOL_CROSS_TRIPLET, VTOL_CROSS_QEMU and
# VTOL_CROSS_CPU_FLAGS from the including file.
#
# Where the target libraries come from (VTOL_SYSROOT, cache variable or environment):
#   /opt/vtolpilot-sysroot/<arch> (default): a Debian tree of the target made by
#       tools/cross-build.sh with mmdebstrap. Needed because libopencv-dev, libserial-dev and
#       libgdal32 (pulled by libopencv-imgcodecs406) are not Multi-Arch: same, so their :armhf
#       builds cannot be installed beside the amd64 ones the native build uses.
#   /  : Debian multiarch on the build machine itself (dpkg --add-architecture, <pkg>:<arch>).
#       Works on a machine that has no native OpenCV/LibSerial development packages.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_LIBRARY_ARCHITECTURE ${VTOL_CROSS_TRIPLET})

if(NOT DEFINED VTOL_SYSROOT AND DEFINED ENV{VTOL_SYSROOT})
  set(VTOL_SYSROOT "$ENV{VTOL_SYSROOT}")
endif()
set(VTOL_SYSROOT "/opt/vtolpilot-sysroot/${VTOL_CROSS_ARCH}" CACHE PATH
    "Target Debian tree, or / for multiarch packages installed on this machine")
# try_compile projects re-read this file without the cache: hand the choice down to them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES VTOL_SYSROOT)

set(CMAKE_C_COMPILER ${VTOL_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${VTOL_CROSS_TRIPLET}-g++)

set(_vtol_flags "${VTOL_CROSS_CPU_FLAGS}")
if(VTOL_SYSROOT STREQUAL "/")
  set(_vtol_prefix "")
else()
  if(NOT EXISTS "${VTOL_SYSROOT}/usr/lib/${VTOL_CROSS_TRIPLET}")
    message(FATAL_ERROR "No target tree at ${VTOL_SYSROOT}: run tools/cross-build.sh "
                        "${VTOL_CROSS_ARCH} (or pass -DVTOL_SYSROOT=/ for multiarch)")
  endif()
  set(CMAKE_SYSROOT "${VTOL_SYSROOT}")
  set(_vtol_prefix "${VTOL_SYSROOT}")
  # Debian's cross gcc looks for crt*.o and libc in its own /usr/<triplet>/lib, not in the
  # sysroot's multiarch directory: -B points it there, so everything links against the tree.
  string(APPEND _vtol_flags " -B${VTOL_SYSROOT}/usr/lib/${VTOL_CROSS_TRIPLET}")
  # Shared libraries of the tree pull others (libopencv_* -> libgdal ...): let ld resolve them.
  set(_vtol_rpath_link "-Wl,-rpath-link,${VTOL_SYSROOT}/usr/lib/${VTOL_CROSS_TRIPLET}")
  string(APPEND _vtol_rpath_link " -Wl,-rpath-link,${VTOL_SYSROOT}/lib/${VTOL_CROSS_TRIPLET}")
  set(CMAKE_EXE_LINKER_FLAGS_INIT "${_vtol_rpath_link}")
  set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_vtol_rpath_link}")
endif()
set(CMAKE_C_FLAGS_INIT "${_vtol_flags}")
set(CMAKE_CXX_FLAGS_INIT "${_vtol_flags}")

# Libraries, headers and CMake packages come from the target only; programs from the host.
set(CMAKE_FIND_ROOT_PATH "${VTOL_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config must not see the build machine's .pc files; SYSROOT_DIR prefixes the paths it prints.
set(ENV{PKG_CONFIG_LIBDIR}
    "${_vtol_prefix}/usr/lib/${VTOL_CROSS_TRIPLET}/pkgconfig:${_vtol_prefix}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
if(_vtol_prefix)
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "${_vtol_prefix}")
endif()

# ctest (and gtest_discover_tests) run the target binaries through qemu-user, which loads the
# target's dynamic linker and libraries from VTOL_SYSROOT.
# An absolute path, so that tests can also posix_spawn() it without a PATH search.
if(EXISTS "/usr/bin/${VTOL_CROSS_QEMU}")
  set(VTOL_CROSS_QEMU "/usr/bin/${VTOL_CROSS_QEMU}")
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR "${VTOL_CROSS_QEMU};-L;${VTOL_SYSROOT}")
