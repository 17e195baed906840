add_executable(indoorfuse main.cpp cmd_calibrate.cpp cmd_trilaterate.cpp cmd_demo.cpp
    cmd_steps.cpp cmd_design.cpp cmd_bench.cpp)
target_link_libraries(indoorfuse PRIVATE indoorfuse_host indoorfuse_speed CLI11::CLI11)
indoorfuse_set_warnings(indoorfuse)
