# Host-only code, by role (docs/architecture.md): io/ (file formats: CSV, event log, site,
# tracks, IMU logs, the config), import/ (public datasets into event logs), sim/ (the
# simulator), eval/ (truth, scoring, reports, calibration fits, step counting, the demo and the
# speed benchmark) and runtime/ (replay and the threaded runtime). May use the standard library
# and exceptions; reports bad input as InputError (file:line: reason).
add_library(indoorfuse_host STATIC
    src/io/json_reader.cpp src/io/csv.cpp src/io/site.cpp src/io/readers.cpp src/io/imu_logs.cpp src/io/event_log.cpp
    src/io/track.cpp src/io/localizer_config.cpp src/io/config_fields.cpp src/io/output_file.cpp src/io/finite_output.cpp
    src/import/registry.cpp src/import/common.cpp src/import/imu_formats.cpp src/import/xio.cpp
    src/import/ng.cpp src/import/navigine_ble.cpp src/import/ilc.cpp src/import/floor_map.cpp src/import/ipin.cpp
    src/import/kolakowski.cpp src/import/position_annotated.cpp src/import/uji_ble.cpp
    src/import/import_rss_table.cpp
    src/sim/simulator.cpp src/sim/walker.cpp src/sim/imu_model.cpp src/sim/radio_model.cpp src/sim/scenario.cpp
    src/eval/truth.cpp src/eval/scoring.cpp src/eval/beacon_fits.cpp src/eval/radio_map.cpp src/eval/crlb.cpp src/eval/report.cpp src/eval/step_counting.cpp
    src/eval/imu_calibration.cpp src/eval/demo.cpp src/eval/html_report.cpp
    src/runtime/replay.cpp src/runtime/threaded_runtime.cpp)
target_include_directories(indoorfuse_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(indoorfuse_host PUBLIC indoorfuse_core nlohmann_json::nlohmann_json Threads::Threads)
indoorfuse_set_warnings(indoorfuse_host)

# Speed benchmark of the CLI; the MRPT comparison only when Debian's libmrpt-dev is installed.
find_package(mrpt-bayes CONFIG QUIET)
if(mrpt-bayes_FOUND)
  message(STATUS "MRPT found: indoorfuse bench speed compares with mrpt::bayes::CParticleFilter")
  add_library(indoorfuse_speed STATIC src/eval/speed_bench.cpp src/eval/mrpt_pf.cpp)
  target_link_libraries(indoorfuse_speed PUBLIC indoorfuse_host PRIVATE mrpt::bayes)
else()
  message(STATUS "MRPT not found (apt-get install libmrpt-dev to compare with it)")
  add_library(indoorfuse_speed STATIC src/eval/speed_bench.cpp src/eval/no_mrpt.cpp)
  target_link_libraries(indoorfuse_speed PUBLIC indoorfuse_host)
endif()
indoorfuse_set_warnings(indoorfuse_speed)

# serve/: the live service over MQTT (libmosquitto), its ESPresense-companion config.yaml
# (yaml-cpp) and its device snapshot (SQLite). Debian: libmosquitto-dev libyaml-cpp-dev
# libsqlite3-dev.
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET GLOBAL libmosquitto)
add_library(indoorfuse_serve STATIC src/serve/serve_config.cpp src/serve/tracker.cpp src/serve/service.cpp)
target_link_libraries(indoorfuse_serve PUBLIC indoorfuse_host PRIVATE yaml-cpp SQLite::SQLite3 PkgConfig::MOSQUITTO)
indoorfuse_set_warnings(indoorfuse_serve)
