# The Cortex-M4F test image run under QEMU: core checks, budgets and the embedded log replay.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(INDOORFUSE_DEVICE_DATA ${PROJECT_SOURCE_DIR}/tests/data)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/embedded_log.cpp)
add_custom_command(
    OUTPUT ${generated}
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_embedded_log.py
            ${INDOORFUSE_DEVICE_DATA}/golden.log ${INDOORFUSE_DEVICE_DATA}/golden.site.json
            ${INDOORFUSE_DEVICE_DATA}/device.best.track.csv ${generated}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_embedded_log.py ${INDOORFUSE_DEVICE_DATA}/golden.log
            ${INDOORFUSE_DEVICE_DATA}/golden.site.json ${INDOORFUSE_DEVICE_DATA}/device.best.track.csv
    COMMENT "Embedding the device replay log")
add_executable(indoorfuse_device_tests device_main.cpp ${generated})
target_include_directories(indoorfuse_device_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(indoorfuse_device_tests PRIVATE indoorfuse_core)
indoorfuse_set_core_options(indoorfuse_device_tests)
indoorfuse_mcu_image(indoorfuse_device_tests)

find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
set(INDOORFUSE_QEMU_COMMAND ${QEMU_SYSTEM_ARM} -M mps2-an386 -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native -icount shift=0 -kernel $<TARGET_FILE:indoorfuse_device_tests>)
add_test(NAME device_tests_under_qemu COMMAND ${INDOORFUSE_QEMU_COMMAND})
set_tests_properties(device_tests_under_qemu PROPERTIES TIMEOUT 600 FAIL_REGULAR_EXPRESSION "FAIL ")

# The device budgets against their committed baseline (docs/device-gate.json; docs/embedded.md).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME device_budget_gate
         COMMAND /bin/sh -c "${PROJECT_SOURCE_DIR}/scripts/device-report.sh $<TARGET_FILE:indoorfuse_device_tests> > device-report.json && ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/gates/check_gate.py device ${PROJECT_SOURCE_DIR}/docs/device-gate.json device-report.json")
set_tests_properties(device_budget_gate PROPERTIES TIMEOUT 600)
