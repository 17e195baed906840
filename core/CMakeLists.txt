# The portable core: heap-free after construction, no exceptions, no RTTI, no I/O.
set(INDOORFUSE_CORE_SOURCES
    src/base/status.cpp
    src/base/error_stats.cpp
    src/rssi/rssi_smoother.cpp
    src/ranging/path_loss.cpp
    src/ranging/path_loss_fit.cpp
    src/trilateration/trilaterator.cpp
    src/imu/butterworth.cpp
    src/imu/sos_filter.cpp
    src/imu/still_segmenter.cpp
    src/imu/accel_calibration.cpp
    src/imu/gyro_bias.cpp
    src/orientation/enu_frame.cpp
    src/orientation/mahony_ahrs.cpp
    src/orientation/magnetic_heading.cpp
    src/steps/peak_trough_detector.cpp
    src/steps/step_detector.cpp
    src/steps/weinberg_calibration.cpp
    src/pdr/dead_reckoner.cpp
    src/fusion/kalman_filter.cpp
    src/fusion/particle_filter.cpp
    src/fusion/particle_filter_update.cpp
    src/fusion/radio_monitor.cpp
    src/fusion/inertial_front_end.cpp
    src/fusion/radio_front_end.cpp
    src/fusion/back_ends.cpp
    src/fusion/localizer.cpp
    src/fusion/site_image.cpp
    src/fusion/wall_map.cpp
    src/fusion/radio_map.cpp
    src/fusion/room_map.cpp
    src/fusion/floor_tracker.cpp)

function(indoorfuse_add_core name)
  add_library(${name} STATIC ${INDOORFUSE_CORE_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} PUBLIC cxx_std_17)
  indoorfuse_set_core_options(${name})
endfunction()

include(GNUInstallDirs)

# Default precision: float.
indoorfuse_add_core(indoorfuse_core)
add_library(indoorfuse::core ALIAS indoorfuse_core)
set_target_properties(indoorfuse_core PROPERTIES EXPORT_NAME core)

# `cmake --install` puts the core, its headers and the CMake package in place:
# find_package(indoorfuse CONFIG) then gives indoorfuse::core (examples/consumer).
include(CMakePackageConfigHelpers)
install(TARGETS indoorfuse_core EXPORT indoorfuse-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/indoorfuse DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT indoorfuse-targets NAMESPACE indoorfuse::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/indoorfuse)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/indoorfuse-config.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/indoorfuse-config.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/indoorfuse)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/indoorfuse-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/indoorfuse-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/indoorfuse-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/indoorfuse)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/indoorfuse)

if(INDOORFUSE_BUILD_HOST)
  # The same sources in double, so that every core test runs in both precisions.
  indoorfuse_add_core(indoorfuse_core_double)
  target_compile_definitions(indoorfuse_core_double PUBLIC INDOORFUSE_REAL_DOUBLE=1)
endif()
