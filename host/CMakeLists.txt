# Host-only code: file formats, site files, reports. May use the standard library and
# exceptions; reports bad input as InputError (file:line: reason).
add_library(indoorfuse_host STATIC src/csv.cpp src/site.cpp src/readers.cpp src/report.cpp
    src/imu_logs.cpp src/step_counting.cpp src/imu_calibration.cpp)
target_include_directories(indoorfuse_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(indoorfuse_host PUBLIC indoorfuse_core nlohmann_json::nlohmann_json)
indoorfuse_set_warnings(indoorfuse_host)
