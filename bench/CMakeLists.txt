add_executable(indoorfuse_bench bench_main.cpp trilateration_bench.cpp imu_bench.cpp
    particle_filter_bench.cpp localizer_bench.cpp)
target_link_libraries(indoorfuse_bench PRIVATE indoorfuse_core benchmark::benchmark)

# Load generator for indoorfuse serve (scripts/serve-load.sh; docs/benchmarks.md).
add_executable(indoorfuse_serve_load serve_load.cpp)
target_link_libraries(indoorfuse_serve_load PRIVATE PkgConfig::MOSQUITTO Threads::Threads)

# The PF steps alone, for instruction counts under callgrind (scripts/pf-instructions.sh).
add_executable(indoorfuse_pf_steps pf_instructions.cpp)
target_link_libraries(indoorfuse_pf_steps PRIVATE indoorfuse_core)
