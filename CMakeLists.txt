cmake_minimum_required(VERSION 3.25)
project(CathNav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(CATHNAV_BUILD_GUI "Build the Qt5 GUI (needs a Qt5 development install)" ON)
option(CATHNAV_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" ON)
set(CATHNAV_SANITIZE "" CACHE STRING "Sanitizers: empty, address,undefined or thread")
option(CATHNAV_FUZZ "Build libFuzzer targets (clang only)" OFF)

option(CATHNAV_USE_LLD "Link with lld when the toolchain accepts -fuse-ld=lld" ON)

include(cmake/CathNavWarnings.cmake)

# lld links the large test executables in under half of GNU ld's time (three ASan executables:
# 21.5 s → 9.4 s), which is most of an incremental rebuild and a few minutes of CI.
if(CATHNAV_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" CATHNAV_HAVE_LLD)
  if(CATHNAV_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()
include(cmake/CathNavPch.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(SQLite3 REQUIRED)
find_package(GTest REQUIRED)
# Anatomy meshes (STL, OBJ, PLY as 3D Slicer exports them): Debian's libassimp-dev.
find_package(assimp 5 REQUIRED NO_MODULE)
# OpenIGTLink (Debian's libopenigtlink-dev): its config file sets variables only, so the
# imported target is made here (include directory as SYSTEM: its headers are not -Werror clean).
find_package(OpenIGTLink REQUIRED NO_MODULE)
find_library(CATHNAV_OPENIGTLINK_LIBRARY NAMES OpenIGTLink HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)
add_library(OpenIGTLink::OpenIGTLink INTERFACE IMPORTED)
set_target_properties(OpenIGTLink::OpenIGTLink PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${OpenIGTLink_INCLUDE_DIRS}"
  INTERFACE_LINK_LIBRARIES "${CATHNAV_OPENIGTLINK_LIBRARY}")
if(CATHNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(CATHNAV_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets Charts Test)
endif()

if(CATHNAV_SANITIZE)
  add_compile_options(-fsanitize=${CATHNAV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CATHNAV_SANITIZE})
endif()

enable_testing()
add_subdirectory(src)
if(CATHNAV_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(tests)
if(CATHNAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(CATHNAV_FUZZ)
  add_subdirectory(fuzz)
endif()
