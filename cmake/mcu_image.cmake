# Link rules shared by every Cortex-M4F image: QEMU mps2-an386 memory map, picolibc with
# semihosting, and a link that fails if the heap or exception machinery is referenced.
set(INDOORFUSE_MCU_MEMORY
    "-Wl,--defsym=__flash=0x00000000,--defsym=__flash_size=0x400000,--defsym=__ram=0x20000000,--defsym=__ram_size=0x400000")
set(INDOORFUSE_FORBIDDEN_SYMBOLS
    malloc free calloc realloc aligned_alloc posix_memalign memalign _malloc_r _free_r
    _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t
    __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_rethrow)

function(indoorfuse_mcu_image target)
  set(wrap "")
  foreach(sym IN LISTS INDOORFUSE_FORBIDDEN_SYMBOLS)
    # Every allocation and exception entry point is wrapped to a symbol that does not exist, so
    # a reference to any of them is a link error naming it ("undefined reference to
    # `__wrap_malloc'").
    list(APPEND wrap "-Wl,--wrap=${sym}")
  endforeach()
  target_link_options(${target} PRIVATE --crt0=semihost --oslib=semihost ${INDOORFUSE_MCU_MEMORY}
                      ${wrap} -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${target}.map)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf")
  # Second guard, independent of the wrap trick: no forbidden symbol defined in the image.
  add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -DNM=arm-none-eabi-nm -DSIZE=arm-none-eabi-size
              -DIMAGE=$<TARGET_FILE:${target}> "-DFORBIDDEN=${INDOORFUSE_FORBIDDEN_SYMBOLS}"
              -P ${PROJECT_SOURCE_DIR}/cmake/check_mcu_image.cmake
      VERBATIM)
endfunction()
