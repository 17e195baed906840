# Warning set of the project (docs/conventions.md). core/ builds with all of them as errors.
set(INDOORFUSE_WARNINGS
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
    -Wcast-align -Wnon-virtual-dtor -Wold-style-cast)

function(indoorfuse_set_warnings target)
  target_compile_options(${target} PRIVATE ${INDOORFUSE_WARNINGS})
endfunction()

function(indoorfuse_set_core_options target)
  indoorfuse_set_warnings(${target})
  if(INDOORFUSE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # The core is exception- and RTTI-free on every platform, not only on the MCU, so that the
  # host build proves what the device build relies on.
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  # Floating-point exception flags are never read by the core: without them the compiler may
  # turn the particle loops' clamps (a ? b : c on floats) into branch-free min/max and
  # vectorise the loops. Results are IEEE as before (no fast-math reassociation).
  target_compile_options(${target} PRIVATE -fno-trapping-math)
  # The particle filter's lane vectors (core/src/fusion/particle_lanes.hpp) are passed by value
  # between inlined helpers inside the core only; the compilers' note that such a value's calling
  # convention depends on -mavx concerns interfaces between objects built with different flags,
  # which the core has none of.
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wno-psabi>)
  if(NOT CMAKE_CROSSCOMPILING AND DEFINED INDOORFUSE_HOST_SIMD)
    if(INDOORFUSE_HOST_SIMD STREQUAL "avx2")
      target_compile_options(${target} PRIVATE -mavx2 -mfma)
    elseif(INDOORFUSE_HOST_SIMD STREQUAL "native")
      target_compile_options(${target} PRIVATE -march=native)
    elseif(NOT INDOORFUSE_HOST_SIMD STREQUAL "portable")
      message(FATAL_ERROR "INDOORFUSE_HOST_SIMD must be portable, avx2 or native, not '${INDOORFUSE_HOST_SIMD}'")
    endif()
  endif()
endfunction()
