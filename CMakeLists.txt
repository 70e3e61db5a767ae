cmake_minimum_required(VERSION 3.25)
project(indoormap VERSION 0.1.0 DESCRIPTION "Indoor point clouds to walls, rooms and navigation networks" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(INDOORMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(INDOORMAP_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(INDOORMAP_BUILD_APPS "Build the indoormap CLI" ON)
option(INDOORMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(INDOORMAP_IO_ONLY "Build only core + io and their tests (the sanitizer job)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
# No fused multiply-adds where the compiler may choose them (the AVX-512 paths of the neighbour search): the
# same input gives the same output bytes on every x86-64 processor, with or without AVX-512.
add_compile_options(-ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict/-Wstringop-overflow inside libstdc++'s string and vector code at -O2
  # (GCC bugs 105329, 106199); they point at no bug of ours and would bury real warnings.
  add_compile_options(-Wno-restrict -Wno-stringop-overflow)
endif()
if(INDOORMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
# The Python module (python/, `import indoormap`): on when pybind11 and numpy are found, never in the
# sanitizer job. Its libraries are linked into a shared object, so every static library is then built as
# position-independent code.
if(NOT INDOORMAP_IO_ONLY)
  include(cmake/Python.cmake)
endif()
include(CMakeDependentOption)
cmake_dependent_option(INDOORMAP_BUILD_PYTHON "Build the Python module (python/, import indoormap)" ON
                       "INDOORMAP_PYTHON_FOUND;NOT INDOORMAP_IO_ONLY;NOT INDOORMAP_SANITIZE" OFF)
if(INDOORMAP_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(src)
if(INDOORMAP_BUILD_APPS AND NOT INDOORMAP_IO_ONLY)
  add_subdirectory(apps/indoormap)
  add_subdirectory(apps/ifc_render)
endif()
if(INDOORMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(INDOORMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(INDOORMAP_BUILD_BENCH AND NOT INDOORMAP_IO_ONLY)
  add_subdirectory(bench)
endif()
