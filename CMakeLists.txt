cmake_minimum_required(VERSION 3.22)
project(granshock VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: granshock is a performance tool, and benchmarks of a debug build mislead.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Sanitizer build type: address + undefined behaviour, used by `scripts/test.sh --sanitize` and the fuzzer.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
    CACHE STRING "" FORCE)
set(CMAKE_C_FLAGS_SANITIZE "${CMAKE_CXX_FLAGS_SANITIZE}" CACHE STRING "" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)

# --- Dependencies: Debian packages only, found, never vendored or downloaded -----------------------
# MPI first: PETSc's pkg-config file lacks the MPI include path, and SUNDIALS' NVECTOR_PETSC needs it.
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(SUNDIALS 6.4 REQUIRED CONFIG)
# HDF5: the OpenMPI build, deliberately. PETSc is linked against it, so a process holds exactly one
# HDF5 library; profile files are written by one rank after an exact merge, with the default (serial)
# file driver.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_library(HDF5_HL_LIBRARY NAMES hdf5_openmpi_hl REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(GTest REQUIRED CONFIG)
find_package(benchmark REQUIRED CONFIG)

include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(physics)
add_subdirectory(shock)
add_subdirectory(md)
add_subdirectory(continuum)
add_subdirectory(validation)
add_subdirectory(cli)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
