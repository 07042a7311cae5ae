# physiod: the stair-session physiology daemon and its `physio` companion.
# One library target per folder; the layer rules of DESIGN.md are the link graph:
#   model   -> Eigen only
#   drivers -> model          db -> model (+ SQLite)
#   api     -> model (+ Boost.Beast, nlohmann-json), declares the backend interface it needs
#   daemon  -> everything; nothing links daemon.
cmake_minimum_required(VERSION 3.25)
project(physiod VERSION 0.1.0 DESCRIPTION "Stair-session physiology daemon" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PHYSIOD_WERROR "Treat compiler warnings as errors" ON)
option(PHYSIOD_TESTS "Build the tests" ON)
option(PHYSIOD_BENCH "Build the benchmarks" ON)
# One binary serves every gateway of an architecture (the Debian packages, packaging/), so
# the default is the architecture's baseline ISA (x86-64, armv8-a), never the build
# machine's. PHYSIOD_NATIVE_ARCH=ON adds -march=native for a build that stays on its own
# machine (a speed study); GCC 12's AVX-512 intrinsics headers then trip -Wuninitialized at
# -O1 on their own self-initialised temporaries (GCC bug 105593), see the warnings below.
option(PHYSIOD_NATIVE_ARCH "Optimise for the build machine's CPU (-march=native)" OFF)
if(PHYSIOD_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
# No contraction of a * b + c into one fused multiply-add: GCC contracts by default where
# the ISA has FMA (armv8-a always, x86-64 only with -march), which rounds once instead of
# twice. Off, our own code computes the same IEEE-754 operations on amd64 and arm64. Eigen's
# NEON kernels call FMA intrinsics themselves (vfmaq_f64), which this flag does not reach:
# `physio fit` on the whippr record differs between the two by 1.4e-10 relative at most
# (scripts/cross-smoke checks 1e-9).
add_compile_options(-ffp-contract=off)
# Debian's hardening (dpkg-buildflags with hardening=+all, bookworm) in the builds that
# ship, Release: source fortification (needs optimisation), stack protector and stack
# clash protection, control-flow protection on x86-64, full RELRO with immediate binding
# (the GOT read-only after start-up). GCC builds position-independent executables by
# default on Debian. The sanitize and debug builds leave them out (ASan replaces the
# checked functions).
add_compile_definitions($<$<CONFIG:Release>:_FORTIFY_SOURCE=2>)
add_compile_options($<$<CONFIG:Release>:-fstack-protector-strong> $<$<CONFIG:Release>:-fstack-clash-protection>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  add_compile_options($<$<CONFIG:Release>:-fcf-protection>)
endif()
add_link_options($<$<CONFIG:Release>:LINKER:-z,relro,-z,now>)

add_library(physiod_warnings INTERFACE)
target_compile_options(physiod_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${PHYSIOD_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s string concatenation
  # at -O2/-O3 (GCC bug 105329); the warning says nothing about our code.
  # and false -Wmaybe-uninitialized ones inside its own AVX-512 intrinsics headers when
  # Eigen is built with -march=native on an AVX-512 CPU (GCC bug 105593), and
  # -Wmissing-field-initializers for C++20 designated initialisers that rely on default
  # member initialisers (GCC bug 96868).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict -Wno-maybe-uninitialized -Wno-missing-field-initializers>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# Gas-analyser xlsx exports (daemon/import/): the zip container and the XML parts.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(PUGIXML REQUIRED IMPORTED_TARGET pugixml)

# Everything includes from the repository root: #include "model/signal/resample.h".
set(PHYSIOD_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

include(GNUInstallDirs)
add_subdirectory(model)
add_subdirectory(drivers)
add_subdirectory(db)
add_subdirectory(api)
add_subdirectory(daemon)
add_subdirectory(systemd)
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/physiod/web)
add_subdirectory(packaging)

if(PHYSIOD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PHYSIOD_BENCH)
  add_subdirectory(bench)
endif()
