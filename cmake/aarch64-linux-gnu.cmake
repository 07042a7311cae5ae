# Cross-compiles physiod for arm64 (aarch64) gateways on an amd64 Debian 12 machine,
# against Debian's multiarch arm64 libraries: no separate sysroot, the arm64 packages
# (":arm64", scripts/deps cross) install beside the host's into /usr/lib/aarch64-linux-gnu
# and share /usr/include.
# Used by the "arm64" preset (CMakePresets.json); by hand:
#   cmake -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake -B build/arm64
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

# GCC 12, bookworm's compiler, from crossbuild-essential-arm64 (g++-aarch64-linux-gnu).
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Debian's multiarch triplet: find_library and find_package look in
# <prefix>/lib/aarch64-linux-gnu, where the ":arm64" packages put their libraries and
# CMake package files.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Programs (pkg-config, the compilers' helpers) are the build machine's; libraries, headers
# and CMake packages are searched for the target: under the cross toolchain's own tree
# (/usr/aarch64-linux-gnu, glibc from libc6-dev-arm64-cross) and under / with the multiarch
# triplet above. Header-only dependencies (Eigen, Boost, nlohmann-json) are the host
# packages' /usr/include and /usr/share files, the same for every architecture.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config reads only the arm64 .pc files and the architecture-independent ones, never
# the host's /usr/lib/x86_64-linux-gnu/pkgconfig (which would hand the linker amd64
# libraries). The toolchain file is read at every configure, so the environment variable
# holds whenever pkg_check_modules runs.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# What the build runs of its own outputs (try_run, a test's or a generator's executable)
# runs under qemu's user-mode emulator (qemu-user-static). No -L prefix: the ":arm64"
# packages bring Debian's arm64 glibc (libc6:arm64), whose loader is the binaries' program
# interpreter /lib/ld-linux-aarch64.so.1 and finds the arm64 libraries through the
# multiarch ld.so.conf. "-L /usr/aarch64-linux-gnu" works too but swaps in the cross
# toolchain's loader (libc6-arm64-cross, another glibc upload) while libc.so.6 still comes
# from /lib/aarch64-linux-gnu: a loader and a libc of two builds.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static)
