cmake_minimum_required(VERSION 3.25)
project(wovenform VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the solvers are useless in Debug for real scenes.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(WovenformLibrary)

option(WOVENFORM_TESTS "Build the tests" ON)
option(WOVENFORM_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CLI11 CONFIG REQUIRED)
find_package(SuiteSparse REQUIRED)
find_package(Gmsh REQUIRED)
find_package(Cairo 1.16 REQUIRED)
# MPI (Open MPI from Debian) spreads the meso load cases over the ranks of `mpirun -n N`
# (common/mpi_ranks.hpp); a process not started by mpirun never touches it.
option(WOVENFORM_MPI "Spread the meso load cases over MPI ranks (Open MPI)" ON)
if(WOVENFORM_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()

# One warning set for every target of the project.
add_library(wovenform_warnings INTERFACE)
target_compile_options(wovenform_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wno-unused-parameter -Wno-psabi)

# The explicit solver computes four elements per vector register (macro/elements/lanes.hpp): its
# library, the meso library and the benchmarks are built for the CPU of the machine that builds
# them (make demo and make test always build where they run). Off: portable x86-64 code, the
# same results to round-off and slower elements (the ratio is in the README's performance section).
option(WOVENFORM_NATIVE "Compile the macro and meso solvers and the benchmarks with -march=native"
       ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native WOVENFORM_HAS_MARCH_NATIVE)
add_library(wovenform_native INTERFACE)
if(WOVENFORM_NATIVE AND WOVENFORM_HAS_MARCH_NATIVE)
  target_compile_options(wovenform_native INTERFACE -march=native)
endif()
# The meso library likewise (a 6 600-step twill shear on 2 threads: 78.4 s against 86.2 s portable)
# but without AVX-512: it gains nothing there (59.9 s without, 60.3 s with) and GCC 12 warns
# falsely in its intrinsics through Eigen's reductions (-Wmaybe-uninitialized in avx512fintrin.h).
check_cxx_compiler_flag(-mno-avx512f WOVENFORM_HAS_NO_AVX512)
add_library(wovenform_native_meso INTERFACE)
target_link_libraries(wovenform_native_meso INTERFACE wovenform_native)
if(WOVENFORM_NATIVE AND WOVENFORM_HAS_MARCH_NATIVE AND WOVENFORM_HAS_NO_AVX512)
  target_compile_options(wovenform_native_meso INTERFACE -mno-avx512f)
endif()

# The source tree root is the include root: #include "common/table1d.hpp".
add_library(wovenform_includes INTERFACE)
target_include_directories(wovenform_includes INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# One Eigen ABI for code built with and without AVX (the meso library and the tests that use its
# types): Eigen otherwise aligns fixed-size members and allocates to 32 bytes in the one and 16 in
# the other, and an object made by one is laid out or freed wrongly by the other (both limits are
# needed: the static one follows the instruction set). 32 is at least every packet in use (AVX2 in
# the meso library; the macro solver does not use Eigen), so no reduction's order depends on an
# address.
target_compile_definitions(wovenform_includes INTERFACE
  WOVENFORM_VERSION="${PROJECT_VERSION}"
  WOVENFORM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  EIGEN_MAX_ALIGN_BYTES=32 EIGEN_MAX_STATIC_ALIGN_BYTES=32)

# Where `cmake --install` puts the data, and the way to it from the installed binary.
include(GNUInstallDirs)
set(WOVENFORM_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/wovenform/data)
file(RELATIVE_PATH WOVENFORM_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${WOVENFORM_INSTALL_DATADIR})

add_subdirectory(common)
add_subdirectory(meso)
add_subdirectory(macro)
add_subdirectory(pipelines)

if(WOVENFORM_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
