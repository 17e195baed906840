add_executable(indoorfuse main.cpp cmd_calibrate.cpp cmd_trilaterate.cpp cmd_demo.cpp
    cmd_steps.cpp cmd_design.cpp cmd_bench.cpp cmd_replay.cpp cmd_import.cpp cmd_config.cpp cmd_report.cpp cmd_serve.cpp cmd_site.cpp
    output_paths.cpp)
target_compile_definitions(indoorfuse PRIVATE INDOORFUSE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
target_link_libraries(indoorfuse PRIVATE indoorfuse_host indoorfuse_serve indoorfuse_accuracy indoorfuse_speed CLI11::CLI11)
indoorfuse_set_warnings(indoorfuse)
