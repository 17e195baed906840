# Cortex-M4F probe image: links every core component into one bare-metal executable and fails
# the build if the heap or exception machinery is pulled in.
add_executable(indoorfuse_probe probe_main.cpp)
target_link_libraries(indoorfuse_probe PRIVATE indoorfuse_core)
indoorfuse_set_core_options(indoorfuse_probe)

# Memory map of QEMU's mps2-an386 (4 MiB code, 4 MiB SRAM in the model).
set(INDOORFUSE_MCU_MEMORY
    "-Wl,--defsym=__flash=0x00000000,--defsym=__flash_size=0x400000,--defsym=__ram=0x20000000,--defsym=__ram_size=0x400000")

# Every allocation and exception entry point is wrapped to a symbol that does not exist, so a
# reference to any of them is a link error naming it (for example
# "undefined reference to `__wrap_malloc'").
set(INDOORFUSE_FORBIDDEN_SYMBOLS
    malloc free calloc realloc aligned_alloc posix_memalign memalign _malloc_r _free_r
    _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t
    __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_rethrow)
set(INDOORFUSE_WRAP_FLAGS "")
foreach(sym IN LISTS INDOORFUSE_FORBIDDEN_SYMBOLS)
  list(APPEND INDOORFUSE_WRAP_FLAGS "-Wl,--wrap=${sym}")
endforeach()

target_link_options(indoorfuse_probe PRIVATE
    --crt0=semihost --oslib=semihost ${INDOORFUSE_MCU_MEMORY} ${INDOORFUSE_WRAP_FLAGS}
    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/indoorfuse_probe.map)
set_target_properties(indoorfuse_probe PROPERTIES SUFFIX ".elf")

# Second guard, independent of the wrap trick: no forbidden symbol defined in the image.
add_custom_command(TARGET indoorfuse_probe POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=arm-none-eabi-nm -DSIZE=arm-none-eabi-size
            -DIMAGE=$<TARGET_FILE:indoorfuse_probe>
            "-DFORBIDDEN=${INDOORFUSE_FORBIDDEN_SYMBOLS}"
            -P ${PROJECT_SOURCE_DIR}/cmake/check_mcu_image.cmake
    VERBATIM)
