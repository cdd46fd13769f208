# ExS2D backend: five gRPC services that turn a single-arm manipulation pipeline into coordinated dual-arm
# execution. See README.md and docs/architecture.md.
cmake_minimum_required(VERSION 3.25)
project(exs2d VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_program(EXS2D_CCACHE ccache)
if(EXS2D_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${EXS2D_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${EXS2D_CCACHE})
endif()

option(EXS2D_BUILD_TESTS "Build unit, contract and integration tests" ON)
option(EXS2D_BUILD_BENCHMARKS "Build Google Benchmark binaries" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(Exs2dHelpers)
include(Sanitizers)

if(EXS2D_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(services)
add_subdirectory(clients)
add_subdirectory(tools)
if(EXS2D_BUILD_TESTS)
  add_subdirectory(tests)
endif()
