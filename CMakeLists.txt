# IR Trainer: root build. Flags and options once, then one folder per library in dependency order.
cmake_minimum_required(VERSION 3.25)
project(irsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# determinism: no fused multiply-add contraction, never -ffast-math (DESIGN.md, "Determinism")
add_compile_options(-Wall -Wextra -ffp-contract=off)

option(IRSIM_BUILD_TESTS "build the GoogleTest suites" ON)
option(IRSIM_BUILD_BENCH "build the Google Benchmark programs" ON)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)

set(IRSIM_CONTENT_DIR "${CMAKE_SOURCE_DIR}/content")

foreach(dir sim assessment curricula app)
  add_subdirectory(${dir})
endforeach()

if(IRSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
