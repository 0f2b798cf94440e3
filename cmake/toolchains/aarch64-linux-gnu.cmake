# Cross build for arm64 (aarch64) Linux with Debian's cross toolchain (crossbuild-essential-arm64) and the :arm64
# library packages installed through multiarch. Used by tools/cross-arm64.sh (see tools/README.md):
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Debian's multiarch layout: the arm64 libraries and their CMake/pkg-config files live in /usr/lib/aarch64-linux-gnu
# beside the amd64 ones. With the architecture set, find_package and find_library look in lib/aarch64-linux-gnu and
# never in lib/x86_64-linux-gnu. /usr/aarch64-linux-gnu is the cross libc's sysroot. LOCOMANIP_ARM64_PREFIX is
# the root into which tools/cross-arm64.sh unpacked the arm64 Ipopt and yaml-cpp, which multiarch cannot co-install.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
if(NOT DEFINED LOCOMANIP_ARM64_PREFIX)
  set(LOCOMANIP_ARM64_PREFIX "$ENV{HOME}/.cache/locomanip-arm64/prefix" CACHE PATH "Unpacked arm64 packages (Ipopt)")
endif()
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu ${LOCOMANIP_ARM64_PREFIX} /)
# Programs (idlc, pkg-config, python3) run on the build machine; Cyclone's idlc_generate looks for idlc outside
# the find root when cross-compiling anyway.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# pkg-config: only arm64 .pc files (and the architecture-independent ones), never the amd64 ones.
set(ENV{PKG_CONFIG_LIBDIR}
    "${LOCOMANIP_ARM64_PREFIX}/usr/lib/pkgconfig:/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
# Test programs (and gtest_discover_tests' listing at build time) run under qemu-user. Their arm64 dynamic loader
# and libc are multiarch libc6:arm64 (/lib/ld-linux-aarch64.so.1, /lib/aarch64-linux-gnu), the host's glibc
# version (tools/cross-arm64.sh pins it). Not `-L /usr/aarch64-linux-gnu` (the cross libc's sysroot): with that
# prefix qemu-aarch64-static 7.2 hangs every fork()ed child before its first system call (a five-line
# fork + _exit program reproduces it; any other -L directory does not), and the ipc, runtime and driver tests fork.
find_program(LOCOMANIP_QEMU_AARCH64 qemu-aarch64-static REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${LOCOMANIP_QEMU_AARCH64})
# -march=native means the build machine's CPU: never for a cross build. The portable arm64 build uses the
# compiler's default (armv8-a), which every arm64 Linux computer runs.
set(LOCOMANIP_NATIVE OFF CACHE BOOL "Compile with -march=native" FORCE)
