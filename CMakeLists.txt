# locomanip: real-time loco-manipulation control stack for a Unitree Go2 with a Kinova Gen2 arm.
# One build into build/, every executable in build/bin/. See README.md and ARCHITECTURE.md.
cmake_minimum_required(VERSION 3.22)
project(locomanip VERSION 0.1.0 DESCRIPTION "Decomposition NMPC loco-manipulation stack" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# -march=native roughly doubles Eigen fixed-size throughput on the build VM (platform.md). A robot's arm64
# computer builds with its own native flags; packagers turn this OFF for a portable .deb.
# Native code follows the build CPU's rounding (FMA, vector width: AVX2 and AVX-512 give different last bits), so
# the test suite also runs portable in CI (tools/test.sh --portable) and the .deb is built portable
# (tools/package-deb.sh). LOCOMANIP_PORTABLE_ARCH is the -march of a portable build ("" = the compiler's default).
option(LOCOMANIP_NATIVE "Compile with -march=native" ON)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(LOCOMANIP_PORTABLE_ARCH "x86-64-v2" CACHE STRING "-march of a portable build (LOCOMANIP_NATIVE=OFF)")
else()
  set(LOCOMANIP_PORTABLE_ARCH "" CACHE STRING "-march of a portable build (LOCOMANIP_NATIVE=OFF)")
endif()
option(LOCOMANIP_BUILD_TESTS "Build the test suite" ON)
option(LOCOMANIP_BUILD_BENCH "Build the benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/LocomanipWarnings.cmake)
include(cmake/LocomanipVersion.cmake)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 QUIET)
find_package(nlohmann_json 3.10 REQUIRED)  # the one JSON library (record/json.hpp), Debian's nlohmann-json3-dev
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

enable_testing()
if(LOCOMANIP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Order matters only for dependencies between libraries. LOCOMANIP_COMPONENTS narrows the build to some folders
# (e.g. -DLOCOMANIP_COMPONENTS="model" while working on one part); tests/<folder> follows its folder.
set(LOCOMANIP_ALL_COMPONENTS ipc record config daemon model drivers mpc wbc tools systemd)
set(LOCOMANIP_COMPONENTS "${LOCOMANIP_ALL_COMPONENTS}" CACHE STRING "Folders to build")
# The supervisor (daemon/) and the tools link the recording library: record/ comes with either, also for a list
# cached before record/ was a folder of its own.
if(NOT "record" IN_LIST LOCOMANIP_COMPONENTS AND ("daemon" IN_LIST LOCOMANIP_COMPONENTS
                                                 OR "tools" IN_LIST LOCOMANIP_COMPONENTS))
  set(LOCOMANIP_COMPONENTS ${LOCOMANIP_COMPONENTS} record)
endif()
foreach(dir ${LOCOMANIP_ALL_COMPONENTS})
  if(dir IN_LIST LOCOMANIP_COMPONENTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(tests)

include(cmake/LocomanipPackaging.cmake)
