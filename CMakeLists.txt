cmake_minimum_required(VERSION 3.22)
project(indoorfuse VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(INDOORFUSE_BUILD_HOST "Build the host library, the CLI, tests and benchmarks" ON)
option(INDOORFUSE_FUZZ "Build the libFuzzer harnesses and their ctest runs (clang; the debug-sanitize preset)" OFF)
option(INDOORFUSE_BUILD_MCU_PROBE "Build the Cortex-M probe image (cross builds only)" OFF)
option(INDOORFUSE_WERROR "Treat warnings as errors in core/" ON)
option(INDOORFUSE_BUILD_QEMU_TESTS "Build the Cortex-M test image and run it under QEMU (cross builds only)" OFF)
# The particle filter's loops are written for SIMD lanes and vectorise in the portable build
# (x86-64 baseline: SSE2). A host build may allow wider registers for the core: avx2 (AVX2 and
# FMA; x86-64-v3 machines) or native (-march=native, this machine only). Not for cross builds.
set(INDOORFUSE_HOST_SIMD "portable" CACHE STRING "Core's SIMD on the host: portable, avx2 or native")
set_property(CACHE INDOORFUSE_HOST_SIMD PROPERTY STRINGS portable avx2 native)

include(cmake/warnings.cmake)

if(NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

add_subdirectory(core)

if(INDOORFUSE_BUILD_MCU_PROBE OR INDOORFUSE_BUILD_QEMU_TESTS)
  include(cmake/mcu_image.cmake)
endif()
if(INDOORFUSE_BUILD_MCU_PROBE)
  add_subdirectory(firmware/probe)
endif()
if(INDOORFUSE_BUILD_QEMU_TESTS)
  enable_testing()
  add_subdirectory(firmware/qemu)
endif()

if(INDOORFUSE_BUILD_HOST)
  find_package(nlohmann_json 3 CONFIG REQUIRED)
  find_package(CLI11 CONFIG REQUIRED)
  add_subdirectory(host)
  add_subdirectory(bench/accuracy)
  add_subdirectory(apps/indoorfuse)

  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
  if(INDOORFUSE_FUZZ)
    add_subdirectory(fuzz)
  endif()

  find_package(benchmark CONFIG)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()
