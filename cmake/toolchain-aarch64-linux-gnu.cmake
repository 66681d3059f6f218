# Cross build for arm64 (aarch64) Debian 12 on an amd64 Debian 12 machine, with Debian's own
# cross toolchain and multiarch libraries (CMake preset "arm64"; ./run installs the packages):
#   crossbuild-essential-arm64              aarch64-linux-gnu-gcc/g++, binutils, libc6-dev:arm64
#   libmodbus-dev:arm64 libspdlog-dev:arm64 libfmt-dev:arm64 libtomlplusplus-dev:arm64
#   libgtest-dev:arm64 libgmock-dev:arm64   the target's libraries (Multi-Arch: same)
#   qemu-user                               runs the tests (qemu-aarch64 -L /, below)
# Header-only packages of architecture "all" (Eigen, nlohmann-json, CLI11) are shared with the
# native build in /usr/include and /usr/share.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(GYROGATE_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${GYROGATE_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${GYROGATE_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${GYROGATE_TRIPLET})

# Libraries and CMake packages: the target's (/usr/lib/aarch64-linux-gnu, found through
# CMAKE_LIBRARY_ARCHITECTURE) and the architecture-independent ones under /usr; programs: the
# host's.
set(CMAKE_FIND_ROOT_PATH /usr/${GYROGATE_TRIPLET})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# pkg-config of the target's .pc files (libmodbus) only.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${GYROGATE_TRIPLET}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# ctest runs the test programs under qemu-user, with the target's loader and libraries of
# Debian's multiarch packages (libc6:arm64: /lib/ld-linux-aarch64.so.1, /lib/aarch64-linux-gnu,
# /usr/lib/aarch64-linux-gnu), as on a board: "-L /". Not "-L /usr/aarch64-linux-gnu": that
# loader is the cross toolchain's copy of glibc (libc6-arm64-cross 2.36-8cross1), which then
# loads libc6:arm64's libc.so.6 (2.36-9+deb12u15), and with the two mixed a fork() in the guest
# never returns in the child (glibc's stack list walk after fork loops).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /)

# The Debian package: arm64, its Depends from the ELF files by dpkg-shlibdeps, which reads them
# with the cross objdump (it picks it from the package's architecture when dpkg-architecture is
# told the host: DEB_HOST_ARCH, set by ./run package --arch arm64).
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
