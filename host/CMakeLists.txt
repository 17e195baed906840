# Host-only code: file formats, site files, reports. May use the standard library and
# exceptions; reports bad input as InputError (file:line: reason).
add_library(indoorfuse_host STATIC src/csv.cpp src/site.cpp src/readers.cpp src/report.cpp
    src/imu_logs.cpp src/step_counting.cpp src/imu_calibration.cpp src/runtime.cpp
    src/localizer_config.cpp src/event_log.cpp
    src/sim/simulator.cpp src/sim/scenario.cpp src/replay.cpp
    src/demo.cpp src/importers.cpp src/importers_rss.cpp src/import_rss_table.cpp src/accuracy.cpp src/accuracy_ipin.cpp src/accuracy_run.cpp src/accuracy_rss.cpp)
target_include_directories(indoorfuse_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(indoorfuse_host PUBLIC indoorfuse_core nlohmann_json::nlohmann_json Threads::Threads)
indoorfuse_set_warnings(indoorfuse_host)

# Speed benchmark of the CLI; the MRPT comparison only when Debian's libmrpt-dev is installed.
find_package(mrpt-bayes CONFIG QUIET)
if(mrpt-bayes_FOUND)
  message(STATUS "MRPT found: indoorfuse bench speed compares with mrpt::bayes::CParticleFilter")
  add_library(indoorfuse_speed STATIC src/bench/speed_bench.cpp src/bench/mrpt_pf.cpp)
  target_link_libraries(indoorfuse_speed PUBLIC indoorfuse_host PRIVATE mrpt::bayes)
else()
  message(STATUS "MRPT not found (apt-get install libmrpt-dev to compare with it)")
  add_library(indoorfuse_speed STATIC src/bench/speed_bench.cpp src/bench/no_mrpt.cpp)
  target_link_libraries(indoorfuse_speed PUBLIC indoorfuse_host)
endif()
indoorfuse_set_warnings(indoorfuse_speed)
