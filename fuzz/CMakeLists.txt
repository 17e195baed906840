# libFuzzer harnesses (clang only; docs/reliability.md). Built when INDOORFUSE_FUZZ is ON, as in
# the debug-sanitize preset, whose flags add -fsanitize=fuzzer-no-link to everything so that the
# libraries carry coverage; each harness links libFuzzer's main. `ctest -R fuzz` runs each for
# INDOORFUSE_FUZZ_SECONDS on a seed corpus made of the project's own files (tests/data,
# presets, examples), a fixed seed and number of executions (run_fuzzer.sh), and fails on any
# finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "INDOORFUSE_FUZZ needs clang (libFuzzer): cmake --preset debug-sanitize")
endif()
set(INDOORFUSE_FUZZ_SECONDS 60 CACHE STRING "The cap on each fuzzer's run under ctest, in seconds")
foreach(name event_log site config site_image serve_message import scenario)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE indoorfuse_serve indoorfuse_host)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}> ${name}
                   ${CMAKE_CURRENT_BINARY_DIR}/corpus ${PROJECT_SOURCE_DIR} ${INDOORFUSE_FUZZ_SECONDS})
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 600)
endforeach()
