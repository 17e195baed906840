include(GoogleTest)

set(INDOORFUSE_CORE_TEST_SOURCES
    base/base_test.cpp
    rssi/rssi_smoother_test.cpp
    ranging/path_loss_test.cpp
    trilateration/trilaterator_test.cpp
    imu/butterworth_test.cpp
    imu/calibration_test.cpp
    orientation/orientation_test.cpp
    orientation/magnetic_heading_test.cpp
    steps/steps_test.cpp
    fusion/kalman_filter_test.cpp
    fusion/particle_filter_test.cpp
    fusion/particle_lanes_test.cpp
    fusion/localizer_test.cpp
    fusion/radio_monitor_test.cpp
    fusion/wall_map_test.cpp
    fusion/radio_map_test.cpp
    fusion/site_image_test.cpp)

set(INDOORFUSE_TEST_DEFINITIONS
    INDOORFUSE_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    INDOORFUSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The lane vectors are passed by value between inlined helpers (cmake/warnings.cmake).
set_source_files_properties(fusion/particle_lanes_test.cpp PROPERTIES
                            COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-Wno-psabi>")

# Every core test runs in float (the default) and in double.
foreach(precision float double)
  set(core_lib indoorfuse_core)
  if(precision STREQUAL "double")
    set(core_lib indoorfuse_core_double)
  endif()
  add_executable(core_tests_${precision} ${INDOORFUSE_CORE_TEST_SOURCES})
  # (core/src for the particle filter's internal lane helpers, tested against the scalar ones)
  target_include_directories(core_tests_${precision} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/core/src)
  target_compile_definitions(core_tests_${precision} PRIVATE ${INDOORFUSE_TEST_DEFINITIONS})
  target_link_libraries(core_tests_${precision} PRIVATE ${core_lib} GTest::gtest_main)
  gtest_discover_tests(core_tests_${precision} TEST_PREFIX "${precision}." DISCOVERY_TIMEOUT 60)
endforeach()

# The no-heap check replaces the global allocator, which clang's AddressSanitizer owns: it runs
# in every build but that one (the Release build is where it matters).
if(NOT (CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,-]*address"))
  add_executable(no_alloc_test base/no_alloc_test.cpp)
  target_link_libraries(no_alloc_test PRIVATE indoorfuse_core GTest::gtest_main)
  gtest_discover_tests(no_alloc_test DISCOVERY_TIMEOUT 60)
else()
  message(STATUS "no_alloc_test not built: clang's AddressSanitizer owns the allocator it replaces")
endif()

add_executable(host_tests host/host_io_test.cpp host/imu_data_test.cpp host/sim_replay_test.cpp
    host/accuracy_regression_test.cpp host/importers_test.cpp host/importers_rss_test.cpp host/fault_suite_test.cpp
    host/radio_map_test.cpp ranging/ng_dataset_test.cpp)
target_include_directories(host_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(host_tests PRIVATE ${INDOORFUSE_TEST_DEFINITIONS})
target_link_libraries(host_tests PRIVATE indoorfuse_host indoorfuse_accuracy GTest::gtest_main)
gtest_discover_tests(host_tests DISCOVERY_TIMEOUT 60)

add_executable(cli_tests apps/cli_test.cpp)
target_compile_definitions(cli_tests PRIVATE INDOORFUSE_CLI_PATH="$<TARGET_FILE:indoorfuse>"
                           ${INDOORFUSE_TEST_DEFINITIONS})
target_include_directories(cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cli_tests PRIVATE indoorfuse_core nlohmann_json::nlohmann_json GTest::gtest_main)
add_dependencies(cli_tests indoorfuse)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)

add_executable(runtime_tests host/runtime_test.cpp)
target_link_libraries(runtime_tests PRIVATE indoorfuse_host GTest::gtest_main)
gtest_discover_tests(runtime_tests DISCOVERY_TIMEOUT 60)

# The ESP32 receiver's logic with fakes, and the Pico W payload under CPython.
add_executable(firmware_tests firmware/receiver_app_test.cpp
    ${PROJECT_SOURCE_DIR}/firmware/esp32-receiver/src/receiver_app.cpp)
target_include_directories(firmware_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/esp32-receiver/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(firmware_tests PRIVATE ${INDOORFUSE_TEST_DEFINITIONS})
target_link_libraries(firmware_tests PRIVATE indoorfuse_host GTest::gtest_main)
gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60)
add_test(NAME PicoWBeacon.PayloadUnderCPython
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/firmware/test_pico_payload.py -v)

# The installed CMake package, used from outside the tree by examples/consumer.
add_test(NAME package.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer.cmake)

# The HTML reports in headless Chromium (tests/browser; docs/report.md).
foreach(case report run demo accuracy long broken)
  add_test(NAME browser.report.${case}
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_test.sh ${case} $<TARGET_FILE:indoorfuse>
                   ${CMAKE_CURRENT_BINARY_DIR}/browser ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(browser.report.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# indoorfuse serve against a real Mosquitto broker (tests/serve; docs/serve.md).
foreach(case equivalence faults restart auth tls snapshot config)
  add_test(NAME serve.broker.${case}
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_test.sh ${case} $<TARGET_FILE:indoorfuse>
                   ${CMAKE_CURRENT_BINARY_DIR}/serve)
  set_tests_properties(serve.broker.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endforeach()

add_executable(serve_tests serve/tracker_test.cpp)
target_include_directories(serve_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(serve_tests PRIVATE ${INDOORFUSE_TEST_DEFINITIONS})
target_link_libraries(serve_tests PRIVATE indoorfuse_serve GTest::gtest_main)
gtest_discover_tests(serve_tests DISCOVERY_TIMEOUT 60)

# Gates beside the accuracy one (tests/gates; docs/accuracy-changes.md): the gate's own tests,
# and the demo's best and seed-pf figures on every scenario against docs/demo-gate.json (in the
# Release build, whose figures the baseline was made with).
add_test(NAME gates.selftest COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/gates/test_check_gate.py -v)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME gates.demo
           COMMAND /bin/sh -c "$<TARGET_FILE:indoorfuse> demo --json > demo-gate-run.json && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/gates/check_gate.py demo ${PROJECT_SOURCE_DIR}/docs/demo-gate.json demo-gate-run.json")
  set_tests_properties(gates.demo PROPERTIES TIMEOUT 600)
  # Damaged copies of every public dataset through its importer (scripts/fuzz-importers.py):
  # exit 0 with finite outputs or exit 2 naming an existing file, nothing else.
  add_test(NAME importers.mutation_fuzz
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/fuzz-importers.py --iterations 3 --seed 1
                   --bin $<TARGET_FILE:indoorfuse>)
  set_tests_properties(importers.mutation_fuzz PROPERTIES TIMEOUT 300)
endif()
