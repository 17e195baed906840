# Cortex-M4F probe image: links every core component into one bare-metal executable and fails
# the build if the heap or exception machinery is pulled in (cmake/mcu_image.cmake).
add_executable(indoorfuse_probe probe_main.cpp)
target_link_libraries(indoorfuse_probe PRIVATE indoorfuse_core)
indoorfuse_set_core_options(indoorfuse_probe)
indoorfuse_mcu_image(indoorfuse_probe)
